// Default controllers (docs/methods.md#tuning, methods.md#robust-tuning). Two sets per vehicle, each from one
// procedure applied equally to every kind (python/quadsmc/tune.py): the same optimiser, budget per tuned
// parameter, cost and tuner seeds, and scoring on draws the tuner never saw. `robust` (the default of
// every channel: `quadsmc tune --robust`) is tuned on the uncertainty set of methods.md#uncertainty-set with
// the controllers keeping the nominal model and the limits as rotor saturation; `nominal` (`quadsmc
// tune`) on the exact paper scenario, which reproduces the paper's setting. `crazyflie_robust` and
// `crazyflie_nominal` are the same two procedures on the Crazyflie study (`--scenario crazyflie`,
// methods.md#crazyflie-study); `paper_flight_robust` and `crazyflie_flight_robust` the robust procedure in
// each vehicle's flight loop (`--scenario paper_flight`, `crazyflie_flight`: methods.md#flight-loop-study).
// tools/write_defaults.py writes each block from a study's tune.json.
// This header is the one place the numbers live; Python, the FMUs and the C API read them here.
#pragma once

#include <cstddef>

#include "controller.hpp"

namespace quadsmc {

/// Which tuned set a default controller takes (docs/methods.md#robust-tuning): the paper vehicle's
/// robust and nominal sets, and those of the Crazyflie study (methods.md#crazyflie-study), tuned by the
/// same two procedures on that vehicle, its task and its uncertainty set.
enum class Preset { robust, nominal, crazyflie_robust, crazyflie_nominal, paper_flight_robust, crazyflie_flight_robust };
inline constexpr const char* preset_names[] = {"robust", "nominal", "crazyflie_robust", "crazyflie_nominal",
                                               "paper_flight_robust", "crazyflie_flight_robust"};
inline constexpr int preset_count = 6;
inline constexpr const char* preset_list =
    "robust, nominal, crazyflie_robust, crazyflie_nominal, paper_flight_robust, crazyflie_flight_robust";
/// The preset called `name`; false (and `out` untouched) when no preset has that name.
inline bool preset_from_name(const char* name, Preset& out) {
  for (int i = 0; i < preset_count; ++i) {
    const char *a = name, *b = preset_names[i];
    while (a && *a && *a == *b) ++a, ++b;
    if (a && *a == *b) {
      out = static_cast<Preset>(i);
      return true;
    }
  }
  return false;
}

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
// BEGIN CRAZYFLIE ROBUST GAINS (tools/write_defaults.py, from quadsmc tune --robust --scenario crazyflie)
// robust: Optuna CMA-ES, 60 evaluations per tuned parameter, tuner seeds 0, 1, 2, mean + CVaR10 over the nominal Crazyflie scenario and 24 training draws (lhs), limits as rotor saturation; the best of the seeds on 64 validation draws
template <class T> constexpr Tuned<T> crazyflie_robust_gftsmc[] = {  // held-out cost 6.8229
    {"alpha", T(8.16956), T(1.15125), T(9.59202)},
    {"beta", T(3.44055), T(0.50134), T(1.43903)},
    {"gamma1", T(1.4), T(1.4), T(1.4)},
    {"gamma2", T(0.391583), T(0.78248), T(0.892959)},
    {"k1", T(0.683442), T(0.957012), T(4.23399)},
    {"k2", T(1.54548), T(1.58234), T(6.52678)},
    {"rho1", T(1.4), T(1.4), T(1.4)},
    {"rho2", T(0.570221), T(0.539399), T(0.51572)},
    {"eta", T(1.23627), T(0.798993), T(0.902486)},
    {"phi", T(0.808945), T(0.0571503), T(0.443718)},
    {"eps", T(0.414069), T(0.105553), T(0.0424429)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_ntsmc[] = {  // held-out cost 7.00902
    {"beta", T(1.40029), T(2.98718), T(2.17288)},
    {"p", T(15), T(15), T(9)},
    {"q", T(11), T(13), T(7)},
    {"k", T(5.16573), T(2.81033), T(5.05095)},
    {"eta", T(2.36726), T(0.932181), T(1.06758)},
    {"phi", T(0.0355313), T(0.284192), T(0.131914)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_smc[] = {  // held-out cost 8.78399
    {"c", T(4.51684), T(1.95759), T(1.62976)},
    {"k", T(0.962476), T(1.01093), T(6.99796)},
    {"eta", T(2.32032), T(1.34973), T(4.23601)},
    {"phi", T(0.153154), T(0.0933428), T(0.0603362)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_pid[] = {  // held-out cost 4.61975
    {"kp", T(17.796), T(408.324), T(152.558)},
    {"ki", T(38.8986), T(3.52628), T(29.0104)},
    {"kd", T(5.49503), T(302.192), T(45.2231)},
    {"i_max", T(0.0625761), T(2.06654), T(5.53216)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_stsmc[] = {  // held-out cost 2.43718
    {"c", T(2.60372), T(2.56834), T(1.83025)},
    {"k1", T(3.24644), T(1.89677), T(14.4766)},
    {"k2", T(0.97366), T(0.685558), T(1.26959)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_mellinger[] = {  // held-out cost 3.63166
    {"kp", T(34.1941), T(659.124), T(94.2146)},
    {"kd", T(12.0039), T(171.607), T(29.805)},
    {"ki", T(19.8807), T(1.88085), T(1.15382)},
    {"i_max", T(3.89826), T(0.0489748), T(5.0909)},
    {"kdd", T(0.461086), T(0.923238), T(0.233216)},
    {"limit", std::numeric_limits<T>::infinity(), T(226.915), T(57.8149)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_se3[] = {  // held-out cost 6.58351
    {"kp", T(46.8444), T(1809.44), T(90.5939)},
    {"kd", T(28.2061), T(445.668), T(56.9689)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_indi[] = {  // held-out cost 1e+06
    {"kp", T(10.8077), T(675.187), T(104.453)},
    {"kd", T(6.45667), T(121.74), T(50.2383)},
    {"cutoff", T(176.695), T(15.4271), T(34.4501)},
    {"lag", T(0.149948), T(0.125764), T(0.109024)},
    {"rotor_feedback", T(0), T(0), T(0)},
};
template <class T> constexpr Tuned<T> crazyflie_robust_l1[] = {  // held-out cost 1e+06
    {"kp", T(12.4), T(549.622), T(69.4235)},
    {"kd", T(6.76323), T(104.123), T(28.7569)},
    {"predictor", T(7.24093), T(0.234311), T(37.2804)},
    {"cutoff", T(74.7997), T(5.56059), T(5.76202)},
    {"lag", T(0.19545), T(0.163182), T(0.0711611)},
};
// END CRAZYFLIE ROBUST GAINS
// BEGIN CRAZYFLIE NOMINAL GAINS (tools/write_defaults.py, from quadsmc tune --scenario crazyflie)
// Optuna CMA-ES, 120 evaluations per tuned parameter, tuner seeds 0, 1, 2, the Crazyflie study's scenario with noise seeds 0, 1; best of the seeds on held-out noise seeds 2, 3, 4, 5
template <class T> constexpr Tuned<T> crazyflie_nominal_gftsmc[] = {  // held-out cost 1.83362
    {"alpha", T(0.146881), T(1.54022), T(3.36873)},
    {"beta", T(2.42672), T(0.935524), T(0.713376)},
    {"gamma1", T(1.4), T(1.4), T(1.4)},
    {"gamma2", T(0.724418), T(0.751767), T(0.865447)},
    {"k1", T(0.377399), T(0.562999), T(7.49964)},
    {"k2", T(2.94459), T(0.809859), T(2.97021)},
    {"rho1", T(1.4), T(1.4), T(1.4)},
    {"rho2", T(0.653965), T(0.755673), T(0.228691)},
    {"eta", T(0.596634), T(0.984531), T(1.87368)},
    {"phi", T(0.0280788), T(0.885458), T(0.00568643)},
    {"eps", T(0.179207), T(0.0332778), T(0.0270631)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_ntsmc[] = {  // held-out cost 1.99667
    {"beta", T(1.12969), T(2.0118), T(7.52011)},
    {"p", T(13), T(13), T(11)},
    {"q", T(9), T(9), T(9)},
    {"k", T(7.78273), T(2.27331), T(2.28171)},
    {"eta", T(1.1096), T(3.91681), T(3.61014)},
    {"phi", T(0.00856385), T(1.00593), T(0.288359)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_smc[] = {  // held-out cost 2.08835
    {"c", T(3.61351), T(2.61486), T(2.09452)},
    {"k", T(2.19537), T(0.597645), T(2.60733)},
    {"eta", T(1.0548), T(2.39931), T(2.66796)},
    {"phi", T(0.029994), T(1.17022), T(0.541124)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_pid[] = {  // held-out cost 2.08517
    {"kp", T(26.0902), T(10.0378), T(50.8737)},
    {"ki", T(45.3748), T(6.19616), T(32.5228)},
    {"kd", T(6.92371), T(192.765), T(12.1987)},
    {"i_max", T(0.129169), T(0.397613), T(4.33116)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_stsmc[] = {  // held-out cost 1.34745
    {"c", T(2.79884), T(2.98499), T(4.18196)},
    {"k1", T(2.70433), T(2.55303), T(28.2605)},
    {"k2", T(0.910129), T(1.31505), T(1.44469)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_mellinger[] = {  // held-out cost 1.79301
    {"kp", T(49.6502), T(835.217), T(56.3183)},
    {"kd", T(19.4053), T(152.697), T(65.911)},
    {"ki", T(19.9083), T(2.20658), T(7.27619)},
    {"i_max", T(0.0515294), T(0.0400448), T(0.777404)},
    {"kdd", T(0.0980901), T(0.429031), T(0.447209)},
    {"limit", std::numeric_limits<T>::infinity(), T(226.915), T(57.8149)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_se3[] = {  // held-out cost 2.98678
    {"kp", T(49.9683), T(438.698), T(47.004)},
    {"kd", T(21.7407), T(91.9471), T(13.3574)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_indi[] = {  // held-out cost 0.888781
    {"kp", T(58.4086), T(740.484), T(54.8238)},
    {"kd", T(23.7341), T(128.138), T(20.4002)},
    {"cutoff", T(6.70434), T(10.5529), T(22.1647)},
    {"lag", T(0.134934), T(0.151199), T(0.133548)},
    {"rotor_feedback", T(0), T(0), T(0)},
};
template <class T> constexpr Tuned<T> crazyflie_nominal_l1[] = {  // held-out cost 0.92051
    {"kp", T(54.9572), T(1027.1), T(71.0399)},
    {"kd", T(24.2353), T(180.902), T(24.4332)},
    {"predictor", T(60.3356), T(0.408195), T(0.225837)},
    {"cutoff", T(49.3615), T(414.225), T(53.4709)},
    {"lag", T(0.160358), T(0.185574), T(0.140827)},
};
// END CRAZYFLIE NOMINAL GAINS
// BEGIN PAPER FLIGHT ROBUST GAINS (tools/write_defaults.py, from quadsmc tune --robust --scenario paper_flight)
// robust: Optuna CMA-ES, 20 evaluations per tuned parameter, tuner seeds 0, 1, mean + CVaR10 over the nominal scenario in its flight loop and 24 training draws (lhs) + 8 of the hard corner, limits as rotor saturation, chattering priced; the best of the seeds on 64 validation draws
template <class T> constexpr Tuned<T> paper_flight_robust_gftsmc[] = {  // held-out cost 25.285 (gftsmc_observer)
    {"alpha", T(0.611184), T(1.19623), T(2.60848)},
    {"beta", T(0.940311), T(2.82915), T(1.48457)},
    {"gamma1", T(1.4), T(1.4), T(1.4)},
    {"gamma2", T(0.833883), T(0.230562), T(0.613102)},
    {"k1", T(1.40081), T(26.5817), T(1.19007)},
    {"k2", T(0.429462), T(3.87928), T(2.46086)},
    {"rho1", T(1.4), T(1.4), T(1.4)},
    {"rho2", T(0.862523), T(0.745395), T(0.32938)},
    {"eta", T(0.197738), T(0.875429), T(1.28992)},
    {"phi", T(0.252663), T(0.0682651), T(0.784587)},
    {"eps", T(0.038538), T(0.0847671), T(0.00299233)},
    {"position_observer_bandwidth", T(14.2016), T(0), T(0)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_ntsmc[] = {  // held-out cost 25.0863 (ntsmc_observer)
    {"beta", T(1.12829), T(24.0893), T(1.6636)},
    {"p", T(9), T(15), T(9)},
    {"q", T(7), T(11), T(5)},
    {"k", T(2.57722), T(48.247), T(1.67879)},
    {"eta", T(2.24925), T(80.584), T(8.05147)},
    {"phi", T(1.62676), T(0.0765346), T(0.105438)},
    {"position_observer_bandwidth", T(14.0209), T(0), T(0)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_smc[] = {  // held-out cost 25.3762 (smc_observer)
    {"c", T(2.09348), T(29.7516), T(4.84787)},
    {"k", T(0.987647), T(17.0397), T(6.73739)},
    {"eta", T(1.41081), T(10.7295), T(2.14443)},
    {"phi", T(1.14546), T(0.376238), T(0.292469)},
    {"position_observer_bandwidth", T(8.40491), T(0), T(0)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_pid[] = {  // held-out cost 16.2883
    {"kp", T(16.2696), T(14.043), T(118.253)},
    {"ki", T(16.623), T(2.45446), T(51.9222)},
    {"kd", T(5.5934), T(14.0506), T(31.4133)},
    {"i_max", T(0.382211), T(0.807132), T(0.076205)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_stsmc[] = {  // held-out cost 29.989
    {"c", T(1.35822), T(8.75365), T(8.45314)},
    {"k1", T(1.17321), T(19.1073), T(1.70905)},
    {"k2", T(2.15588), T(652.383), T(0.993842)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_mellinger[] = {  // held-out cost 19.2162
    {"kp", T(40.6236), T(215.892), T(32.5877)},
    {"kd", T(13.2593), T(20.8423), T(7.00219)},
    {"ki", T(1.55936), T(2.3306), T(0.249081)},
    {"i_max", T(3.79029), T(1.25946), T(0.740684)},
    {"kdd", T(0.352906), T(0.117414), T(0.510721)},
    {"limit", std::numeric_limits<T>::infinity(), T(226.915), T(57.8149)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_se3[] = {  // held-out cost 17.5506
    {"kp", T(32.1249), T(280.637), T(37.8167)},
    {"kd", T(13.9422), T(54.1977), T(25.8821)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_indi[] = {  // held-out cost 8.50022
    {"kp", T(4.43174), T(195.415), T(18.5993)},
    {"kd", T(3.19337), T(16.3116), T(5.5015)},
    {"cutoff", T(33.5394), T(20.4271), T(26.0298)},
    {"lag", T(0.0473895), T(0.0641952), T(0.0425069)},
    {"rotor_feedback", T(0), T(0), T(0)},
};
template <class T> constexpr Tuned<T> paper_flight_robust_l1[] = {  // held-out cost 9.04637
    {"kp", T(9.31814), T(225.703), T(17.7733)},
    {"kd", T(4.82279), T(21.1286), T(8.1891)},
    {"predictor", T(0.907279), T(15.4815), T(6.74837)},
    {"cutoff", T(14.8829), T(20.223), T(3.24742)},
    {"lag", T(0.0634067), T(0.0718044), T(0.0192792)},
};
// END PAPER FLIGHT ROBUST GAINS
// BEGIN CRAZYFLIE FLIGHT ROBUST GAINS (tools/write_defaults.py, from quadsmc tune --robust --scenario crazyflie_flight)
// robust: Optuna CMA-ES, 20 evaluations per tuned parameter, tuner seeds 0, 1, mean + CVaR10 over the nominal Crazyflie scenario in its flight loop and 24 training draws (lhs) + 8 of the hard corner, limits as rotor saturation, chattering priced; the best of the seeds on 64 validation draws
template <class T> constexpr Tuned<T> crazyflie_flight_robust_gftsmc[] = {  // held-out cost 30.4699 (gftsmc_observer)
    {"alpha", T(0.114489), T(0.692368), T(0.5)},
    {"beta", T(1.25541), T(2.60511), T(0.634654)},
    {"gamma1", T(1.4), T(1.4), T(1.4)},
    {"gamma2", T(0.95), T(0.934114), T(0.691576)},
    {"k1", T(0.473712), T(0.5), T(2.80253)},
    {"k2", T(1.89643), T(54.8998), T(0.5)},
    {"rho1", T(1.4), T(1.4), T(1.4)},
    {"rho2", T(0.845325), T(0.669683), T(0.915326)},
    {"eta", T(0.212261), T(36.6975), T(2.05957)},
    {"phi", T(1.39833), T(0.0146858), T(0.0307506)},
    {"eps", T(0.001), T(0.00151926), T(0.001)},
    {"position_observer_bandwidth", T(2), T(0), T(0)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_ntsmc[] = {  // held-out cost 1e+06 (ntsmc_observer)
    {"beta", T(1.75453), T(0.719351), T(5.42319)},
    {"p", T(13), T(15), T(11)},
    {"q", T(9), T(11), T(9)},
    {"k", T(3.94777), T(21.9421), T(12.1943)},
    {"eta", T(0.648419), T(26.4043), T(23.4846)},
    {"phi", T(0.0744487), T(0.0692268), T(0.39935)},
    {"position_observer_bandwidth", T(3.5046), T(0), T(0)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_smc[] = {  // held-out cost 11.1367 (smc_observer)
    {"c", T(2.73989), T(1.8172), T(3.25501)},
    {"k", T(0.996971), T(6.71143), T(5.61701)},
    {"eta", T(0.308068), T(27.2396), T(0.644428)},
    {"phi", T(0.258388), T(0.139738), T(0.385165)},
    {"position_observer_bandwidth", T(5.97359), T(0), T(0)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_pid[] = {  // held-out cost 12.9282
    {"kp", T(15.1344), T(137.091), T(12.124)},
    {"ki", T(5.47123), T(44.8671), T(214.178)},
    {"kd", T(4.36024), T(92.1836), T(21.3419)},
    {"i_max", T(5.66533), T(0.892538), T(0.446327)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_stsmc[] = {  // held-out cost 43.7203
    {"c", T(0.566098), T(100.545), T(3.34769)},
    {"k1", T(1.09649), T(8.01436), T(4.96975)},
    {"k2", T(1.74151), T(24.3452), T(21.9781)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_mellinger[] = {  // held-out cost 18.7675
    {"kp", T(12.4413), T(414.761), T(48.1149)},
    {"kd", T(8.71557), T(130.002), T(113.239)},
    {"ki", T(4.22424), T(0.0523826), T(44.5373)},
    {"i_max", T(3.5218), T(0.0500016), T(0.135121)},
    {"kdd", T(0.677192), T(0.156797), T(0.366469)},
    {"limit", std::numeric_limits<T>::infinity(), T(226.915), T(57.8149)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_se3[] = {  // held-out cost 25.7036
    {"kp", T(12.9312), T(145.583), T(34.7955)},
    {"kd", T(4.34088), T(42.3826), T(21.2729)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_indi[] = {  // held-out cost 22.1374
    {"kp", T(4.20333), T(69.4966), T(40.4227)},
    {"kd", T(6.27175), T(17.3588), T(12.1409)},
    {"cutoff", T(77.1057), T(61.8048), T(41.4574)},
    {"lag", T(0.215296), T(0.172262), T(0.131553)},
    {"rotor_feedback", T(0), T(0), T(0)},
};
template <class T> constexpr Tuned<T> crazyflie_flight_robust_l1[] = {  // held-out cost 7.62515
    {"kp", T(6.64717), T(201.989), T(48.7412)},
    {"kd", T(6.5401), T(43.8578), T(31.2705)},
    {"predictor", T(0.399198), T(17.9551), T(3.486)},
    {"cutoff", T(62.118), T(7.01542), T(2.02525)},
    {"lag", T(0.185241), T(0.142081), T(0.0660867)},
};
// END CRAZYFLIE FLIGHT ROBUST GAINS

/// Whether two names are equal (constexpr, for the checks below).
constexpr bool same_name(const char* a, const char* b) {
  while (*a && *a == *b) ++a, ++b;
  return *a == *b;
}

/// Whether `name` is one of the controller's options (ControllerConfig::settings()): a table row of that
/// name is an option the preset's kind carries besides its gains (the position loop's disturbance
/// observer where the variant with it was chosen, docs/methods.md#observer-in-the-defaults), its
/// value in the position column.
constexpr bool is_option(const char* name) {
  for (const auto& s : ControllerConfig<double>::settings())
    if (same_name(s.name, name)) return true;
  return false;
}

/// Whether every entry of `values` names a parameter of Law or a controller option once and every
/// parameter has an entry.
template <class Law, std::size_t N> constexpr bool covers(const Tuned<double> (&values)[N]) {
  constexpr auto params = Law::params();
  std::size_t options = 0;
  for (const auto& v : values) {
    if (!is_option(v.name)) continue;
    std::size_t found = 0;
    for (const auto& w : values) found += same_name(v.name, w.name) ? 1 : 0;
    if (found != 1) return false;
    ++options;
  }
  if (N != params.size() + options) return false;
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
static_assert(covers<GFTSMC<double>>(robust_gftsmc<double>) && covers<GFTSMC<double>>(nominal_gftsmc<double>) &&
              covers<GFTSMC<double>>(crazyflie_robust_gftsmc<double>) && covers<GFTSMC<double>>(crazyflie_nominal_gftsmc<double>) &&
              covers<GFTSMC<double>>(paper_flight_robust_gftsmc<double>) && covers<GFTSMC<double>>(crazyflie_flight_robust_gftsmc<double>));
static_assert(covers<NTSMC<double>>(robust_ntsmc<double>) && covers<NTSMC<double>>(nominal_ntsmc<double>) &&
              covers<NTSMC<double>>(crazyflie_robust_ntsmc<double>) && covers<NTSMC<double>>(crazyflie_nominal_ntsmc<double>) &&
              covers<NTSMC<double>>(paper_flight_robust_ntsmc<double>) && covers<NTSMC<double>>(crazyflie_flight_robust_ntsmc<double>));
static_assert(covers<SMC<double>>(robust_smc<double>) && covers<SMC<double>>(nominal_smc<double>) &&
              covers<SMC<double>>(crazyflie_robust_smc<double>) && covers<SMC<double>>(crazyflie_nominal_smc<double>) &&
              covers<SMC<double>>(paper_flight_robust_smc<double>) && covers<SMC<double>>(crazyflie_flight_robust_smc<double>));
static_assert(covers<PID<double>>(robust_pid<double>) && covers<PID<double>>(nominal_pid<double>) &&
              covers<PID<double>>(crazyflie_robust_pid<double>) && covers<PID<double>>(crazyflie_nominal_pid<double>) &&
              covers<PID<double>>(paper_flight_robust_pid<double>) && covers<PID<double>>(crazyflie_flight_robust_pid<double>));
static_assert(covers<STSMC<double>>(robust_stsmc<double>) && covers<STSMC<double>>(nominal_stsmc<double>) &&
              covers<STSMC<double>>(crazyflie_robust_stsmc<double>) && covers<STSMC<double>>(crazyflie_nominal_stsmc<double>) &&
              covers<STSMC<double>>(paper_flight_robust_stsmc<double>) && covers<STSMC<double>>(crazyflie_flight_robust_stsmc<double>));
static_assert(covers<Mellinger<double>>(robust_mellinger<double>) && covers<Mellinger<double>>(nominal_mellinger<double>) &&
              covers<Mellinger<double>>(crazyflie_robust_mellinger<double>) && covers<Mellinger<double>>(crazyflie_nominal_mellinger<double>) &&
              covers<Mellinger<double>>(paper_flight_robust_mellinger<double>) && covers<Mellinger<double>>(crazyflie_flight_robust_mellinger<double>));
static_assert(covers<SE3<double>>(robust_se3<double>) && covers<SE3<double>>(nominal_se3<double>) &&
              covers<SE3<double>>(crazyflie_robust_se3<double>) && covers<SE3<double>>(crazyflie_nominal_se3<double>) &&
              covers<SE3<double>>(paper_flight_robust_se3<double>) && covers<SE3<double>>(crazyflie_flight_robust_se3<double>));
static_assert(covers<INDI<double>>(robust_indi<double>) && covers<INDI<double>>(nominal_indi<double>) &&
              covers<INDI<double>>(crazyflie_robust_indi<double>) && covers<INDI<double>>(crazyflie_nominal_indi<double>) &&
              covers<INDI<double>>(paper_flight_robust_indi<double>) && covers<INDI<double>>(crazyflie_flight_robust_indi<double>));
static_assert(covers<L1<double>>(robust_l1<double>) && covers<L1<double>>(nominal_l1<double>) &&
              covers<L1<double>>(crazyflie_robust_l1<double>) && covers<L1<double>>(crazyflie_nominal_l1<double>) &&
              covers<L1<double>>(paper_flight_robust_l1<double>) && covers<L1<double>>(crazyflie_flight_robust_l1<double>));

/// Calls f(kind, gains, table) with `preset`'s table of every kind compiled in (QUADSMC_LAWS, laws.hpp) and
/// that kind's member of `law`; the composite's table is SMC's.
template <class T, class F> void for_each_table(ChannelLaw<T>& law, Preset preset, F&& f) {
  const auto set = [&](LawKind k, auto& gains, const auto& robust, const auto& nominal, const auto& cf_robust,
                       const auto& cf_nominal, const auto& paper_flight, const auto& cf_flight) {
    if (!(compiled(k) || (k == LawKind::smc && compiled(LawKind::composite)))) return;
    switch (preset) {
      case Preset::robust: f(k, gains, robust); break;
      case Preset::nominal: f(k, gains, nominal); break;
      case Preset::crazyflie_robust: f(k, gains, cf_robust); break;
      case Preset::crazyflie_nominal: f(k, gains, cf_nominal); break;
      case Preset::paper_flight_robust: f(k, gains, paper_flight); break;
      case Preset::crazyflie_flight_robust: f(k, gains, cf_flight); break;
    }
  };
#define QUADSMC_PRESET_TABLES(kind)                                                                         \
  robust_##kind<T>, nominal_##kind<T>, crazyflie_robust_##kind<T>, crazyflie_nominal_##kind<T>, paper_flight_robust_##kind<T>, \
      crazyflie_flight_robust_##kind<T>
  set(LawKind::gftsmc, law.gftsmc, QUADSMC_PRESET_TABLES(gftsmc)), set(LawKind::ntsmc, law.ntsmc, QUADSMC_PRESET_TABLES(ntsmc));
  set(LawKind::smc, law.smc, QUADSMC_PRESET_TABLES(smc)), set(LawKind::pid, law.pid, QUADSMC_PRESET_TABLES(pid));
  set(LawKind::stsmc, law.stsmc, QUADSMC_PRESET_TABLES(stsmc));
  set(LawKind::mellinger, law.mellinger, QUADSMC_PRESET_TABLES(mellinger)), set(LawKind::se3, law.se3, QUADSMC_PRESET_TABLES(se3));
  set(LawKind::indi, law.indi, QUADSMC_PRESET_TABLES(indi)), set(LawKind::l1, law.l1, QUADSMC_PRESET_TABLES(l1));
#undef QUADSMC_PRESET_TABLES
}
}  // namespace tuned

/// The preset every channel ships by default (Python, scenario files, the FMUs, the C API, the
/// firmware): the paper vehicle's sets tuned in its flight loop (docs/methods.md#flight-loop-study).
/// The ideal-loop `robust` and the paper's `nominal` sets stay available by name.
inline constexpr Preset default_preset = Preset::paper_flight_robust;

/// The law of one loop with the tuned parameters of `preset`; `loop` 0 = position, 1 = attitude.
template <class T> ChannelLaw<T> default_law(LawKind kind, int loop, Preset preset = default_preset) {
  ChannelLaw<T> law;
  law.kind = kind;
  tuned::for_each_table(law, preset, [&](LawKind, auto& gains, const auto& table) { tuned::assign(gains, table, loop); });
  law.gftsmc.form = Reaching::paper;
  // the composite starts as SMC: the linear surface and the exponential reaching law with its gains
  law.composite.linear = law.smc.surface_piece();
  law.composite.exponential = law.smc.reaching_piece();
  return law;
}

template <class T> ChannelLaw<T> default_position_law(LawKind kind, Preset preset = default_preset) {
  return default_law<T>(kind, 0, preset);
}
template <class T> ChannelLaw<T> default_attitude_law(LawKind kind, Preset preset = default_preset) {
  return default_law<T>(kind, 1, preset);
}

/// Both loops of one kind, with the default inversion and command filter settings and the options
/// the preset's table of that kind carries (its rows that name a controller option).
template <class T> ControllerConfig<T> default_controller_config(LawKind kind, Preset preset = default_preset) {
  ControllerConfig<T> c;
  c.position = default_position_law<T>(kind, preset);
  c.attitude = default_attitude_law<T>(kind, preset);
  ChannelLaw<T> scratch;
  tuned::for_each_table(scratch, preset, [&](LawKind k, auto&, const auto& table) {
    if (!(k == kind || (kind == LawKind::composite && k == LawKind::smc))) return;  // the composite starts as SMC
    for (const auto& row : table)
      for (const auto& s : ControllerConfig<T>::settings())
        if (tuned::same_name(s.name, row.name)) c.*(s.member) = row.position;
  });
  return c;
}

}  // namespace quadsmc
