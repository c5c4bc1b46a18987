// Default controllers (docs/methods.md#tuning, methods.md#robust-tuning). Two sets, each from one procedure applied
// equally to every kind (python/quadsmc/tune.py): the same optimiser, budget per tuned parameter,
// cost and tuner seeds, and scoring on draws the tuner never saw. `robust` (the default of every
// channel: `quadsmc tune --robust --write`) is tuned on the uncertainty set of methods.md#uncertainty with the
// controllers keeping the nominal model and the limits as rotor saturation; `nominal`
// (`quadsmc tune --write`) on the exact paper scenario, which reproduces the paper's setting.
// This header is the one place the numbers live; Python, the FMUs and the C API read them here.
#pragma once

#include <cstddef>

#include "controller.hpp"

namespace quadsmc {

/// Which tuned set a default controller takes (docs/methods.md#robust-tuning).
enum class Preset { robust, nominal };

namespace tuned {
/// One tuned parameter of a law, by the name its description gives it (parameters.hpp): its value
/// for the position loop (x, y, z alike) and for the attitude loop's roll and pitch, and yaw.
template <class T> struct Tuned {
  const char* name;
  T position, roll_pitch, yaw;
};
// Every parameter of each kind, in its params() order; GFTSMC's gamma1 = rho1 = 1.4 are the paper's
// values, held fixed by the tuner. Fixed for every kind: the paper reaching law and the inversion
// and command filter settings.
// BEGIN ROBUST GAINS (tools/write_defaults.py, from quadsmc tune --robust)
// robust: Optuna CMA-ES, 60 evaluations per tuned parameter, tuner seeds 0, 1, 2, mean + CVaR10 over the nominal scenario and 24 training draws (lhs), limits as rotor saturation; the best of the seeds on 64 validation draws
template <class T> constexpr Tuned<T> robust_indi[] = {  // held-out cost 2.66933
    {"kp", T(16.1234), T(552.082), T(22.0166)},
    {"kd", T(6.05764), T(34.1611), T(4.9914)},
    {"cutoff", T(78.7272), T(8.37384), T(5.67942)},
    {"lag", T(0.0177011), T(0.088798), T(0.0722398)},
    {"rotor_feedback", T(0), T(0), T(0)},
};
template <class T> constexpr Tuned<T> robust_l1[] = {  // held-out cost 1e+06
    {"kp", T(21.5386), T(697.155), T(27.9481)},
    {"kd", T(7.88222), T(45.9523), T(4.71495)},
    {"predictor", T(5.65881), T(7.95157), T(19.6391)},
    {"cutoff", T(164.701), T(1.48543), T(2.00629)},
    {"lag", T(0.0525324), T(0.0363652), T(0.0258886)},
};
template <class T> constexpr Tuned<T> robust_gftsmc[] = {  // held-out cost 5.2343
    {"alpha", T(0.388588), T(7.64104), T(1.38226)},
    {"beta", T(3.63046), T(0.883263), T(1.81366)},
    {"gamma1", T(1.4), T(1.4), T(1.4)},
    {"gamma2", T(0.758063), T(0.812259), T(0.67514)},
    {"k1", T(0.161634), T(3.26286), T(37.8806)},
    {"k2", T(4.26933), T(1.28129), T(2.9153)},
    {"rho1", T(1.4), T(1.4), T(1.4)},
    {"rho2", T(0.838786), T(0.546034), T(0.515873)},
    {"eta", T(1.21116), T(3.34204), T(10.2572)},
    {"phi", T(0.199583), T(0.0298138), T(0.790017)},
    {"eps", T(0.093238), T(0.0284947), T(0.116273)},
};
template <class T> constexpr Tuned<T> robust_ntsmc[] = {  // held-out cost 5.5224
    {"beta", T(6.10699), T(12.0354), T(2.71746)},
    {"p", T(11), T(13), T(13)},
    {"q", T(9), T(9), T(9)},
    {"k", T(16.948), T(64.1333), T(5.49885)},
    {"eta", T(2.2385), T(0.646531), T(10.7278)},
    {"phi", T(0.0224537), T(0.0284412), T(0.526691)},
};
template <class T> constexpr Tuned<T> robust_smc[] = {  // held-out cost 5.2835
    {"c", T(7.3442), T(4.52059), T(4.87853)},
    {"k", T(2.35575), T(7.17094), T(3.37569)},
    {"eta", T(2.29635), T(1.85746), T(11.3438)},
    {"phi", T(0.198671), T(0.27277), T(0.0394721)},
};
template <class T> constexpr Tuned<T> robust_pid[] = {  // held-out cost 4.5371
    {"kp", T(33.719), T(278.556), T(151.957)},
    {"ki", T(48.2877), T(2.90313), T(3.29796)},
    {"kd", T(6.72472), T(28.3542), T(28.4094)},
    {"i_max", T(0.0809483), T(1.93236), T(1.21844)},
};
template <class T> constexpr Tuned<T> robust_stsmc[] = {  // held-out cost 6.3373
    {"c", T(1.69006), T(7.05066), T(10.3171)},
    {"k1", T(0.986071), T(3.68919), T(13.1414)},
    {"k2", T(3.66282), T(36.5191), T(4.32803)},
};
template <class T> constexpr Tuned<T> robust_mellinger[] = {  // held-out cost 5.71198
    {"kp", T(37.1712), T(723.743), T(46.488)},
    {"kd", T(13.077), T(58.0638), T(9.55568)},
    {"ki", T(19.4993), T(16.8725), T(1.49647)},
    {"i_max", T(0.164489), T(3.43196), T(0.427523)},
    {"kdd", T(0.285747), T(0.385033), T(0.431391)},
    {"limit", std::numeric_limits<T>::infinity(), T(226.915), T(57.8149)},
};
template <class T> constexpr Tuned<T> robust_se3[] = {  // held-out cost 8.68382
    {"kp", T(49.932), T(1636.47), T(25.4036)},
    {"kd", T(18.147), T(145.1), T(3.98385)},
};
// END ROBUST GAINS
// BEGIN NOMINAL GAINS (tools/write_defaults.py, from quadsmc tune)
// Optuna CMA-ES, 120 evaluations per tuned parameter, tuner seeds 0, 1, 2, paper scenario with noise seeds 0, 1; best of the seeds on held-out noise seeds 2, 3, 4, 5
template <class T> constexpr Tuned<T> nominal_indi[] = {  // held-out cost 1.01005
    {"kp", T(17.6847), T(328.594), T(39.121)},
    {"kd", T(6.47841), T(13.1848), T(5.71231)},
    {"cutoff", T(240.122), T(5.02302), T(309.419)},
    {"lag", T(0.0229505), T(0.0782806), T(0.0694952)},
    {"rotor_feedback", T(0), T(0), T(0)},
};
template <class T> constexpr Tuned<T> nominal_l1[] = {  // held-out cost 0.962139
    {"kp", T(24.6554), T(312.754), T(29.6076)},
    {"kd", T(7.88598), T(18.0973), T(1.31217)},
    {"predictor", T(1.62072), T(1.35188), T(4.3852)},
    {"cutoff", T(130.141), T(7.59533), T(5.71969)},
    {"lag", T(0.0245171), T(0.00122633), T(0.0591021)},
};
template <class T> constexpr Tuned<T> nominal_gftsmc[] = {  // held-out cost 1.7692
    {"alpha", T(0.380157), T(4.27182), T(2.96384)},
    {"beta", T(2.21254), T(21.8107), T(3.48287)},
    {"gamma1", T(1.4), T(1.4), T(1.4)},
    {"gamma2", T(0.197236), T(0.595688), T(0.762804)},
    {"k1", T(0.231843), T(1.24953), T(1.0877)},
    {"k2", T(2.01456), T(4.47693), T(6.31641)},
    {"rho1", T(1.4), T(1.4), T(1.4)},
    {"rho2", T(0.898081), T(0.943861), T(0.555169)},
    {"eta", T(0.973098), T(3.09456), T(4.38626)},
    {"phi", T(0.0690518), T(0.0760189), T(0.154614)},
    {"eps", T(0.394528), T(0.00329711), T(0.128071)},
};
template <class T> constexpr Tuned<T> nominal_ntsmc[] = {  // held-out cost 1.79719
    {"beta", T(3.8749), T(9.97461), T(6.37327)},
    {"p", T(11), T(15), T(13)},
    {"q", T(9), T(11), T(9)},
    {"k", T(10.25), T(2.59528), T(15.5925)},
    {"eta", T(1.06775), T(45.0612), T(9.43201)},
    {"phi", T(0.00670661), T(0.0635826), T(0.081439)},
};
template <class T> constexpr Tuned<T> nominal_smc[] = {  // held-out cost 2.20578
    {"c", T(5.39607), T(5.3482), T(6.9058)},
    {"k", T(1.6515), T(35.6143), T(5.6637)},
    {"eta", T(1.40185), T(0.852835), T(2.95955)},
    {"phi", T(0.0754934), T(0.015648), T(0.0374793)},
};
template <class T> constexpr Tuned<T> nominal_pid[] = {  // held-out cost 1.87082
    {"kp", T(36.2874), T(243.511), T(45.8728)},
    {"ki", T(49.9628), T(25.518), T(0.540719)},
    {"kd", T(7.07565), T(17.3266), T(10.4808)},
    {"i_max", T(0.083123), T(2.14921), T(1.16387)},
};
template <class T> constexpr Tuned<T> nominal_stsmc[] = {  // held-out cost 2.33577
    {"c", T(1.39014), T(14.8544), T(9.03651)},
    {"k1", T(0.707162), T(0.937019), T(7.92385)},
    {"k2", T(3.43243), T(108.903), T(136.155)},
};
template <class T> constexpr Tuned<T> nominal_mellinger[] = {  // held-out cost 3.19694
    {"kp", T(49.9944), T(322.771), T(24.4813)},
    {"kd", T(17.3199), T(25.0629), T(2.58642)},
    {"ki", T(0.014469), T(181.413), T(0.356015)},
    {"i_max", T(0.159937), T(0.175956), T(0.0115579)},
    {"kdd", T(0.488025), T(0.016719), T(0.118895)},
    {"limit", std::numeric_limits<T>::infinity(), T(226.915), T(57.8149)},
};
template <class T> constexpr Tuned<T> nominal_se3[] = {  // held-out cost 3.43934
    {"kp", T(49.7043), T(331.634), T(56.0216)},
    {"kd", T(19.3934), T(34.9818), T(6.94888)},
};
// END NOMINAL GAINS

/// Whether two names are equal (constexpr, for the checks below).
constexpr bool same_name(const char* a, const char* b) {
  while (*a && *a == *b) ++a, ++b;
  return *a == *b;
}

/// Whether every entry of `values` names a parameter of Law once and every parameter has an entry.
template <class Law, std::size_t N> constexpr bool covers(const Tuned<double> (&values)[N]) {
  constexpr auto params = Law::params();
  if (N != params.size()) return false;
  for (const auto& p : params) {
    std::size_t found = 0;
    for (const auto& v : values) found += same_name(p.name, v.name) ? 1 : 0;
    if (found != 1) return false;
  }
  return true;
}

/// The law's parameters from a tuned table, by name: the same on x, y, z for the position loop
/// (loop 0); roll = pitch and yaw apart for the attitude loop (loop 1).
template <class Law, class T, std::size_t N> void assign(Law& law, const Tuned<T> (&values)[N], int loop) {
  for (const auto& p : Law::params())
    for (const auto& v : values)
      if (same_name(p.name, v.name))
        law.*(p.member) = loop == 0 ? Vec3<T>::Constant(v.position) : Vec3<T>(v.roll_pitch, v.roll_pitch, v.yaw);
}

// Every table gives every parameter of its law, once: a renamed or missing parameter does not compile.
static_assert(covers<GFTSMC<double>>(robust_gftsmc<double>) && covers<GFTSMC<double>>(nominal_gftsmc<double>));
static_assert(covers<NTSMC<double>>(robust_ntsmc<double>) && covers<NTSMC<double>>(nominal_ntsmc<double>));
static_assert(covers<SMC<double>>(robust_smc<double>) && covers<SMC<double>>(nominal_smc<double>));
static_assert(covers<PID<double>>(robust_pid<double>) && covers<PID<double>>(nominal_pid<double>));
static_assert(covers<STSMC<double>>(robust_stsmc<double>) && covers<STSMC<double>>(nominal_stsmc<double>));
static_assert(covers<Mellinger<double>>(robust_mellinger<double>) && covers<Mellinger<double>>(nominal_mellinger<double>));
static_assert(covers<SE3<double>>(robust_se3<double>) && covers<SE3<double>>(nominal_se3<double>));
static_assert(covers<INDI<double>>(robust_indi<double>) && covers<INDI<double>>(nominal_indi<double>));
static_assert(covers<L1<double>>(robust_l1<double>) && covers<L1<double>>(nominal_l1<double>));
}  // namespace tuned

/// The law of one loop with the tuned parameters of `preset`; `loop` 0 = position, 1 = attitude.
template <class T> ChannelLaw<T> default_law(LawKind kind, int loop, Preset preset = Preset::robust) {
  using namespace tuned;
  const bool robust = preset == Preset::robust;
  ChannelLaw<T> law;
  law.kind = kind;
  // the tables of the kinds compiled in (QUADSMC_LAWS, laws.hpp); the composite starts from SMC's
  const auto set = [&](LawKind k, auto& gains, const auto& robust_table, const auto& nominal_table) {
    if (compiled(k) || (k == LawKind::smc && compiled(LawKind::composite))) assign(gains, robust ? robust_table : nominal_table, loop);
  };
  set(LawKind::gftsmc, law.gftsmc, robust_gftsmc<T>, nominal_gftsmc<T>), set(LawKind::ntsmc, law.ntsmc, robust_ntsmc<T>, nominal_ntsmc<T>);
  set(LawKind::smc, law.smc, robust_smc<T>, nominal_smc<T>), set(LawKind::pid, law.pid, robust_pid<T>, nominal_pid<T>);
  set(LawKind::stsmc, law.stsmc, robust_stsmc<T>, nominal_stsmc<T>);
  set(LawKind::mellinger, law.mellinger, robust_mellinger<T>, nominal_mellinger<T>), set(LawKind::se3, law.se3, robust_se3<T>, nominal_se3<T>);
  set(LawKind::indi, law.indi, robust_indi<T>, nominal_indi<T>), set(LawKind::l1, law.l1, robust_l1<T>, nominal_l1<T>);
  law.gftsmc.form = Reaching::paper;
  // the composite starts as SMC: the linear surface and the exponential reaching law with its gains
  law.composite.linear = law.smc.surface_piece();
  law.composite.exponential = law.smc.reaching_piece();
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
