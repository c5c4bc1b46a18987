// One vehicle's terminal laws with their three channels as one AVX2 pack (ChannelLaw with
// QUADSMC_CHANNEL_PACKS) against the same laws channel by channel, and the pack thrust direction
// against the scalar one: the same formulas, so they agree to a few ulp of libmvec's rounding,
// measured against the size of the inputs (s and v are sums of terms that can cancel).
#include <quadsmc/quadsmc.hpp>

#include <cmath>
#include <cstdio>

#if !defined(QUADSMC_CHANNEL_PACKS)
#error "built without QUADSMC_CHANNEL_PACKS: needs -mavx2 -mfma -DQUADSMC_LIBMVEC"
#endif

int main() {
  using namespace quadsmc;
  int passed = 0, failed = 0;
  double worst = 0;
  const auto rel = [](double a, double b, double scale) { return a == b ? 0.0 : std::fabs(a - b) / std::fmax(std::fabs(b), scale); };
  for (LawKind kind : {LawKind::gftsmc, LawKind::ntsmc}) {
    const ControllerConfig<double> cfg = default_controller_config<double>(kind);
    for (const ChannelLaw<double>* law : {&cfg.position, &cfg.attitude}) {
      const ChannelLaw<double>::Constants c = law->constants();
      for (int k = 0; k < 2000; ++k) {  // errors and rates over six decades, both signs, and exact zeros
        const double a = std::pow(10.0, -6.0 + 6.0 * (k % 97) / 96.0) * ((k & 1) ? -1 : 1);
        const Vec3<double> e(a, k % 5 == 0 ? 0.0 : -0.7 * a, 0.3 * a), de(0.5 * a, k % 7 == 0 ? 0.0 : 2.0 * a, -a);
        Vec3<double> v, s, v1, s1;
        LawState<double> state;
        law->evaluate(e, de, 1e-4, c, state, v, s);  // packed
        for (int i = 0; i < 3; ++i) {
          if (kind == LawKind::gftsmc) law->gftsmc.axis(i, e[i], de[i], c.gftsmc, v1[i], s1[i]);
          else law->ntsmc.axis(i, e[i], de[i], c.ntsmc, v1[i], s1[i]);
          const double scale = std::fabs(e[i]) + std::fabs(de[i]) + 1e-300;
          worst = std::fmax(worst, std::fmax(rel(v[i], v1[i], scale), rel(s[i], s1[i], scale)));
        }
      }
    }
  }
  if (worst <= 1e-12) ++passed;  // measured 8e-14: gains up to ~30 times a few ulp
  else ++failed, std::printf("FAIL laws: packed and per-channel differ by %.3g relative\n", worst);
  // Composites with powers take the packed path too, with their states (the integral and the
  // super-twisting term) carried through the lanes and back, update after update.
  double worst_state = 0;
  for (int variant = 0; variant < 2; ++variant) {
    ChannelLaw<double> law;
    law.kind = LawKind::composite;
    law.composite.surface = variant == 0 ? SurfaceKind::fast_terminal : SurfaceKind::integral;
    law.composite.reaching = variant == 0 ? ReachingKind::super_twisting : ReachingKind::double_power;
    const ChannelLaw<double>::Constants c = law.constants();
    LawState<double> packed;
    Vec3<double> z = Vec3<double>::Zero(), w = Vec3<double>::Zero();
    for (int k = 0; k < 2000; ++k) {
      const double a = 0.5 * std::sin(0.01 * k) + 0.1 * std::cos(0.37 * k);
      const Vec3<double> e(a, -0.7 * a + 1e-3, 0.3 * a), de(std::cos(0.02 * k), 2.0 * a, -a);
      Vec3<double> v, s, v1, s1;
      law.evaluate(e, de, 1e-3, c, packed, v, s);
      for (int i = 0; i < 3; ++i) {
        law.composite.axis(i, e[i], de[i], 1e-3, c.composite, z[i], w[i], v1[i], s1[i]);
        const double scale = std::fabs(e[i]) + std::fabs(de[i]) + 1.0;
        worst_state = std::fmax(worst_state, std::fmax(rel(v[i], v1[i], scale), rel(s[i], s1[i], scale)));
        worst_state = std::fmax(worst_state, std::fmax(rel(packed.integral[i], z[i], 1.0), rel(packed.twist[i], w[i], 1.0)));
      }
    }
  }
  if (worst_state <= 1e-12) ++passed;
  else ++failed, std::printf("FAIL composites: packed and per-channel differ by %.3g relative\n", worst_state);
  double worst_b3 = 0;
  for (int k = 0; k < 1000; ++k) {
    const double phi = -1.4 + 2.8 * k / 999.0, theta = 0.9 * std::sin(k), psi = 40.0 * std::cos(0.3 * k);
    const Vec3<double> packed = thrust_direction(phi, theta, psi);
    const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta), cp = std::cos(psi), sp = std::sin(psi);
    const Vec3<double> plain(cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct);
    worst_b3 = std::fmax(worst_b3, (packed - plain).cwiseAbs().maxCoeff());
  }
  if (worst_b3 <= 1e-15) ++passed;
  else ++failed, std::printf("FAIL thrust direction: %.3g from the scalar formula\n", worst_b3);
  std::printf("laws worst %.3g relative, composites %.3g, thrust direction worst %.3g; %d passed, %d failed\n", worst, worst_state,
              worst_b3, passed, failed);
  return failed ? 1 : 0;
}
