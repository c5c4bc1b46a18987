// Default controllers (docs/theory.md §10, §14.4). Two sets, each from one procedure applied
// equally to every kind (python/quadsmc/tune.py): the same optimiser, budget per tuned parameter,
// cost and tuner seeds, and scoring on draws the tuner never saw. `robust` (the default of every
// channel: `quadsmc tune --robust --write`) is tuned on the uncertainty set of §14 with the
// controllers keeping the nominal model and the limits as rotor saturation; `nominal`
// (`quadsmc tune --write`) on the exact paper scenario, which reproduces the paper's setting.
// This header is the one place the numbers live; Python, the FMUs and the C API read them here.
#pragma once

#include "controller.hpp"

namespace quadsmc {

/// Which tuned set a default controller takes (docs/theory.md §14.4).
enum class Preset { robust, nominal };

namespace tuned {
// Layout per kind: position parameters, then roll/pitch, then yaw, each group in the order
//   gftsmc: alpha, beta, k1, k2, eta, gamma2, rho2, eps, phi     ntsmc: beta, k, eta, phi, p, q
//   smc:    c, k, eta, phi                                        pid:   kp, ki, kd, i_max
//   stsmc:  c, k1, k2
// Fixed for every kind: GFTSMC's gamma1 = rho1 = 1.4 (the paper's values), the paper reaching
// law, and the inversion and command filter settings.
// BEGIN ROBUST GAINS (quadsmc tune --robust --write)
// robust: Optuna CMA-ES, 60 evaluations per tuned parameter, tuner seeds 0, 1, 2, mean + CVaR10 over the nominal scenario and 24 training draws (lhs), limits as rotor saturation; best of the seeds on 64 validation draws
template <class T> constexpr T robust_gftsmc[27] = {T(0.388588), T(3.63046), T(0.161634), T(4.26933), T(1.21116), T(0.758063), T(0.838786), T(0.093238), T(0.199583), T(7.64104), T(0.883263), T(3.26286), T(1.28129), T(3.34204), T(0.812259), T(0.546034), T(0.0284947), T(0.0298138), T(1.38226), T(1.81366), T(37.8806), T(2.9153), T(10.2572), T(0.67514), T(0.515873), T(0.116273), T(0.790017)};  // held-out cost 5.2343
template <class T> constexpr T robust_ntsmc[18] = {T(6.10699), T(16.948), T(2.2385), T(0.0224537), T(11), T(9), T(12.0354), T(64.1333), T(0.646531), T(0.0284412), T(13), T(9), T(2.71746), T(5.49885), T(10.7278), T(0.526691), T(13), T(9)};  // held-out cost 5.5224
template <class T> constexpr T robust_smc[12] = {T(7.3442), T(2.35575), T(2.29635), T(0.198671), T(4.52059), T(7.17094), T(1.85746), T(0.27277), T(4.87853), T(3.37569), T(11.3438), T(0.0394721)};  // held-out cost 5.2835
template <class T> constexpr T robust_pid[12] = {T(33.719), T(48.2877), T(6.72472), T(0.0809483), T(278.556), T(2.90313), T(28.3542), T(1.93236), T(151.957), T(3.29796), T(28.4094), T(1.21844)};  // held-out cost 4.5371
template <class T> constexpr T robust_stsmc[9] = {T(1.69006), T(0.986071), T(3.66282), T(7.05066), T(3.68919), T(36.5191), T(10.3171), T(13.1414), T(4.32803)};  // held-out cost 6.3373
// END ROBUST GAINS
// BEGIN NOMINAL GAINS (quadsmc tune --write)
// Optuna CMA-ES, 120 evaluations per tuned parameter, tuner seeds 0, 1, 2, paper scenario with noise seeds 0, 1; best of the seeds on held-out noise seeds 2, 3, 4, 5
template <class T> constexpr T nominal_stsmc[9] = {T(1.39014), T(0.707162), T(3.43243), T(14.8544), T(0.937019), T(108.903), T(9.03651), T(7.92385), T(136.155)};  // held-out cost 2.33577
template <class T> constexpr T nominal_gftsmc[27] = {T(0.380157), T(2.21254), T(0.231843), T(2.01456), T(0.973098), T(0.197236), T(0.898081), T(0.394528), T(0.0690518), T(4.27182), T(21.8107), T(1.24953), T(4.47693), T(3.09456), T(0.595688), T(0.943861), T(0.00329711), T(0.0760189), T(2.96384), T(3.48287), T(1.0877), T(6.31641), T(4.38626), T(0.762804), T(0.555169), T(0.128071), T(0.154614)};  // held-out cost 1.7692
template <class T> constexpr T nominal_ntsmc[18] = {T(3.8749), T(10.25), T(1.06775), T(0.00670661), T(11), T(9), T(9.97461), T(2.59528), T(45.0612), T(0.0635826), T(15), T(11), T(6.37327), T(15.5925), T(9.43201), T(0.081439), T(13), T(9)};  // held-out cost 1.79719
template <class T> constexpr T nominal_smc[12] = {T(5.39607), T(1.6515), T(1.40185), T(0.0754934), T(5.3482), T(35.6143), T(0.852835), T(0.015648), T(6.9058), T(5.6637), T(2.95955), T(0.0374793)};  // held-out cost 2.20578
template <class T> constexpr T nominal_pid[12] = {T(36.2874), T(49.9628), T(7.07565), T(0.083123), T(243.511), T(25.518), T(17.3266), T(2.14921), T(45.8728), T(0.540719), T(10.4808), T(1.16387)};  // held-out cost 1.87082
// END NOMINAL GAINS

/// Parameter i of a group of n: the same on x, y, z for the position loop (loop 0); roll = pitch
/// and yaw apart for the attitude loop (loop 1).
template <class T> Vec3<T> gain(const T* g, int n, int i, int loop) {
  return loop == 0 ? Vec3<T>::Constant(g[i]) : Vec3<T>(g[n + i], g[n + i], g[2 * n + i]);
}
}  // namespace tuned

/// The law of one loop with the tuned parameters of `preset`; `loop` 0 = position, 1 = attitude.
template <class T> ChannelLaw<T> default_law(LawKind kind, int loop, Preset preset = Preset::robust) {
  using tuned::gain;
  const bool robust = preset == Preset::robust;
  ChannelLaw<T> law;
  law.kind = kind;
  const T* g = robust ? tuned::robust_gftsmc<T> : tuned::nominal_gftsmc<T>;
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
  g = robust ? tuned::robust_ntsmc<T> : tuned::nominal_ntsmc<T>;
  law.ntsmc.beta = gain(g, 6, 0, loop);
  law.ntsmc.k = gain(g, 6, 1, loop);
  law.ntsmc.eta = gain(g, 6, 2, loop);
  law.ntsmc.phi = gain(g, 6, 3, loop);
  law.ntsmc.p = gain(g, 6, 4, loop);
  law.ntsmc.q = gain(g, 6, 5, loop);
  g = robust ? tuned::robust_smc<T> : tuned::nominal_smc<T>;
  law.smc.c = gain(g, 4, 0, loop);
  law.smc.k = gain(g, 4, 1, loop);
  law.smc.eta = gain(g, 4, 2, loop);
  law.smc.phi = gain(g, 4, 3, loop);
  g = robust ? tuned::robust_pid<T> : tuned::nominal_pid<T>;
  law.pid.kp = gain(g, 4, 0, loop);
  law.pid.ki = gain(g, 4, 1, loop);
  law.pid.kd = gain(g, 4, 2, loop);
  law.pid.i_max = gain(g, 4, 3, loop);
  g = robust ? tuned::robust_stsmc<T> : tuned::nominal_stsmc<T>;
  law.stsmc.c = gain(g, 3, 0, loop);
  law.stsmc.k1 = gain(g, 3, 1, loop);
  law.stsmc.k2 = gain(g, 3, 2, loop);
  // the composite starts as SMC: the linear surface and the exponential reaching law with its gains
  law.composite.linear.c = law.smc.c;
  law.composite.exponential.k = law.smc.k;
  law.composite.exponential.eta = law.smc.eta;
  law.composite.exponential.phi = law.smc.phi;
  return law;
}

template <class T> ChannelLaw<T> default_position_law(LawKind kind, Preset preset = Preset::robust) {
  return default_law<T>(kind, 0, preset);
}
template <class T> ChannelLaw<T> default_attitude_law(LawKind kind, Preset preset = Preset::robust) {
  return default_law<T>(kind, 1, preset);
}

/// Both loops of one kind, with the default inversion and command filter settings.
template <class T> ControllerConfig<T> default_controller_config(LawKind kind, Preset preset = Preset::robust) {
  ControllerConfig<T> c;
  c.position = default_position_law<T>(kind, preset);
  c.attitude = default_attitude_law<T>(kind, preset);
  return c;
}

}  // namespace quadsmc
