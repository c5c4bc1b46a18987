// The Euclidean projection of a point of R³ onto an intersection of half-spaces, solved exactly
// (docs/methods.md#safety-filter): the formation's safety filter projects each vehicle's virtual
// control onto its barriers with it; nothing here knows of vehicles.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>  // the 2×2 and 3×3 inverses

#include "types.hpp"

namespace quadsmc {
namespace halfspaces {

/// The half-space a·u ≥ b.
struct Halfspace {
  Vec3<double> a;
  double b;
};

template <class H, class Feasible>
inline bool project_sorted(const Vec3<double>& u0, const std::vector<H>& h, Vec3<double>& u, Feasible&& feasible);

/// The Euclidean projection of u0 onto {u : a_k·u ≥ b_k} (docs/methods.md#safety-filter): the unique minimiser
/// of |u − u0|² there. Exact: the optimum satisfies the KKT conditions with the multipliers of at
/// most three linearly independent active constraints (Carathéodory), so the active sets of size
/// 1, 2, 3 are tried in turn and the first that is primal and dual feasible is the answer. Returns
/// false when no set is (the constraints are infeasible); u is then left at u0.
template <class H>  // Halfspace, or a type derived from it that carries more
inline bool project(const Vec3<double>& u0, const std::vector<H>& h, Vec3<double>& u) {
  const double tol = 1e-9;
  auto feasible = [&](const Vec3<double>& v) {
    for (const auto& c : h)
      if (c.a.dot(v) < c.b - tol * (1.0 + std::fabs(c.b))) return false;
    return true;
  };
  u = u0;
  if (feasible(u0)) return true;
  // The optimum is unique, so the order in which active sets are tried changes only how soon it
  // is found: the most violated constraints first.
  thread_local std::vector<H> sorted;
  sorted.assign(h.begin(), h.end());
  std::stable_sort(sorted.begin(), sorted.end(), [&](const H& x, const H& y) {
    return x.b - x.a.dot(u0) > y.b - y.a.dot(u0);
  });
  return project_sorted(u0, sorted, u, feasible);
}

template <class H, class Feasible>
inline bool project_sorted(const Vec3<double>& u0, const std::vector<H>& h, Vec3<double>& u, Feasible&& feasible) {
  const std::size_t m = h.size();
  // one active constraint
  for (std::size_t i = 0; i < m; ++i) {
    const double aa = h[i].a.squaredNorm();
    if (aa <= 0.0) continue;
    const double lam = (h[i].b - h[i].a.dot(u0)) / aa;
    if (lam < 0.0) continue;
    const Vec3<double> v = u0 + lam * h[i].a;
    if (feasible(v)) return u = v, true;
  }
  // two
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j) {
      Eigen::Matrix2d G;
      G << h[i].a.squaredNorm(), h[i].a.dot(h[j].a), h[i].a.dot(h[j].a), h[j].a.squaredNorm();
      const double det = G.determinant();
      if (std::fabs(det) <= 1e-12 * (G(0, 0) * G(1, 1) + 1e-300)) continue;
      const Eigen::Vector2d r(h[i].b - h[i].a.dot(u0), h[j].b - h[j].a.dot(u0));
      const Eigen::Vector2d lam = G.inverse() * r;
      if (lam[0] < 0.0 || lam[1] < 0.0) continue;
      const Vec3<double> v = u0 + lam[0] * h[i].a + lam[1] * h[j].a;
      if (feasible(v)) return u = v, true;
    }
  // three
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      for (std::size_t k = j + 1; k < m; ++k) {
        Eigen::Matrix3d A;
        A.row(0) = h[i].a.transpose();
        A.row(1) = h[j].a.transpose();
        A.row(2) = h[k].a.transpose();
        const Eigen::Matrix3d G = A * A.transpose();
        const double det = G.determinant();
        if (std::fabs(det) <= 1e-12 * (G(0, 0) * G(1, 1) * G(2, 2) + 1e-300)) continue;
        const Eigen::Vector3d r(h[i].b - h[i].a.dot(u0), h[j].b - h[j].a.dot(u0), h[k].b - h[k].a.dot(u0));
        const Eigen::Vector3d lam = G.inverse() * r;
        if (lam.minCoeff() < 0.0) continue;
        const Vec3<double> v = u0 + A.transpose() * lam;
        if (feasible(v)) return u = v, true;
      }
  return false;
}

}  // namespace halfspaces
}  // namespace quadsmc
