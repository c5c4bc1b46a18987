// Default controllers (docs/theory.md §10). The tuned parameters below come from one procedure
// applied equally to all four kinds (python/quadsmc/tune.py, `quadsmc tune --write`): the same
// optimiser, budget per tuned parameter, cost, limits, seeded scenarios and held-out scoring. This header is the one place the
// numbers live; Python and the FMUs read them from here.
#pragma once

#include "controller.hpp"

namespace quadsmc {

namespace tuned {
// Layout per kind: position parameters, then roll/pitch, then yaw, each group in the order
//   gftsmc: alpha, beta, k1, k2, eta, gamma2, rho2, eps, phi     ntsmc: beta, k, eta, phi, p, q
//   smc:    c, k, eta, phi                                        pid:   kp, ki, kd, i_max
// Fixed for every kind: GFTSMC's gamma1 = rho1 = 1.4 (the paper's values), the paper reaching
// law, and the inversion and command filter settings.
// BEGIN TUNED GAINS (quadsmc tune --write)
// placeholder: the previous defaults with the previous fixed structure
template <class T> constexpr T tuned_gftsmc[27] = {T(6.61646), T(0.337744), T(0.423145), T(0.738818), T(1.93422), T(0.6), T(0.6), T(0.01), T(0.1), T(1.1249), T(2.52181), T(12.5826), T(3.48287), T(1.06109), T(0.6), T(0.6), T(0.01), T(0.1), T(4.03239), T(3.26888), T(0.936513), T(2.31514), T(7.40852), T(0.6), T(0.6), T(0.01), T(0.1)};
template <class T> constexpr T tuned_ntsmc[18] = {T(0.981477), T(9.64629), T(2.72098), T(0.1), T(5), T(3), T(0.5), T(15.963), T(2.905), T(0.1), T(5), T(3), T(0.968356), T(2.81782), T(15.7598), T(0.1), T(5), T(3)};
template <class T> constexpr T tuned_smc[12] = {T(4.08087), T(2.09152), T(2.00483), T(0.1), T(8.52543), T(20.6436), T(2.5482), T(0.1), T(2.82661), T(5.73661), T(7.42224), T(0.1)};
template <class T> constexpr T tuned_pid[12] = {T(30.8482), T(42.3813), T(7.13168), T(2), T(243.249), T(39.668), T(19.1246), T(0.5), T(21.4722), T(18.9064), T(8.86782), T(0.5)};
// END TUNED GAINS

/// Parameter i of a group of n: the same on x, y, z for the position loop (loop 0); roll = pitch
/// and yaw apart for the attitude loop (loop 1).
template <class T> Vec3<T> gain(const T* g, int n, int i, int loop) {
  return loop == 0 ? Vec3<T>::Constant(g[i]) : Vec3<T>(g[n + i], g[n + i], g[2 * n + i]);
}
}  // namespace tuned

/// The law of one loop with the tuned parameters; `loop` 0 = position, 1 = attitude.
template <class T> ChannelLaw<T> default_law(LawKind kind, int loop) {
  using tuned::gain;
  ChannelLaw<T> law;
  law.kind = kind;
  const T* g = tuned::tuned_gftsmc<T>;
  law.gftsmc.alpha = gain(g, 9, 0, loop);
  law.gftsmc.beta = gain(g, 9, 1, loop);
  law.gftsmc.k1 = gain(g, 9, 2, loop);
  law.gftsmc.k2 = gain(g, 9, 3, loop);
  law.gftsmc.eta = gain(g, 9, 4, loop);
  law.gftsmc.gamma2 = gain(g, 9, 5, loop);
  law.gftsmc.rho2 = gain(g, 9, 6, loop);
  law.gftsmc.eps = gain(g, 9, 7, loop);
  law.gftsmc.phi = gain(g, 9, 8, loop);
  law.gftsmc.gamma1.setConstant(T(1.4));  // the paper's values
  law.gftsmc.rho1.setConstant(T(1.4));
  law.gftsmc.reaching = Reaching::paper;
  g = tuned::tuned_ntsmc<T>;
  law.ntsmc.beta = gain(g, 6, 0, loop);
  law.ntsmc.k = gain(g, 6, 1, loop);
  law.ntsmc.eta = gain(g, 6, 2, loop);
  law.ntsmc.phi = gain(g, 6, 3, loop);
  law.ntsmc.p = gain(g, 6, 4, loop);
  law.ntsmc.q = gain(g, 6, 5, loop);
  g = tuned::tuned_smc<T>;
  law.smc.c = gain(g, 4, 0, loop);
  law.smc.k = gain(g, 4, 1, loop);
  law.smc.eta = gain(g, 4, 2, loop);
  law.smc.phi = gain(g, 4, 3, loop);
  g = tuned::tuned_pid<T>;
  law.pid.kp = gain(g, 4, 0, loop);
  law.pid.ki = gain(g, 4, 1, loop);
  law.pid.kd = gain(g, 4, 2, loop);
  law.pid.i_max = gain(g, 4, 3, loop);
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
