// Bindings of the channel laws (docs/theory.md §7): the named laws, the pieces of a composite law
// and the composite itself.
#include "common.hpp"

namespace quadsmc_py {

void bind_laws(py::module_& m) {
  // --- Laws ---------------------------------------------------------------------------------
  auto gf = std::make_shared<Fields<GFTSMC<T>>>("GFTSMC");
  gf->vec3("alpha", &GFTSMC<T>::alpha, "in (0, 1e6], weight of sig^gamma1(e)")
      .vec3("beta", &GFTSMC<T>::beta, "in (0, 1e6], weight of psi_eps(e)")
      .vec3("gamma1", &GFTSMC<T>::gamma1, "in (1, 3]")
      .vec3("gamma2", &GFTSMC<T>::gamma2, "in (0, 1)")
      .vec3("k1", &GFTSMC<T>::k1, "in (0, 1e6], reaching gain of |s|^rho1")
      .vec3("k2", &GFTSMC<T>::k2, "in (0, 1e6], reaching gain of |s|^rho2")
      .vec3("rho1", &GFTSMC<T>::rho1, "in (1, 3]")
      .vec3("rho2", &GFTSMC<T>::rho2, "in (0, 1)")
      .vec3("eta", &GFTSMC<T>::eta, "in [0, 1e6], constant reaching gain")
      .vec3("phi", &GFTSMC<T>::phi, "in [1e-6, 1e6], boundary layer")
      .vec3("eps", &GFTSMC<T>::eps, "in [1e-6, 1e6], singularity-avoidance threshold")
      .custom("reaching", "'paper' (only eta sat(s/Phi) smoothed) or 'saturated' (every reaching term times sat(s/Phi))",
              [](GFTSMC<T>& g, py::handle h) { g.reaching = to_enum("GFTSMC.reaching", h, reaching_names); },
              [](const GFTSMC<T>& g) { return py::object(py::str(enum_name(g.reaching, reaching_names))); });
  bind_value<GFTSMC<T>>(m, "GFTSMC", "Global fast terminal sliding-mode law (docs/theory.md §7.1). Gains: scalar or per-axis triple.", gf,
                        [](const GFTSMC<T>& g) { return validate(g, "GFTSMC"); })
      .def("evaluate", [](const GFTSMC<T>& g, py::handle e, py::handle de) {
        Vec3<T> v, s;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), v, s);
        return py::make_tuple(to_array<3>(v), to_array<3>(s));
      }, py::arg("e"), py::arg("de"), "(v, s) for errors e and rates de, each of shape (3,).");

  auto nt = std::make_shared<Fields<NTSMC<T>>>("NTSMC");
  nt->vec3("beta", &NTSMC<T>::beta, "in [1e-6, 1e6]")
      .vec3("p", &NTSMC<T>::p, "odd integer in [1, 999], 1 < p/q < 2")
      .vec3("q", &NTSMC<T>::q, "odd integer in [1, 999]")
      .vec3("k", &NTSMC<T>::k, "in (0, 1e6]")
      .vec3("eta", &NTSMC<T>::eta, "in [0, 1e6]")
      .vec3("phi", &NTSMC<T>::phi, "in [1e-6, 1e6], boundary layer");
  bind_value<NTSMC<T>>(m, "NTSMC", "Nonsingular terminal sliding-mode law (docs/theory.md §7.2).", nt,
                       [](const NTSMC<T>& g) { return validate(g, "NTSMC"); })
      .def("evaluate", [](const NTSMC<T>& g, py::handle e, py::handle de) {
        Vec3<T> v, s;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), v, s);
        return py::make_tuple(to_array<3>(v), to_array<3>(s));
      }, py::arg("e"), py::arg("de"), "(v, s) for errors e and rates de, each of shape (3,).");

  auto sm = std::make_shared<Fields<SMC<T>>>("SMC");
  sm->vec3("c", &SMC<T>::c, "in (0, 1e6], surface slope")
      .vec3("k", &SMC<T>::k, "in [0, 1e6]")
      .vec3("eta", &SMC<T>::eta, "in [0, 1e6]")
      .vec3("phi", &SMC<T>::phi, "in [1e-6, 1e6], boundary layer");
  bind_value<SMC<T>>(m, "SMC", "Conventional sliding-mode law (docs/theory.md §7.3).", sm, [](const SMC<T>& g) { return validate(g, "SMC"); })
      .def("evaluate", [](const SMC<T>& g, py::handle e, py::handle de) {
        Vec3<T> v, s;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), v, s);
        return py::make_tuple(to_array<3>(v), to_array<3>(s));
      }, py::arg("e"), py::arg("de"), "(v, s) for errors e and rates de, each of shape (3,).");

  auto pi = std::make_shared<Fields<PID<T>>>("PID");
  pi->vec3("kp", &PID<T>::kp, "in [0, 1e6]").vec3("ki", &PID<T>::ki, "in [0, 1e6]").vec3("kd", &PID<T>::kd, "in [0, 1e6]")
      .vec3("i_max", &PID<T>::i_max, "in [0, 1e6], integrator clamp");
  bind_value<PID<T>>(m, "PID", "PID law with a clamped integrator (docs/theory.md §7.4).", pi, [](const PID<T>& g) { return validate(g, "PID"); })
      .def("evaluate", [](const PID<T>& g, py::handle e, py::handle de, T dt, py::handle integral) {
        if (!(dt >= 0) || !std::isfinite(dt)) value_error("dt must be finite and >= 0");
        Vec3<T> I = integral.is_none() ? Vec3<T>::Zero() : to_vec<3>("integral", integral), v;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), dt, I, v);
        return py::make_tuple(to_array<3>(v), to_array<3>(I));
      }, py::arg("e"), py::arg("de"), py::arg("dt") = 0.0, py::arg("integral") = py::none(),
      "(v, integral after the update) for errors e, rates de, step dt and the integral before it.");

  auto st = std::make_shared<Fields<STSMC<T>>>("STSMC");
  st->vec3("c", &STSMC<T>::c, "in (0, 1e6], surface slope")
      .vec3("k1", &STSMC<T>::k1, "in (0, 1e6], gain of sig^(1/2)(s)")
      .vec3("k2", &STSMC<T>::k2, "in (0, 1e6], gain of the integral of sign(s)");
  bind_value<STSMC<T>>(m, "STSMC", "Super-twisting sliding-mode law (docs/theory.md §7.6): the linear surface with the super-twisting reaching law.",
                       st, [](const STSMC<T>& g) { return validate(g, "STSMC"); })
      .def("evaluate", [](const STSMC<T>& g, py::handle e, py::handle de, T dt, py::handle twist) {
        if (!(dt >= 0) || !std::isfinite(dt)) value_error("dt must be finite and >= 0");
        Vec3<T> w = twist.is_none() ? Vec3<T>::Zero() : to_vec<3>("twist", twist), v, s;
        g.evaluate(to_vec<3>("e", e), to_vec<3>("de", de), dt, w, v, s);
        return py::make_tuple(to_array<3>(v), to_array<3>(s), to_array<3>(w));
      }, py::arg("e"), py::arg("de"), py::arg("dt") = 0.0, py::arg("twist") = py::none(),
      "(v, s, twist after the update) for errors e, rates de, step dt and the super-twisting state w before it.");

  // The pieces of a composite law (docs/theory.md §7.6).
  auto ls = std::make_shared<Fields<LinearSurface<T>>>("LinearSurface");
  ls->vec3("c", &LinearSurface<T>::c, "in (0, 1e6], slope: s = de + c e");
  bind_value<LinearSurface<T>>(m, "LinearSurface", "Linear sliding surface s = de + c e (docs/theory.md §7.6).", ls,
                               [](const LinearSurface<T>& g) { return validate(g, "LinearSurface"); });
  auto is = std::make_shared<Fields<IntegralSurface<T>>>("IntegralSurface");
  is->vec3("c", &IntegralSurface<T>::c, "in (0, 1e6], weight of e")
      .vec3("ci", &IntegralSurface<T>::ci, "in [0, 1e6], weight of the integral of e")
      .vec3("i_max", &IntegralSurface<T>::i_max, "in [0, 1e6], clamp of the integral");
  bind_value<IntegralSurface<T>>(m, "IntegralSurface", "Integral sliding surface s = de + c e + ci z, z the clamped integral of e (docs/theory.md §7.6).",
                                 is, [](const IntegralSurface<T>& g) { return validate(g, "IntegralSurface"); });
  auto ts = std::make_shared<Fields<TerminalSurface<T>>>("TerminalSurface");
  ts->vec3("beta", &TerminalSurface<T>::beta, "in [1e-6, 1e6]")
      .vec3("p", &TerminalSurface<T>::p, "odd integer in [1, 999], 1 < p/q < 2")
      .vec3("q", &TerminalSurface<T>::q, "odd integer in [1, 999]");
  bind_value<TerminalSurface<T>>(m, "TerminalSurface", "Nonsingular terminal surface s = e + sig^(p/q)(de)/beta (NTSMC's, docs/theory.md §7.2).",
                                 ts, [](const TerminalSurface<T>& g) { return validate(g, "TerminalSurface"); });
  auto fs = std::make_shared<Fields<FastTerminalSurface<T>>>("FastTerminalSurface");
  fs->vec3("alpha", &FastTerminalSurface<T>::alpha, "in (0, 1e6], weight of sig^gamma1(e)")
      .vec3("beta", &FastTerminalSurface<T>::beta, "in (0, 1e6], weight of psi_eps(e)")
      .vec3("gamma1", &FastTerminalSurface<T>::gamma1, "in (1, 3]")
      .vec3("gamma2", &FastTerminalSurface<T>::gamma2, "in (0, 1)")
      .vec3("eps", &FastTerminalSurface<T>::eps, "in [1e-6, 1e6], singularity-avoidance threshold");
  bind_value<FastTerminalSurface<T>>(m, "FastTerminalSurface", "Global fast terminal surface (GFTSMC's, docs/theory.md §7.1).", fs,
                                     [](const FastTerminalSurface<T>& g) { return validate(g, "FastTerminalSurface"); });
  auto er = std::make_shared<Fields<ExponentialReaching<T>>>("ExponentialReaching");
  er->vec3("k", &ExponentialReaching<T>::k, "in [0, 1e6], gain of s")
      .vec3("eta", &ExponentialReaching<T>::eta, "in [0, 1e6], switching gain")
      .vec3("phi", &ExponentialReaching<T>::phi, "in [1e-6, 1e6], boundary layer");
  bind_value<ExponentialReaching<T>>(m, "ExponentialReaching", "Reaching law v = v_eq - k s - eta sat(s/phi) (SMC's and NTSMC's, docs/theory.md §7.6).",
                                     er, [](const ExponentialReaching<T>& g) { return validate(g, "ExponentialReaching"); });
  auto pr = std::make_shared<Fields<PowerReaching<T>>>("PowerReaching");
  pr->vec3("k1", &PowerReaching<T>::k1, "in (0, 1e6], gain of |s|^rho1")
      .vec3("k2", &PowerReaching<T>::k2, "in (0, 1e6], gain of |s|^rho2")
      .vec3("rho1", &PowerReaching<T>::rho1, "in (1, 3]")
      .vec3("rho2", &PowerReaching<T>::rho2, "in (0, 1)")
      .vec3("eta", &PowerReaching<T>::eta, "in [0, 1e6], switching gain")
      .vec3("phi", &PowerReaching<T>::phi, "in [1e-6, 1e6], boundary layer")
      .custom("form", "'paper' (only eta sat(s/Phi) smoothed) or 'saturated' (every term times sat(s/Phi))",
              [](PowerReaching<T>& g, py::handle h) { g.form = to_enum("PowerReaching.form", h, reaching_names); },
              [](const PowerReaching<T>& g) { return py::object(py::str(enum_name(g.form, reaching_names))); });
  bind_value<PowerReaching<T>>(m, "PowerReaching", "Double-power reaching law (GFTSMC's, paper eq. 14; docs/theory.md §7.1).", pr,
                               [](const PowerReaching<T>& g) { return validate(g, "PowerReaching"); });
  auto tw = std::make_shared<Fields<SuperTwisting<T>>>("SuperTwisting");
  tw->vec3("k1", &SuperTwisting<T>::k1, "in (0, 1e6], gain of sig^(1/2)(s)")
      .vec3("k2", &SuperTwisting<T>::k2, "in (0, 1e6], gain of the integral of sign(s)");
  bind_value<SuperTwisting<T>>(m, "SuperTwisting", "Super-twisting reaching law v = v_eq - k1 sig^(1/2)(s) + w, dw/dt = -k2 sign(s) (docs/theory.md §7.6).",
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
                           "A sliding surface with a reaching law (docs/theory.md §7.6). GFTSMC, NTSMC, SMC and STSMC are the "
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
