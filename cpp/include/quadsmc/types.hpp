// Fixed-size Eigen aliases and the exception-free validation report shared by every header.
#pragma once

#include <Eigen/Core>

#include "lanes.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace quadsmc {

template <class T> using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T> using Vec4 = Eigen::Matrix<T, 4, 1>;
template <class T> using Vec6 = Eigen::Matrix<T, 6, 1>;
template <class T> using Vec12 = Eigen::Matrix<T, 12, 1>;

// Indices into the 12-entry state of docs/theory.md#frames: [x y z φ θ ψ ẋ ẏ ż r1 r2 r3].
namespace idx {
constexpr int x = 0, y = 1, z = 2, phi = 3, theta = 4, psi = 5;
constexpr int vx = 6, vy = 7, vz = 8, r1 = 9, r2 = 10, r3 = 11;
}  // namespace idx

/// Outcome of a validation call. Plain data (no heap, no exceptions) so that firmware built
/// with -fno-exceptions can use it; `message` names the parameter and its allowed range.
struct Check {
  bool ok = true;
  char message[256] = {0};

  explicit operator bool() const { return ok; }

  /// Record the first failure only: later checks do not overwrite the first explanation.
  void fail(const char* name, const char* allowed, double value) {
    if (!ok) return;
    ok = false;
    std::snprintf(message, sizeof(message), "%s must be %s (got %g)", name, allowed, value);
  }
  void fail_text(const char* text) {
    if (!ok) return;
    ok = false;
    std::snprintf(message, sizeof(message), "%s", text);
  }
};

namespace detail {
/// "prefix.name" in a fixed buffer, so messages say where a parameter lives (position.k1).
struct Name {
  char text[96];
  Name(const char* prefix, const char* name) {
    // a name longer than the buffer is cut (it stays terminated); the length is checked so that
    // names built from names (position.surface.c) compile without truncation warnings
    const int n = prefix && prefix[0] ? std::snprintf(text, sizeof(text), "%s.%s", prefix, name)
                                      : std::snprintf(text, sizeof(text), "%s", name);
    if (n < 0) text[0] = 0;
  }
  operator const char*() const { return text; }
};

template <class T> bool finite(T v) { return std::isfinite(static_cast<double>(v)); }

template <class T> void require_finite(Check& c, const char* name, T v) {
  if (!finite(v)) c.fail(name, "finite", static_cast<double>(v));
}
template <class T> void require_positive(Check& c, const char* name, T v) {
  if (!finite(v) || !(v > T(0))) c.fail(name, "finite and > 0", static_cast<double>(v));
}
template <class T> void require_nonnegative(Check& c, const char* name, T v) {
  if (!finite(v) || !(v >= T(0))) c.fail(name, "finite and >= 0", static_cast<double>(v));
}
/// Open interval (lo, hi); `allowed` is the human-readable range for the message.
template <class T> void require_open(Check& c, const char* name, T v, T lo, T hi, const char* allowed) {
  if (!finite(v) || !(v > lo && v < hi)) c.fail(name, allowed, static_cast<double>(v));
}
/// Per-axis check: the message names the axis, e.g. "gftsmc.gamma2[1]".
template <class T, class Fn> void require_each(Check& c, const char* name, const Vec3<T>& v, Fn&& rule) {
  char full[128];
  for (int i = 0; i < 3; ++i) {
    std::snprintf(full, sizeof(full), "%s[%d]", name, i);
    rule(c, full, v[i]);
  }
}
}  // namespace detail

}  // namespace quadsmc
