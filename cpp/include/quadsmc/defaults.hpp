// Default controllers (SPEC §10 default_controller). The tuned gains below come from one
// procedure applied equally to all four kinds (python/quadsmc/tune.py, `quadsmc tune --write`):
// same optimiser, budget, cost, limits and seeded scenarios. This header is the one place the
// numbers live; Python and the FMUs read them from here.
#pragma once

#include "controller.hpp"

namespace quadsmc {

namespace tuned {
// Layout per kind: position gains, then roll/pitch gains, then yaw gains, each in the order
//   gftsmc: alpha, beta, k1, k2, eta     ntsmc: beta, k, eta     smc: c, k, eta     pid: kp, ki, kd
// BEGIN TUNED GAINS (quadsmc tune --write)
// cross-entropy search, seed 0, 100 generations x 16 candidates per controller, paper scenario with noise seeds 0, 1
template <class T> constexpr T tuned_gftsmc[15] = {T(6.61646), T(0.337744), T(0.423145), T(0.738818), T(1.93422), T(1.1249), T(2.52181), T(12.5826), T(3.48287), T(1.06109), T(4.03239), T(3.26888), T(0.936513), T(2.31514), T(7.40852)};  // cost 2.69543
template <class T> constexpr T tuned_ntsmc[9] = {T(0.981477), T(9.64629), T(2.72098), T(0.5), T(15.963), T(2.905), T(0.968356), T(2.81782), T(15.7598)};  // cost 4.48454
template <class T> constexpr T tuned_smc[9] = {T(4.08087), T(2.09152), T(2.00483), T(8.52543), T(20.6436), T(2.5482), T(2.82661), T(5.73661), T(7.42224)};  // cost 1.65256
template <class T> constexpr T tuned_pid[9] = {T(30.8482), T(42.3813), T(7.13168), T(243.249), T(39.668), T(19.1246), T(21.4722), T(18.9064), T(8.86782)};  // cost 2.62269
// END TUNED GAINS

/// Position-loop triple (same gain on x, y, z) and attitude triple (roll = pitch, yaw) of gain i.
template <class T> Vec3<T> position_gain(const T* g, int i) { return Vec3<T>::Constant(g[i]); }
template <class T> Vec3<T> attitude_gain(const T* g, int n, int i) { return Vec3<T>(g[n + i], g[n + i], g[2 * n + i]); }
}  // namespace tuned

/// The law of one loop with the tuned gains; `loop` 0 = position, 1 = attitude. Exponents,
/// boundary layer and the other untuned settings are the fixed ones of the tuning procedure.
template <class T> ChannelLaw<T> default_law(LawKind kind, int loop) {
  using namespace tuned;
  const auto gain = [loop](const T* g, int n, int i) { return loop == 0 ? position_gain(g, i) : attitude_gain(g, n, i); };
  ChannelLaw<T> law;
  law.kind = kind;
  // Shared by all sliding-mode laws: one boundary layer Φ for a fair comparison (paper §3.4).
  law.gftsmc.phi.setConstant(T(0.1));
  law.ntsmc.phi.setConstant(T(0.1));
  law.smc.phi.setConstant(T(0.1));
  // GFTSMC: γ1 = ρ1 = 1.4 survive from the paper; γ2 = ρ2 = 0.6 and ε = 0.01 are ours.
  law.gftsmc.gamma1.setConstant(T(1.4));
  law.gftsmc.rho1.setConstant(T(1.4));
  law.gftsmc.gamma2.setConstant(T(0.6));
  law.gftsmc.rho2.setConstant(T(0.6));
  law.gftsmc.eps.setConstant(T(0.01));
  law.gftsmc.alpha = gain(tuned_gftsmc<T>, 5, 0);
  law.gftsmc.beta = gain(tuned_gftsmc<T>, 5, 1);
  law.gftsmc.k1 = gain(tuned_gftsmc<T>, 5, 2);
  law.gftsmc.k2 = gain(tuned_gftsmc<T>, 5, 3);
  law.gftsmc.eta = gain(tuned_gftsmc<T>, 5, 4);
  // NTSMC: p/q = 5/3.
  law.ntsmc.p.setConstant(T(5));
  law.ntsmc.q.setConstant(T(3));
  law.ntsmc.beta = gain(tuned_ntsmc<T>, 3, 0);
  law.ntsmc.k = gain(tuned_ntsmc<T>, 3, 1);
  law.ntsmc.eta = gain(tuned_ntsmc<T>, 3, 2);
  law.smc.c = gain(tuned_smc<T>, 3, 0);
  law.smc.k = gain(tuned_smc<T>, 3, 1);
  law.smc.eta = gain(tuned_smc<T>, 3, 2);
  // PID: the integrator clamp is fixed (2 m s on position, 0.5 rad s on attitude).
  law.pid.kp = gain(tuned_pid<T>, 3, 0);
  law.pid.ki = gain(tuned_pid<T>, 3, 1);
  law.pid.kd = gain(tuned_pid<T>, 3, 2);
  law.pid.i_max.setConstant(loop == 0 ? T(2) : T(0.5));
  return law;
}

template <class T> ChannelLaw<T> default_position_law(LawKind kind) { return default_law<T>(kind, 0); }
template <class T> ChannelLaw<T> default_attitude_law(LawKind kind) { return default_law<T>(kind, 1); }

/// Both loops of one kind, with the default inversion and command filter settings.
template <class T> ControllerConfig<T> default_controller_config(LawKind kind) {
  ControllerConfig<T> c;
  c.position = default_position_law<T>(kind);
  c.attitude = default_attitude_law<T>(kind);
  return c;
}

}  // namespace quadsmc
