// Bindings of the channel laws (docs/theory.md#laws): the named laws, the pieces of a composite law
// and the composite itself.
#include "common.hpp"

namespace quadsmc_py {

namespace {

/// A law's (or piece's) Python fields from its one description (parameters.hpp): the allowed
/// range and the doc of each per-axis parameter, in its order.
template <class S> std::shared_ptr<Fields<S>> law_fields(const char* owner) {
  auto f = std::make_shared<Fields<S>>(owner);
  for (const auto& p : S::params()) f->vec3(p.name, p.member, (std::string(range_text(p.range)) + ", " + p.doc).c_str());
  return f;
}

/// bind_value with the class's description as `parameters()`: for each per-axis parameter its
/// name, allowed range, unit (loop 0 position, 1 attitude) and doc — what tools built on the
/// library (the tuner, the defaults writer) read instead of keeping lists of their own.
template <class S, class V>
py::class_<S> bind_law(py::module_& m, const char* name, const char* doc, std::shared_ptr<Fields<S>> fields, V validate_fn) {
  py::class_<S> cls = bind_value<S>(m, name, doc, fields, validate_fn);
  cls.def_static("parameters", [] {
    py::list out;
    for (const auto& p : S::params()) {
      py::dict d;
      d["name"] = p.name;
      d["range"] = range_text(p.range);
      d["unit"] = py::make_tuple(unit_text(p.unit, 0), unit_text(p.unit, 1));
      d["doc"] = p.doc;
      out.append(d);
    }
    return out;
  }, "Every per-axis parameter's name, allowed range, unit (position loop, attitude loop) and doc, in order.");
  return cls;
}

/// evaluate(e, de) -> (v, s) of a law that carries nothing between updates.
template <class S> void def_stateless_evaluate(py::class_<S>& cls) {
  cls.def("evaluate", [](const S& g, py::handle e, py::handle de) {
    Vec3<T> v, s;
    g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), v, s);
    return py::make_tuple(to_array<3>(v), to_array<3>(s));
  }, py::arg("e"), py::arg("de"), "(v, s) for errors e and rates de, each of shape (3,).");
}

}  // namespace

