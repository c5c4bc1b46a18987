// Bindings of the wind as an air velocity (docs/theory.md#wind): Dryden turbulence and the discrete
// gust, sampled along a run for studies and for their verification.
#include "common.hpp"

namespace quadsmc_py {

namespace {
double w20_from(py::handle h) {
  if (py::isinstance<py::str>(h)) {
    const std::string s = h.cast<std::string>();
    if (s == "light") return dryden::light;
    if (s == "moderate") return dryden::moderate;
    if (s == "severe") return dryden::severe;
    value_error("wind_speed_6m must be a number (m/s) or 'light', 'moderate', 'severe' (got '" + s + "')");
  }
  return to_scalar("wind_speed_6m", h);
}
}  // namespace

void bind_wind(py::module_& m) {
  m.def("dryden_scales", [](T altitude, py::handle w20) {
    TurbulenceParams p;
    p.altitude = altitude;
    p.wind_speed_6m = w20_from(w20);
    raise_if(validate(p, "turbulence"));
    Vec3<T> sigma, length;
    dryden::scales(p.altitude, p.wind_speed_6m, sigma, length);
    py::dict d;
    d["sigma"] = to_array<3>(sigma);
    d["length"] = to_array<3>(length);
    return d;
  }, py::arg("altitude"), py::arg("wind_speed_6m") = "light",
  "Dryden intensities sigma (m/s) and length scales L (m), longitudinal, lateral, vertical, of MIL-F-8785C /\n"
  "MIL-HDBK-1797 at low altitude (docs/theory.md#wind): altitude in (0, 304.8] m (below 3.048 m, the 3.048 m\n"
  "values), wind_speed_6m in m/s or 'light' (7.72), 'moderate' (15.4), 'severe' (23.2).");
  m.def("turbulence_sample", [](T duration, T dt, T altitude, py::handle w20, T airspeed, long long seed, T airspeed_floor) {
    TurbulenceParams p;
    p.enabled = true;
    p.altitude = altitude;
    p.wind_speed_6m = w20_from(w20);
    p.airspeed_floor = airspeed_floor;
    p.seed = static_cast<std::uint64_t>(seed);
    raise_if(validate(p, "turbulence"));
    if (!(dt > 0) || !std::isfinite(dt)) value_error("dt must be finite and > 0 s");
    if (!(duration > 0) || !std::isfinite(duration) || duration / dt > 5e7)
      value_error("duration must be > 0 s and at most 5e7 steps of dt");
    if (!(airspeed >= 0) || !std::isfinite(airspeed)) value_error("airspeed must be finite and >= 0 m/s");
    if (seed < 0) value_error("seed must be >= 0");
    const long long n = static_cast<long long>(std::llround(duration / dt)) + 1;
    py::array_t<T> t(n), w({n, 3LL});
    auto tt = t.mutable_unchecked<1>();
    auto ww = w.mutable_unchecked<2>();
    DrydenTurbulence gen(p);
    for (long long k = 0; k < n; ++k) {
      const Vec3<T> v = gen.velocity();
      tt(k) = double(k) * dt;
      for (int i = 0; i < 3; ++i) ww(k, i) = v[i];
      gen.step(dt, airspeed);
    }
    return py::make_tuple(t, w);
  }, py::arg("duration"), py::arg("dt"), py::arg("altitude") = 5.0, py::arg("wind_speed_6m") = "light",
  py::arg("airspeed") = 5.0, py::arg("seed") = 0, py::arg("airspeed_floor") = 1.0,
  "(t, w): Dryden turbulence velocities (n, 3), m/s, at t = k dt for a vehicle at constant airspeed\n"
  "(docs/theory.md#wind). Exact discretisation: the samples' variance and autocorrelation do not depend on dt.");
  m.def("gust_sample", [](py::handle t, py::handle amplitude, T length, T start, T speed) {
    GustParams g;
    g.enabled = true;
    g.amplitude = to_vec3("amplitude", amplitude);
    g.length = length, g.start = start, g.speed = speed;
    raise_if(validate(g, "gust"));
    const std::vector<T> ts = to_vector("t", t);
    py::array_t<T> w({static_cast<long long>(ts.size()), 3LL});
    auto ww = w.mutable_unchecked<2>();
    for (std::size_t k = 0; k < ts.size(); ++k) {
      const Vec3<T> v = gust_velocity(g, ts[k]);
      for (int i = 0; i < 3; ++i) ww(k, i) = v[i];
    }
    return w;
  }, py::arg("t"), py::arg("amplitude"), py::arg("length") = 10.0, py::arg("start") = 5.0, py::arg("speed") = 5.0,
  "The discrete 1 - cos gust of MIL-F-8785C (docs/theory.md#wind) at the times t: (n, 3) m/s; amplitude per axis (m/s),\n"
  "length d_m (m), start (s), speed (m/s) at which the vehicle flies into it.");
}

}  // namespace quadsmc_py