void bind_laws(py::module_& m) {
  // --- Laws ---------------------------------------------------------------------------------
  auto gf = law_fields<GFTSMC<T>>("GFTSMC");
  gf->custom("reaching", "'paper' (only eta sat(s/Phi) smoothed) or 'saturated' (every reaching term times sat(s/Phi))",
              [](GFTSMC<T>& g, py::handle h) { g.form = to_enum("GFTSMC.reaching", h, reaching_names); },
              [](const GFTSMC<T>& g) { return py::object(py::str(enum_name(g.form, reaching_names))); });
  auto gf_cls = bind_law<GFTSMC<T>>(m, "GFTSMC", "Global fast terminal sliding-mode law (docs/theory.md#gftsmc). Gains: scalar or per-axis triple.", gf,
                        [](const GFTSMC<T>& g) { return validate(g, "GFTSMC"); });
  def_stateless_evaluate(gf_cls);

  auto nt = law_fields<NTSMC<T>>("NTSMC");
  auto nt_cls = bind_law<NTSMC<T>>(m, "NTSMC", "Nonsingular terminal sliding-mode law (docs/theory.md#ntsmc).", nt,
                       [](const NTSMC<T>& g) { return validate(g, "NTSMC"); });
  def_stateless_evaluate(nt_cls);

  auto sm = law_fields<SMC<T>>("SMC");
  auto sm_cls = bind_law<SMC<T>>(m, "SMC", "Conventional sliding-mode law (docs/theory.md#smc).", sm, [](const SMC<T>& g) { return validate(g, "SMC"); });
  def_stateless_evaluate(sm_cls);

  auto pi = law_fields<PID<T>>("PID");
  bind_law<PID<T>>(m, "PID", "PID law with a clamped integrator (docs/theory.md#pid).", pi, [](const PID<T>& g) { return validate(g, "PID"); })
      .def("evaluate", [](const PID<T>& g, py::handle e, py::handle de, T dt, py::handle integral) {
        if (!(dt >= 0) || !std::isfinite(dt)) value_error("dt must be finite and >= 0");
        Vec3<T> I = integral.is_none() ? Vec3<T>::Zero() : to_vec<3>("integral", integral), v;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), dt, I, v);
        return py::make_tuple(to_array<3>(v), to_array<3>(I));
      }, py::arg("e"), py::arg("de"), py::arg("dt") = 0.0, py::arg("integral") = py::none(),
      "(v, integral after the update) for errors e, rates de, step dt and the integral before it.");

  // the geometric laws (geometric.hpp): the Controller runs them in both loops
  bind_law<Mellinger<T>>(m, "Mellinger",
                         "Mellinger's geometric law as the Crazyflie firmware runs it (docs/theory.md#mellinger), in acceleration\n"
                         "units: a = clamp(-kp e - kd de - ki z - kdd dr, +-limit) per loop. The defaults are the firmware's\n"
                         "position gains for the cf2x_L250; mellinger_firmware(variant) is the firmware's controller of a\n"
                         "Crazyflie variant, default_controller('mellinger') the tuned sets.",
                         law_fields<Mellinger<T>>("Mellinger"), [](const Mellinger<T>& g) { return validate(g, "Mellinger"); });
  bind_law<SE3<T>>(m, "SE3",
                   "The geometric SE(3) law of Lee, Leok and McClamroch (2010) as RotorPy's SE3Control (docs/theory.md#se3):\n"
                   "a = -kp e - kd de per loop, moments J a + w x J w. The defaults are RotorPy's position gains for its\n"
                   "Crazyflie (its attitude gains: kp=310, kd=57); default_controller('se3') the tuned sets.",
                   law_fields<SE3<T>>("SE3"), [](const SE3<T>& g) { return validate(g, "SE3"); });
  bind_law<INDI<T>>(m, "INDI",
                    "Incremental nonlinear dynamic inversion (Smeur, Chu and de Croon 2016; Tal and Karaman 2021;\n"
                    "docs/theory.md#indi): the command is the filtered applied command plus the model's inverse times the\n"
                    "gap between the reference acceleration -kp e - kd de and the filtered measured acceleration (a\n"
                    "second-order Butterworth low-pass at `cutoff` on both; the applied command through a first-order\n"
                    "actuator model with time constant `lag`). default_controller('indi') has both loops' tuned gains.",
                    law_fields<INDI<T>>("INDI"), [](const INDI<T>& g) { return validate(g, "INDI"); });
  bind_law<L1<T>>(m, "L1",
                  "The L1-adaptive augmentation of the SE(3) law (after L1Quad, Wu et al. 2023; docs/theory.md#l1): SE3's\n"
                  "-kp e - kd de less the low-passed estimate of what the model misses, from a state predictor with pole\n"
                  "-predictor and the piecewise-constant adaptation law. default_controller('l1') has both loops' tuned gains.",
                  law_fields<L1<T>>("L1"), [](const L1<T>& g) { return validate(g, "L1"); });

  auto st = law_fields<STSMC<T>>("STSMC");
  bind_law<STSMC<T>>(m, "STSMC", "Super-twisting sliding-mode law (docs/theory.md#composable-laws): the linear surface with the super-twisting reaching law.",
                       st, [](const STSMC<T>& g) { return validate(g, "STSMC"); })
      .def("evaluate", [](const STSMC<T>& g, py::handle e, py::handle de, T dt, py::handle twist) {
        if (!(dt >= 0) || !std::isfinite(dt)) value_error("dt must be finite and >= 0");
        Vec3<T> w = twist.is_none() ? Vec3<T>::Zero() : to_vec<3>("twist", twist), v, s;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), dt, w, v, s);
        return py::make_tuple(to_array<3>(v), to_array<3>(s), to_array<3>(w));
      }, py::arg("e"), py::arg("de"), py::arg("dt") = 0.0, py::arg("twist") = py::none(),
      "(v, s, twist after the update) for errors e, rates de, step dt and the super-twisting state w before it.");

  // The pieces of a composite law (docs/theory.md#composable-laws).
  auto ls = law_fields<LinearSurface<T>>("LinearSurface");
  bind_law<LinearSurface<T>>(m, "LinearSurface", "Linear sliding surface s = de + c e (docs/theory.md#composable-laws).", ls,
                               [](const LinearSurface<T>& g) { return validate(g, "LinearSurface"); });
  auto is = law_fields<IntegralSurface<T>>("IntegralSurface");
  bind_law<IntegralSurface<T>>(m, "IntegralSurface", "Integral sliding surface s = de + c e + ci z, z the clamped integral of e (docs/theory.md#composable-laws).",
                                 is, [](const IntegralSurface<T>& g) { return validate(g, "IntegralSurface"); });
  auto ts = law_fields<TerminalSurface<T>>("TerminalSurface");
  bind_law<TerminalSurface<T>>(m, "TerminalSurface", "Nonsingular terminal surface s = e + sig^(p/q)(de)/beta (NTSMC's, docs/theory.md#ntsmc).",
                                 ts, [](const TerminalSurface<T>& g) { return validate(g, "TerminalSurface"); });
  auto fs = law_fields<FastTerminalSurface<T>>("FastTerminalSurface");
  bind_law<FastTerminalSurface<T>>(m, "FastTerminalSurface", "Global fast terminal surface (GFTSMC's, docs/theory.md#gftsmc).", fs,
                                     [](const FastTerminalSurface<T>& g) { return validate(g, "FastTerminalSurface"); });
  auto er = law_fields<ExponentialReaching<T>>("ExponentialReaching");
  bind_law<ExponentialReaching<T>>(m, "ExponentialReaching", "Reaching law v = v_eq - k s - eta sat(s/phi) (SMC's and NTSMC's, docs/theory.md#composable-laws).",
                                     er, [](const ExponentialReaching<T>& g) { return validate(g, "ExponentialReaching"); });
  auto pr = law_fields<PowerReaching<T>>("PowerReaching");
  pr->custom("form", "'paper' (only eta sat(s/Phi) smoothed) or 'saturated' (every term times sat(s/Phi))",
              [](PowerReaching<T>& g, py::handle h) { g.form = to_enum("PowerReaching.form", h, reaching_names); },
              [](const PowerReaching<T>& g) { return py::object(py::str(enum_name(g.form, reaching_names))); });
  bind_law<PowerReaching<T>>(m, "PowerReaching", "Double-power reaching law (GFTSMC's, paper eq. 14; docs/theory.md#gftsmc).", pr,
                               [](const PowerReaching<T>& g) { return validate(g, "PowerReaching"); });
  auto tw = law_fields<SuperTwisting<T>>("SuperTwisting");
  bind_law<SuperTwisting<T>>(m, "SuperTwisting", "Super-twisting reaching law v = v_eq - k1 sig^(1/2)(s) + w, dw/dt = -k2 sign(s) (docs/theory.md#composable-laws).",
                               tw, [](const SuperTwisting<T>& g) { return validate(g, "SuperTwisting"); });

  auto co = std::make_shared<Fields<Composite<T>>>("Composite");
  co->custom("surface", "LinearSurface, IntegralSurface, TerminalSurface or FastTerminalSurface",
             [](Composite<T>& c, py::handle h) {
               if (py::isinstance<LinearSurface<T>>(h)) { c.surface = SurfaceKind::linear; c.linear = h.cast<LinearSurface<T>>(); }
               else if (py::isinstance<IntegralSurface<T>>(h)) { c.surface = SurfaceKind::integral; c.integral = h.cast<IntegralSurface<T>>(); }
               else if (py::isinstance<TerminalSurface<T>>(h)) { c.surface = SurfaceKind::nonsingular_terminal; c.terminal = h.cast<TerminalSurface<T>>(); }
               else if (py::isinstance<FastTerminalSurface<T>>(h)) { c.surface = SurfaceKind::fast_terminal; c.fast_terminal = h.cast<FastTerminalSurface<T>>(); }
               else value_error("Composite.surface must be a LinearSurface, IntegralSurface, TerminalSurface or FastTerminalSurface");
             },
             [](const Composite<T>& c) -> py::object {
               switch (c.surface) {
                 case SurfaceKind::linear: return py::cast(c.linear);
                 case SurfaceKind::integral: return py::cast(c.integral);
                 case SurfaceKind::nonsingular_terminal: return py::cast(c.terminal);
                 case SurfaceKind::fast_terminal: return py::cast(c.fast_terminal);
               }
               return py::none();
             })
      .custom("reaching", "ExponentialReaching, PowerReaching or SuperTwisting",
              [](Composite<T>& c, py::handle h) {
                if (py::isinstance<ExponentialReaching<T>>(h)) { c.reaching = ReachingKind::exponential; c.exponential = h.cast<ExponentialReaching<T>>(); }
                else if (py::isinstance<PowerReaching<T>>(h)) { c.reaching = ReachingKind::double_power; c.power = h.cast<PowerReaching<T>>(); }
                else if (py::isinstance<SuperTwisting<T>>(h)) { c.reaching = ReachingKind::super_twisting; c.twisting = h.cast<SuperTwisting<T>>(); }
                else value_error("Composite.reaching must be an ExponentialReaching, PowerReaching or SuperTwisting");
              },
              [](const Composite<T>& c) -> py::object {
                switch (c.reaching) {
                  case ReachingKind::exponential: return py::cast(c.exponential);
                  case ReachingKind::double_power: return py::cast(c.power);
                  case ReachingKind::super_twisting: return py::cast(c.twisting);
                }
                return py::none();
              });
  bind_value<Composite<T>>(m, "Composite",
                           "A sliding surface with a reaching law (docs/theory.md#composable-laws). GFTSMC, NTSMC, SMC and STSMC are the "
                           "compositions FastTerminalSurface + PowerReaching, TerminalSurface + ExponentialReaching, LinearSurface + "
                           "ExponentialReaching and LinearSurface + SuperTwisting, with the same results bit for bit.",
                           co, [](const Composite<T>& g) { return validate(g, "Composite"); })
      .def_property_readonly("pieces", [](const Composite<T>& c) {
        return py::make_tuple(to_string(c.surface), to_string(c.reaching));
      }, "(surface, reaching law) names, e.g. ('integral', 'super_twisting').")
      .def("evaluate", [](const Composite<T>& g, py::handle e, py::handle de, T dt, py::handle integral, py::handle twist) {
        if (!(dt >= 0) || !std::isfinite(dt)) value_error("dt must be finite and >= 0");
        LawState<T> st;
        if (!integral.is_none()) st.integral = to_vec<3>("integral", integral);
        if (!twist.is_none()) st.twist = to_vec<3>("twist", twist);
        Vec3<T> v, s;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), dt, g.constants(), st, v, s);
        return py::make_tuple(to_array<3>(v), to_array<3>(s), to_array<3>(st.integral), to_array<3>(st.twist));
      }, py::arg("e"), py::arg("de"), py::arg("dt") = 0.0, py::arg("integral") = py::none(), py::arg("twist") = py::none(),
      "(v, s, integral after, twist after) for errors e, rates de, step dt and the states before the update.");

}

}  // namespace quadsmc_py
