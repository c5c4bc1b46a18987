// pybind11 module quadsmc._core: exposes the C++ library to Python. No control law or model is
// written here; this file only converts between Python objects and the library's structs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <quadsmc/batch.hpp>
#include <quadsmc/batch_kernel.h>
#include <quadsmc/flight_adapter.hpp>
#include <quadsmc/quadsmc.hpp>

#include <dlfcn.h>

#include <cstdlib>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <thread>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace quadsmc;
using T = double;

namespace {

[[noreturn]] void value_error(const std::string& msg) { throw py::value_error(msg); }

void raise_if(const Check& c) {
  if (!c) value_error(c.message);
}

// ---------------------------------------------------------------------------------------------
// Conversions with messages that name the parameter.

T to_scalar(const std::string& name, py::handle h) {
  if (py::isinstance<py::bool_>(h)) value_error(name + " must be a number (got a bool)");
  try {
    return h.cast<T>();
  } catch (const py::cast_error&) {
    value_error(name + " must be a number (got " + std::string(py::str(py::type::of(h).attr("__name__"))) + ")");
  }
}

/// A scalar (broadcast to the three axes) or a sequence of three numbers.
Vec3<T> to_vec3(const std::string& name, py::handle h) {
  if (py::isinstance<py::float_>(h) || py::isinstance<py::int_>(h)) return Vec3<T>::Constant(to_scalar(name, h));
  py::array_t<T, py::array::forcecast> a;
  try {
    a = py::array_t<T, py::array::forcecast>::ensure(h);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() > 1 || (a.ndim() == 1 && a.shape(0) != 3) )
    value_error(name + " must be a number or a sequence of 3 numbers");
  if (a.ndim() == 0) return Vec3<T>::Constant(*a.data());
  return Vec3<T>(a.at(0), a.at(1), a.at(2));
}

template <int N> Eigen::Matrix<T, N, 1> to_vec(const std::string& name, py::handle h) {
  py::array_t<T, py::array::forcecast> a;
  try {
    a = py::array_t<T, py::array::forcecast>::ensure(h);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != N)
    value_error(name + " must be an array of shape (" + std::to_string(N) + ",)");
  Eigen::Matrix<T, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = a.at(i);
  if (!v.allFinite()) value_error(name + " must be finite");
  return v;
}

std::vector<T> to_vector(const std::string& name, py::handle h) {
  py::array_t<T, py::array::forcecast> a;
  try {
    a = py::array_t<T, py::array::forcecast>::ensure(h);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1) value_error(name + " must be a 1-D array of numbers");
  return std::vector<T>(a.data(), a.data() + a.shape(0));
}

template <int N> py::array_t<T> to_array(const Eigen::Matrix<T, N, 1>& v) {
  py::array_t<T> a(N);
  for (int i = 0; i < N; ++i) a.mutable_at(i) = v[i];
  return a;
}

bool to_bool(const std::string& name, py::handle h) {
  if (!py::isinstance<py::bool_>(h)) value_error(name + " must be True or False");
  return h.cast<bool>();
}

template <class E> E to_enum(const std::string& name, py::handle h, const std::vector<std::pair<const char*, E>>& names) {
  std::string allowed;
  if (py::isinstance<py::str>(h)) {
    const std::string s = h.cast<std::string>();
    for (const auto& [n, e] : names)
      if (s == n) return e;
  }
  for (const auto& [n, e] : names) allowed += (allowed.empty() ? "'" : ", '") + std::string(n) + "'";
  value_error(name + " must be one of " + allowed + " (got " + std::string(py::repr(h)) + ")");
}

template <class E> const char* enum_name(E e, const std::vector<std::pair<const char*, E>>& names) {
  for (const auto& [n, v] : names)
    if (v == e) return n;
  return "?";
}

const std::vector<std::pair<const char*, PlantModel>> plant_names = {{"paper", PlantModel::paper}, {"rigid_body", PlantModel::rigid_body}};
const std::vector<std::pair<const char*, ActuatorModel>> actuator_names = {{"ideal", ActuatorModel::ideal}, {"rotors", ActuatorModel::rotors}};
const std::vector<std::pair<const char*, ReferenceKind>> reference_names = {
    {"spiral", ReferenceKind::spiral}, {"hover", ReferenceKind::hover}, {"circle", ReferenceKind::circle},
    {"lemniscate", ReferenceKind::lemniscate}, {"sampled", ReferenceKind::sampled}};
const std::vector<std::pair<const char*, Reaching>> reaching_names = {{"paper", Reaching::paper}, {"saturated", Reaching::saturated}};
const std::vector<std::pair<const char*, LawKind>> law_names = {
    {"gftsmc", LawKind::gftsmc}, {"ntsmc", LawKind::ntsmc}, {"smc", LawKind::smc}, {"pid", LawKind::pid}, {"stsmc", LawKind::stsmc}};

// ---------------------------------------------------------------------------------------------
// A field table per bound struct: one description drives the keyword constructor, the read-only
// properties, replace(), to_dict(), repr and equality, so every class behaves the same way.

template <class S> struct Field {
  std::string name, doc;
  std::function<void(S&, py::handle)> set;
  std::function<py::object(const S&)> get;
};

template <class S> class Fields {
 public:
  explicit Fields(std::string owner) : owner_(std::move(owner)) {}

  template <class M> Fields& scalar(const char* name, M S::*member, const char* doc) {
    const std::string full = owner_ + "." + name;
    add(name, doc, [member, full](S& s, py::handle h) { s.*member = to_scalar(full, h); },
        [member](const S& s) { return py::object(py::float_(s.*member)); });
    return *this;
  }
  Fields& vec3(const char* name, Vec3<T> S::*member, const char* doc) {
    const std::string full = owner_ + "." + name;
    add(name, doc, [member, full](S& s, py::handle h) { s.*member = to_vec3(full, h); },
        [member](const S& s) { return py::object(to_array<3>(s.*member)); });
    return *this;
  }
  Fields& custom(const char* name, const char* doc, std::function<void(S&, py::handle)> set, std::function<py::object(const S&)> get) {
    add(name, doc, std::move(set), std::move(get));
    return *this;
  }

  const std::string& owner() const { return owner_; }
  const std::vector<Field<S>>& all() const { return fields_; }

  void apply(S& s, const py::kwargs& kw) const {
    for (auto item : kw) {
      const std::string key = item.first.cast<std::string>();
      const Field<S>* f = find(key);
      if (!f) {
        std::string names;
        for (const auto& g : fields_) names += (names.empty() ? "" : ", ") + g.name;
        value_error(owner_ + " has no parameter '" + key + "' (parameters: " + names + ")");
      }
      f->set(s, item.second);
    }
  }
  py::dict to_dict(const S& s) const {
    py::dict d;
    for (const auto& f : fields_) d[py::str(f.name)] = f.get(s);
    return d;
  }

 private:
  void add(const char* name, const char* doc, std::function<void(S&, py::handle)> set, std::function<py::object(const S&)> get) {
    fields_.push_back({name, doc, std::move(set), std::move(get)});
  }
  const Field<S>* find(const std::string& key) const {
    for (const auto& f : fields_)
      if (f.name == key) return &f;
    return nullptr;
  }
  std::string owner_;
  std::vector<Field<S>> fields_;
};

/// Field equality: arrays element-wise (NaN equal to NaN), anything else by Python ==.
inline bool values_equal(const py::object& a, const py::object& b) {
  if (py::isinstance<py::array>(a) && py::isinstance<py::array>(b))
    return py::module_::import("numpy").attr("array_equal")(a, b, py::arg("equal_nan") = true).template cast<bool>();
  return a.equal(b);
}

/// Binds S as an immutable, validated Python value class described by `fields`.
template <class S, class Validate>
py::class_<S> bind_value(py::module_& m, const char* name, const char* doc, std::shared_ptr<Fields<S>> fields, Validate validate_fn,
                         std::function<S()> make_default = [] { return S{}; }) {
  std::string full_doc = std::string(doc) + "\n\nParameters (keyword only; defaults in brackets)\n";
  const S defaults = make_default();
  for (const auto& f : fields->all())
    full_doc += "  " + f.name + " [" + std::string(py::repr(f.get(defaults))) + "]: " + f.doc + "\n";
  py::class_<S> cls(m, name, full_doc.c_str());
  cls.def(py::init([fields, validate_fn, make_default](const py::kwargs& kw) {
            S s = make_default();
            fields->apply(s, kw);
            raise_if(validate_fn(s));
            return s;
          }),
          "Keyword constructor; every parameter is validated (ValueError names the bad one).");
  for (const auto& f : fields->all()) {
    auto get = f.get;
    cls.def_property_readonly(f.name.c_str(), [get](const S& s) { return get(s); }, f.doc.c_str());
  }
  cls.def("replace", [fields, validate_fn](const S& self, const py::kwargs& kw) {
    S s = self;
    fields->apply(s, kw);
    raise_if(validate_fn(s));
    return s;
  }, "A validated copy with the given parameters changed.");
  cls.def("to_dict", [fields](const S& s) { return fields->to_dict(s); }, "The parameters as a plain dict.");
  cls.def("__repr__", [fields](const S& s) {
    std::string r = fields->owner() + "(";
    bool first = true;
    for (const auto& f : fields->all()) {
      r += (first ? "" : ", ") + f.name + "=" + std::string(py::repr(f.get(s)));
      first = false;
    }
    return r + ")";
  });
  cls.def("__eq__", [fields](const S& a, py::object other) {
    if (!py::isinstance<S>(other)) return false;
    const S& b = other.cast<const S&>();
    for (const auto& f : fields->all())
      if (!values_equal(f.get(a), f.get(b))) return false;
    return true;
  });
  cls.def(py::pickle([fields](const S& s) { return fields->to_dict(s); },
                     [fields, validate_fn, make_default](const py::dict& d) {
                       S s = make_default();
                       fields->apply(s, py::kwargs(d));
                       raise_if(validate_fn(s));
                       return s;
                     }));
  return cls;
}

// ---------------------------------------------------------------------------------------------
// Python-facing wrappers where the C++ struct alone does not keep what Python needs.

/// Reference plus the raw samples of the `sampled` kind and the splines built from them (the
/// C++ Reference only points to its SampledTrajectory; this wrapper owns it).
struct PyReference {
  Reference<T> ref;
  std::vector<T> times, xs, ys, zs, yaws;
  std::shared_ptr<SampledTrajectory<T>> samples;
};

Check validate_reference(PyReference& r) {
  if (r.ref.kind == ReferenceKind::sampled && r.times.empty()) {
    Check c;
    c.fail_text("reference.kind 'sampled' needs times and positions");
    return c;
  }
  r.samples.reset();
  r.ref.samples = nullptr;
  if (r.ref.kind == ReferenceKind::sampled || !r.times.empty()) {
    auto traj = std::make_shared<SampledTrajectory<T>>();
    Check c = traj->build(r.times, r.xs, r.ys, r.zs, r.yaws);
    if (!c) return c;
    r.samples = traj;
    r.ref.samples = traj.get();
  }
  return validate(r.ref);
}

/// Dual-loop controller description: the C++ configuration and an optional nominal model
/// (None: the controller uses the scenario's vehicle).
struct PyController {
  ControllerConfig<T> config;
  std::optional<QuadParams<T>> model;
};

struct PyScenario {
  Scenario<T> sc;
  PyReference reference;
};

py::object law_object(const ChannelLaw<T>& law) {
  switch (law.kind) {
    case LawKind::gftsmc: return py::cast(law.gftsmc);
    case LawKind::ntsmc: return py::cast(law.ntsmc);
    case LawKind::smc: return py::cast(law.smc);
    case LawKind::pid: return py::cast(law.pid);
    case LawKind::stsmc: return py::cast(law.stsmc);
    case LawKind::composite: return py::cast(law.composite);
  }
  return py::none();
}

ChannelLaw<T> law_from(const std::string& name, py::handle h) {
  ChannelLaw<T> law;
  if (py::isinstance<GFTSMC<T>>(h)) { law.kind = LawKind::gftsmc; law.gftsmc = h.cast<GFTSMC<T>>(); }
  else if (py::isinstance<NTSMC<T>>(h)) { law.kind = LawKind::ntsmc; law.ntsmc = h.cast<NTSMC<T>>(); }
  else if (py::isinstance<SMC<T>>(h)) { law.kind = LawKind::smc; law.smc = h.cast<SMC<T>>(); }
  else if (py::isinstance<PID<T>>(h)) { law.kind = LawKind::pid; law.pid = h.cast<PID<T>>(); }
  else if (py::isinstance<STSMC<T>>(h)) { law.kind = LawKind::stsmc; law.stsmc = h.cast<STSMC<T>>(); }
  else if (py::isinstance<Composite<T>>(h)) { law.kind = LawKind::composite; law.composite = h.cast<Composite<T>>(); }
  else value_error(name + " must be a law: GFTSMC, NTSMC, SMC, PID, STSMC or Composite");
  return law;
}

// ---------------------------------------------------------------------------------------------
// Metrics and simulation.

py::dict channel_dict(const Vec4<T>& v, bool inputs) {
  static const char* channels[4] = {"x", "y", "z", "yaw"};
  static const char* us[4] = {"U1", "U2", "U3", "U4"};
  py::dict d;
  for (int i = 0; i < 4; ++i) d[inputs ? us[i] : channels[i]] = v[i];
  return d;
}

py::dict metrics_dict(const Metrics<T>& m) {
  py::dict d;
  d["settling_time"] = channel_dict(m.settling_time, false);
  d["max_disturbance_error"] = channel_dict(m.max_disturbance_error, false);
  d["mean_disturbance_error"] = channel_dict(m.mean_disturbance_error, false);
  d["rmse"] = channel_dict(m.rmse, false);
  d["iae"] = channel_dict(m.iae, false);
  d["itae"] = channel_dict(m.itae, false);
  d["control_variation"] = channel_dict(m.control_variation, true);
  d["peak_abs_U"] = channel_dict(m.peak_abs_U, true);
  d["peak_rotor_speed"] = m.peak_rotor_speed;
  d["saturated_steps"] = m.saturated_steps;
  d["tilt_limited_steps"] = m.tilt_limited_steps;
  return d;
}

/// Output buffers of one run; the sink writes row `row` of each.
struct LogBuffers {
  static constexpr const char* names[] = {"t", "state", "reference", "error", "U", "omega", "s_position", "s_attitude",
                                          "attitude_command", "virtual_control"};
  static constexpr int widths[] = {1, 12, 4, 4, 4, 4, 3, 3, 3, 3};
  static constexpr int count = 10;
  T* data[count];
  long long row = 0;
};

std::string engine_name(const std::string& requested, bool single_run);
quadsmc_batch_kernel_simulate_fn single_run_kernel(const std::string& engine);

/// A controller stepped from the caller's own loop (a user's simulator, a ROS node, a hardware
/// loop): the C++ Controller of docs/theory.md §6 with its filter and integrator state kept
/// between calls, and the Ω_r of its previous command (§3.4, ideal actuators: inverse mixing
/// with the model) unless the caller measures it.
struct PyFlightController {
  Controller<T> ctl;
  QuadParams<T> model;
  T Omega_r_prev = T(0);
  long long updates = 0;
};

ReferenceSample<T> reference_from(const char* fn, py::handle h) {
  if (!py::isinstance<py::dict>(h))
    value_error(std::string(fn) + ": reference must be a dict with position, velocity, acceleration, yaw, yaw_rate, "
                "yaw_acceleration (what Reference.evaluate(t) returns)");
  const py::dict d = py::reinterpret_borrow<py::dict>(h);
  ReferenceSample<T> r;
  const auto get = [&](const char* key) -> py::object {
    if (!d.contains(key)) value_error(std::string(fn) + ": reference has no '" + key + "'");
    return d[key];
  };
  r.position = to_vec<3>("reference['position']", get("position"));
  r.velocity = to_vec<3>("reference['velocity']", get("velocity"));
  r.acceleration = to_vec<3>("reference['acceleration']", get("acceleration"));
  const auto finite = [&](const char* key) {
    const T v = to_scalar(std::string("reference['") + key + "']", get(key));
    if (!std::isfinite(v)) value_error(std::string(fn) + ": reference['" + key + "'] must be finite (got " + std::to_string(v) + ")");
    return v;
  };
  r.yaw = finite("yaw");
  r.yaw_rate = finite("yaw_rate");
  r.yaw_acceleration = finite("yaw_acceleration");
  return r;
}

/// The controller's 12-state from a flight stack's view (docs/theory.md §11); ValueError names `fn`.
Vec12<T> state_from_flight(const char* fn, py::handle position, py::handle velocity, py::handle quaternion,
                           py::handle body_rates, T max_pitch) {
  FlightState<T> fs;
  fs.position = to_vec<3>("position", position);
  fs.velocity = to_vec<3>("velocity", velocity);
  fs.quaternion = to_vec<4>("quaternion", quaternion);
  fs.body_rates = to_vec<3>("body_rates", body_rates);
  Vec12<T> x = Vec12<T>::Zero();
  const AdapterStatus st = to_controller_state(fs, x, max_pitch);
  if (st != AdapterStatus::ok) value_error(std::string(fn) + ": " + to_string(st));
  return x;
}

py::dict flight_update(PyFlightController& fc, const char* fn, const Vec12<T>& x, py::handle reference, T dt, py::handle omega_r_in) {
  const ReferenceSample<T> r = reference_from(fn, reference);
  if (!(dt > T(0)) || !std::isfinite(dt)) value_error(std::string(fn) + ": dt must be finite and > 0 (got " + std::to_string(dt) + ")");
  if (!detail::all_finite(x)) value_error(std::string(fn) + ": the state must be finite");
  T Wr = fc.Omega_r_prev;
  if (!omega_r_in.is_none()) {
    Wr = to_scalar("omega_r", omega_r_in);
    if (!std::isfinite(Wr)) value_error(std::string(fn) + ": omega_r must be finite");
  }
  ControlOutput<T> out;
  if (fc.ctl.update(x, r, Wr, dt, out) != ControlStatus::ok || !out.U.allFinite())
    value_error(std::string(fn) + ": the controller refused its input at update " + std::to_string(fc.updates));
  const Vec4<T> w = mix(out.U, fc.model);
  fc.Omega_r_prev = omega_r(w);
  ++fc.updates;
  py::dict d;
  d["U"] = to_array<4>(out.U);
  d["omega"] = to_array<4>(w);
  d["s_position"] = to_array<3>(out.s_position);
  d["s_attitude"] = to_array<3>(out.s_attitude);
  d["attitude_command"] = to_array<3>(out.attitude_command);
  d["virtual_control"] = to_array<3>(out.virtual_control);
  d["disturbance_position"] = to_array<3>(out.disturbance_position);
  d["disturbance_attitude"] = to_array<3>(out.disturbance_attitude);
  d["tilt_limited"] = static_cast<bool>(out.tilt_limited);
  return d;
}

/// Arrays for every `log_every`-th sample of a run and the sink that fills them.
struct RunLog {
  std::vector<py::array_t<T>> arrays;
  LogBuffers buf;
  long long rows = 0;

  RunLog(const Scenario<T>& sc, long long log_every) {
    const long long steps = sc.steps();
    rows = steps / log_every + 1;
    long long row_width = 0;
    for (int w : LogBuffers::widths) row_width += w;
    const double bytes = double(rows) * double(row_width) * sizeof(T);
    if (bytes > 4.0 * 1024 * 1024 * 1024)
      value_error("log_every is too small for this run: the result would take " + std::to_string(bytes / 1e9) +
                  " GB (at most 4 GiB); raise log_every");
    for (int i = 0; i < LogBuffers::count; ++i) {
      const int w = LogBuffers::widths[i];
      arrays.push_back(w == 1 ? py::array_t<T>(rows) : py::array_t<T>({rows, static_cast<long long>(w)}));
      buf.data[i] = arrays.back().mutable_data();
    }
  }

  void operator()(const LogSample<T>& s) {
    const long long r = buf.row++;
    T* const* d = buf.data;
    d[0][r] = s.t;
    for (int i = 0; i < 12; ++i) d[1][r * 12 + i] = (*s.state)[i];
    for (int i = 0; i < 3; ++i) d[2][r * 4 + i] = s.reference->position[i];
    d[2][r * 4 + 3] = s.reference->yaw;
    for (int i = 0; i < 4; ++i) {
      d[3][r * 4 + i] = s.error[i];
      d[4][r * 4 + i] = (*s.U)[i];
      d[5][r * 4 + i] = (*s.omega)[i];
    }
    for (int i = 0; i < 3; ++i) {
      d[6][r * 3 + i] = s.control->s_position[i];
      d[7][r * 3 + i] = s.control->s_attitude[i];
      d[8][r * 3 + i] = s.control->attitude_command[i];
      d[9][r * 3 + i] = s.control->virtual_control[i];
    }
  }

  py::dict result(const SimOutcome<T>& out, const std::string& ran_on) {
    py::dict result;
    for (int i = 0; i < LogBuffers::count; ++i) {
      py::array_t<T> a = arrays[i];
      if (buf.row < rows) {  // stopped early: keep the rows written
        py::slice sl(0, buf.row, 1);
        a = py::array_t<T>(a[sl]).attr("copy")();
      }
      result[LogBuffers::names[i]] = a;
    }
    result["status"] = out.status == SimStatus::ok ? "ok" : "diverged";
    result["status_detail"] = to_string(out.reason);
    result["stop_time"] = out.stop_time;
    result["metrics"] = metrics_dict(out.metrics);
    result["engine"] = ran_on;
    return result;
  }
};

py::dict run_simulation(const PyScenario& ps, const PyController& pc, long long log_every, const std::string& engine) {
  if (log_every < 1) value_error("log_every must be an integer >= 1 (got " + std::to_string(log_every) + ")");
  // one vehicle: an AVX2 or AVX-512 kernel runs it with its channels as packs (docs/theory.md
  // §12.4); otherwise, or with engine="scalar", the scalar engine of this module
  const quadsmc_batch_kernel_simulate_fn kernel = single_run_kernel(engine);
  const std::string ran_on = engine_name(engine, true);  // the same choice, by name
  Scenario<T> sc = ps.sc;
  sc.reference = ps.reference.ref;
  raise_if(validate(sc));
  Controller<T> controller(pc.config, pc.model ? *pc.model : sc.vehicle);
  raise_if(controller.validate());
  RunLog log(sc, log_every);
  SimOutcome<T> out;
  {
    py::gil_scoped_release release;  // the whole time loop runs in C++ without the GIL
    if (kernel) {
      const quadsmc_batch_kernel_sink_fn trampoline = [](void* ctx, const void* sample) {
        (*static_cast<RunLog*>(ctx))(*static_cast<const LogSample<T>*>(sample));
      };
      kernel(&sc, &controller, log_every, trampoline, &log, &out);
    } else {
      out = simulate(sc, controller, log, log_every);
    }
  }
  return log.result(out, ran_on);
}

/// A controller of the user's, in Python, in the closed loop of docs/theory.md §8: an object whose
/// update(t, state, reference) returns U1..U4 (N, N, N, N m). The loop is the C++ one; each
/// control update calls back into Python (the GIL is held for the whole run). A Python exception,
/// a result of the wrong shape or a non-finite command stops the run with a message naming the
/// call and its time, which the caller raises.
struct PythonController {
  py::object obj;
  QuadParams<T> model;  // what the rotor mixer assumes (docs/theory.md §3.4)
  VehicleFactors<T> factors;
  long long updates = 0;
  std::shared_ptr<std::string> error = std::make_shared<std::string>();  // shared by the loop's copy

  PythonController(py::object o, const QuadParams<T>& m) : obj(std::move(o)), model(m), factors(m) {}

  const VehicleFactors<T>& model_factors() const { return factors; }
  void reset() {
    updates = 0;
    if (py::hasattr(obj, "reset")) obj.attr("reset")();
  }
  ControlStatus update(const Vec12<T>& x, const ReferenceSample<T>& ref, T, T dt, ControlOutput<T>& out) {
    const double t = double(updates) * dt;
    ++updates;
    char when[64];
    std::snprintf(when, sizeof(when), "controller.update(t=%.6g s)", t);
    try {
      py::dict r;
      r["position"] = to_array<3>(ref.position);
      r["velocity"] = to_array<3>(ref.velocity);
      r["acceleration"] = to_array<3>(ref.acceleration);
      r["yaw"] = ref.yaw;
      r["yaw_rate"] = ref.yaw_rate;
      r["yaw_acceleration"] = ref.yaw_acceleration;
      py::object u = obj.attr("update")(t, to_array<12>(x), r);
      py::array_t<T> a;
      try {
        a = py::array_t<T, py::array::forcecast>::ensure(u);
      } catch (const py::error_already_set&) {
      }
      if (!a || a.ndim() != 1 || a.shape(0) != 4) {
        std::string shape = "not an array";
        if (a) {
          shape = "(";
          for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
          shape += a.ndim() == 1 ? ",)" : ")";
        }
        *error = std::string(when) + " returned shape " + shape + "; it must return U1..U4, shape (4,)";
        return ControlStatus::invalid_input;
      }
      for (int i = 0; i < 4; ++i) out.U[i] = a.at(i);
      if (!out.U.allFinite()) {
        *error = std::string(when) + " returned a non-finite command [" + std::to_string(out.U[0]) + ", " + std::to_string(out.U[1]) +
                 ", " + std::to_string(out.U[2]) + ", " + std::to_string(out.U[3]) + "]";
        return ControlStatus::invalid_input;
      }
    } catch (py::error_already_set& e) {
      // the exception's type and message, without pybind11's traceback lines
      *error = std::string(when) + " raised " + py::str(e.type().attr("__name__")).cast<std::string>() + ": " +
               py::str(e.value()).cast<std::string>();
      return ControlStatus::invalid_input;
    }
    out.position_error = x.template segment<3>(0) - ref.position;
    return ControlStatus::ok;
  }
};

py::dict run_python_controller(const PyScenario& ps, py::object obj, const QuadParams<T>& model, long long log_every) {
  if (log_every < 1) value_error("log_every must be an integer >= 1 (got " + std::to_string(log_every) + ")");
  if (!py::hasattr(obj, "update") || !PyCallable_Check(obj.attr("update").ptr()))
    value_error("controller must be a quadsmc.Controller or an object with a method update(t, state, reference) -> U");
  Scenario<T> sc = ps.sc;
  sc.reference = ps.reference.ref;
  raise_if(validate(sc));
  raise_if(validate(model, "model"));
  PythonController ctl(obj, model);
  RunLog log(sc, log_every);
  const SimOutcome<T> out = simulate(sc, ctl, log, log_every);  // with the GIL: every update calls Python
  if (!ctl.error->empty()) value_error(*ctl.error);
  return log.result(out, "scalar (Python controller)");
}

/// Runs many (scenario, controller) pairs over worker threads with the GIL released. Each run
/// is independent (its own copies, its own seeded noise), so the results do not depend on the
/// number of workers. Returns one dict per run: status, reason, stop time and the metrics.
// ---------------------------------------------------------------------------------------------
// Batch engine paths (docs/theory.md §12.2): one shared library per instruction set, loaded only on
// a CPU that has it. The scalar engine is always there.

struct BatchPath {
  std::string name;
  int width = 1;
  bool cpu = false;     // this CPU can run it
  bool loaded = false;  // its library was found and matches this module's layout
  std::string math, detail;
  quadsmc_batch_kernel_run_fn run = nullptr;
  quadsmc_batch_kernel_simulate_fn simulate = nullptr;  // single runs with channel packs (AVX2 kernels)
};

bool cpu_supports(const std::string& name) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  if (name == "baseline") return true;
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (name == "avx2") return avx2;
  if (name == "avx512")
    return avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
           __builtin_cpu_supports("avx512bw");
#else
  (void)name;
#endif
  return false;
}

std::string module_directory() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&cpu_supports), &info) == 0 || !info.dli_fname) return ".";
  std::string file = info.dli_fname;
  const std::size_t slash = file.rfind('/');
  return slash == std::string::npos ? "." : file.substr(0, slash);
}

const std::vector<BatchPath>& batch_paths() {
  static const std::vector<BatchPath> paths = [] {
    std::vector<BatchPath> out;
    const std::string dir = module_directory();
    const std::pair<const char*, int> known[] = {{"baseline", 2}, {"avx2", 4}, {"avx512", 8}};
    for (const auto& [name, width] : known) {
      BatchPath p;
      p.name = name;
      p.width = width;
      p.cpu = cpu_supports(name);
      if (!p.cpu) {
        p.detail = "this CPU lacks the instructions";
        out.push_back(p);
        continue;
      }
      const std::string file = dir + "/_batch_" + name + ".so";
      void* h = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!h) {
        const char* e = dlerror();
        p.detail = std::string("not built or not loadable (") + (e ? e : file.c_str()) + ")";
        out.push_back(p);
        continue;
      }
      auto describe = reinterpret_cast<quadsmc_batch_kernel_describe_fn>(dlsym(h, "quadsmc_batch_kernel_describe"));
      auto run = reinterpret_cast<quadsmc_batch_kernel_run_fn>(dlsym(h, "quadsmc_batch_kernel_run"));
      if (!describe || !run) {
        p.detail = file + " lacks the kernel entry points";
      } else if (describe()->layout != batch_layout_signature() || describe()->width != width) {
        p.detail = file + " was built with other headers or flags (layout differs)";
      } else {
        p.loaded = true;
        p.math = describe()->math;
        p.run = run;
        if (width >= 4) p.simulate = reinterpret_cast<quadsmc_batch_kernel_simulate_fn>(dlsym(h, "quadsmc_batch_kernel_simulate"));
        p.detail = "ok";
      }
      out.push_back(p);  // a loaded library stays loaded for the life of the process
    }
    return out;
  }();
  return paths;
}

/// The engine a study uses: "scalar" or a batch path. `requested` is "auto", "scalar" or a
/// path's name; "auto" takes QUADSMC_SIMD when set, else the widest path this machine runs.
const BatchPath* choose_engine(std::string requested) {
  const std::string allowed = "'auto', 'scalar', 'baseline', 'avx2' or 'avx512'";
  if (requested == "auto") {
    const char* env = std::getenv("QUADSMC_SIMD");
    if (env && env[0]) {
      requested = env;
      if (requested != "auto" && requested != "scalar" && requested != "baseline" && requested != "avx2" && requested != "avx512")
        value_error("QUADSMC_SIMD must be " + allowed + " (got '" + requested + "')");
    }
  }
  if (requested == "scalar") return nullptr;
  const auto& paths = batch_paths();
  if (requested == "auto") {
    for (auto it = paths.rbegin(); it != paths.rend(); ++it)
      if (it->loaded) return &*it;
    return nullptr;
  }
  for (const auto& p : paths) {
    if (p.name != requested) continue;
    if (!p.loaded) value_error("engine '" + requested + "' cannot run here: " + p.detail);
    return &p;
  }
  value_error("engine must be " + allowed + " (got '" + requested + "')");
}

/// The kernel one simulate() runs on. Both wide kernels run one vehicle with the same 4-lane
/// channel packs, and the AVX2 build does it 4–7 % faster than the AVX-512 one on every law here
/// (docs/performance.md), so "auto" takes AVX2 for a single run unless QUADSMC_SIMD names a path.
const BatchPath* single_run_path(const std::string& engine) {
  const BatchPath* p = choose_engine(engine);
  const char* env = std::getenv("QUADSMC_SIMD");
  if (p && engine == "auto" && !(env && env[0]) && p->name == "avx512")
    for (const auto& q : batch_paths())
      if (q.name == "avx2" && q.loaded && q.simulate) return &q;
  return p;
}

quadsmc_batch_kernel_simulate_fn single_run_kernel(const std::string& engine) {
  const BatchPath* p = single_run_path(engine);
  return p ? p->simulate : nullptr;
}

py::list engines_info() {
  py::list out;
  py::dict scalar;
  scalar["name"] = "scalar";
  scalar["width"] = 1;
  scalar["available"] = true;
  scalar["math"] = "libm";
  scalar["detail"] = "ok";
  scalar["single_run"] = true;
  out.append(scalar);
  for (const auto& p : batch_paths()) {
    py::dict d;
    d["name"] = p.name;
    d["width"] = p.width;
    d["available"] = p.loaded;
    d["math"] = p.math;
    d["detail"] = p.detail;
    d["single_run"] = p.simulate != nullptr;  // simulate() runs on it (AVX2 kernels: channel packs)
    out.append(d);
  }
  return out;
}

std::string engine_name(const std::string& requested, bool single_run) {
  const BatchPath* p = single_run ? single_run_path(requested) : choose_engine(requested);
  if (single_run && p && !p->simulate) p = nullptr;  // the baseline kernel has no single-run entry
  return p ? p->name : "scalar";
}

py::list run_batch(const std::vector<PyScenario>& scenarios, const std::vector<PyController>& controllers, int workers,
                   py::object progress, const std::string& engine) {
  if (scenarios.size() != controllers.size()) value_error("run_batch: one controller per scenario is needed");
  if (workers < 1 || workers > 256) value_error("workers must be an integer in [1, 256] (got " + std::to_string(workers) + ")");
  const BatchPath* path = choose_engine(engine);
  const std::size_t n = scenarios.size();
  std::vector<Scenario<T>> scs(n);
  std::vector<Controller<T>> ctls(n);
  for (std::size_t i = 0; i < n; ++i) {  // validate everything before any run starts
    scs[i] = scenarios[i].sc;
    scs[i].reference = scenarios[i].reference.ref;
    Check c = validate(scs[i]);
    if (!c) value_error("run " + std::to_string(i) + ": " + c.message);
    ctls[i] = Controller<T>(controllers[i].config, controllers[i].model ? *controllers[i].model : scs[i].vehicle);
    c = ctls[i].validate();
    if (!c) value_error("run " + std::to_string(i) + ": " + c.message);
  }
  // Work items: one run each (scalar), or one pack of runs sharing a batch key, in run order.
  std::vector<std::vector<std::size_t>> items;
  if (!path) {
    for (std::size_t i = 0; i < n; ++i) items.push_back({i});
  } else {
    std::map<BatchKey, std::vector<std::size_t>> groups;
    for (std::size_t i = 0; i < n; ++i) groups[batch_key(scs[i], ctls[i])].push_back(i);
    for (const auto& [key, idx] : groups)
      for (std::size_t first = 0; first < idx.size(); first += static_cast<std::size_t>(path->width))
        items.emplace_back(idx.begin() + first, idx.begin() + std::min(idx.size(), first + static_cast<std::size_t>(path->width)));
  }
  std::vector<SimOutcome<T>> out(n);
  std::atomic<std::size_t> next{0}, done{0};
  {
    py::gil_scoped_release release;
    auto work = [&] {
      std::vector<const void*> sp, cp;
      std::vector<SimOutcome<T>> part;
      for (std::size_t w = next++; w < items.size(); w = next++) {
        const auto& idx = items[w];
        if (!path) {
          out[idx[0]] = simulate(scs[idx[0]], ctls[idx[0]], NoLog{}, std::numeric_limits<long long>::max());
        } else {
          sp.clear();
          cp.clear();
          for (std::size_t i : idx) sp.push_back(&scs[i]), cp.push_back(&ctls[i]);
          part.assign(idx.size(), SimOutcome<T>{});
          path->run(sp.data(), cp.data(), idx.size(), part.data());
          for (std::size_t j = 0; j < idx.size(); ++j) out[idx[j]] = part[j];
        }
        done += idx.size();
      }
    };
    std::vector<std::thread> pool;
    const int k = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(workers), std::max<std::size_t>(items.size(), 1)));
    for (int w = 1; w < k; ++w) pool.emplace_back(work);
    if (progress.is_none()) {
      work();
    } else {
      pool.emplace_back(work);
      std::size_t reported = 0;
      while (reported < n) {  // report from this thread (with the GIL) while the pool works
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        const std::size_t d = done.load();
        if (d != reported) {
          py::gil_scoped_acquire hold;
          progress(d - reported);
          reported = d;
        }
      }
    }
    for (auto& t : pool) t.join();
  }
  py::list result;
  for (std::size_t i = 0; i < n; ++i) {
    py::dict r;
    r["status"] = out[i].status == SimStatus::ok ? "ok" : "diverged";
    r["status_detail"] = to_string(out[i].reason);
    r["stop_time"] = out[i].stop_time;
    r["engine"] = path ? path->name : std::string("scalar");  // which engine computed it, kept with the result
    r["metrics"] = metrics_dict(out[i].metrics);
    result.append(r);
  }
  return result;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "quadsmc C++ core: dynamics, sliding-mode laws and RK4 simulation (see quadsmc for the API).";
  m.attr("__version__") = quadsmc::version;

  // --- Vehicle ------------------------------------------------------------------------------
  auto qp = std::make_shared<Fields<QuadParams<T>>>("QuadParams");
  qp->scalar("mass", &QuadParams<T>::mass, "kg")
      .scalar("gravity", &QuadParams<T>::gravity, "m/s^2")
      .scalar("arm_length", &QuadParams<T>::arm_length, "m, rotor to centre of mass")
      .scalar("Ixx", &QuadParams<T>::Ixx, "kg m^2")
      .scalar("Iyy", &QuadParams<T>::Iyy, "kg m^2")
      .scalar("Izz", &QuadParams<T>::Izz, "kg m^2")
      .scalar("rotor_inertia", &QuadParams<T>::rotor_inertia, "kg m^2, Jr")
      .scalar("thrust_coeff", &QuadParams<T>::thrust_coeff, "N s^2, b")
      .scalar("drag_coeff", &QuadParams<T>::drag_coeff, "N m s^2, d");
  bind_value<QuadParams<T>>(m, "QuadParams", "Quadrotor parameters (docs/theory.md §3.3, OS4 defaults).", qp,
                            [](const QuadParams<T>& p) { return validate(p, "QuadParams"); })
      .def_property_readonly("hover_rotor_speed", &QuadParams<T>::hover_rotor_speed, "rad/s, sqrt(m g / 4 b)");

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

  // --- Controller ---------------------------------------------------------------------------
  auto ct = std::make_shared<Fields<PyController>>("Controller");
  ct->custom("position", "law of the position loop (x, y, z)",
             [](PyController& c, py::handle h) { c.config.position = law_from("Controller.position", h); },
             [](const PyController& c) { return law_object(c.config.position); })
      .custom("attitude", "law of the attitude loop (roll, pitch, yaw)",
              [](PyController& c, py::handle h) { c.config.attitude = law_from("Controller.attitude", h); },
              [](const PyController& c) { return law_object(c.config.attitude); })
      .custom("thrust_floor", "in (0, 1], kappa: a_z >= kappa g",
              [](PyController& c, py::handle h) { c.config.thrust_floor = to_scalar("Controller.thrust_floor", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.thrust_floor)); })
      .custom("max_tilt", "rad, limit on |phi_d| and |theta_d|",
              [](PyController& c, py::handle h) { c.config.max_tilt = to_scalar("Controller.max_tilt", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.max_tilt)); })
      .custom("max_thrust", "N, optional U1 limit (inf: none)",
              [](PyController& c, py::handle h) { c.config.max_thrust = to_scalar("Controller.max_thrust", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.max_thrust)); })
      .custom("command_filter", "filter the attitude command (docs/theory.md §6.2)",
              [](PyController& c, py::handle h) { c.config.command_filter = to_bool("Controller.command_filter", h); },
              [](const PyController& c) { return py::object(py::bool_(c.config.command_filter)); })
      .custom("filter_natural_freq", "rad/s, omega_n of the command filter",
              [](PyController& c, py::handle h) { c.config.filter_natural_freq = to_scalar("Controller.filter_natural_freq", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.filter_natural_freq)); })
      .custom("filter_damping", "zeta of the command filter",
              [](PyController& c, py::handle h) { c.config.filter_damping = to_scalar("Controller.filter_damping", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.filter_damping)); })
      .custom("pid_feedforward", ">= 0, ff: PID's weight on the reference accelerations",
              [](PyController& c, py::handle h) { c.config.pid_feedforward = to_scalar("Controller.pid_feedforward", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.pid_feedforward)); })
      .custom("position_observer_bandwidth", "rad/s in [0, 1e4], omega_o of the position loop's disturbance observer (0: none; docs/theory.md §7.7)",
              [](PyController& c, py::handle h) { c.config.position_observer_bandwidth = to_scalar("Controller.position_observer_bandwidth", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.position_observer_bandwidth)); })
      .custom("attitude_observer_bandwidth", "rad/s in [0, 1e4], omega_o of the attitude loop's disturbance observer (0: none)",
              [](PyController& c, py::handle h) { c.config.attitude_observer_bandwidth = to_scalar("Controller.attitude_observer_bandwidth", h); },
              [](const PyController& c) { return py::object(py::float_(c.config.attitude_observer_bandwidth)); })
      .custom("model", "QuadParams the controller assumes, or None for the scenario's vehicle",
              [](PyController& c, py::handle h) {
                if (h.is_none()) c.model.reset();
                else if (py::isinstance<QuadParams<T>>(h)) c.model = h.cast<QuadParams<T>>();
                else value_error("Controller.model must be a QuadParams or None");
              },
              [](const PyController& c) { return c.model ? py::cast(*c.model) : py::none(); });
  bind_value<PyController>(m, "Controller", "Dual-loop controller (docs/theory.md §6): position law -> inversion -> command filter -> attitude law.",
                           ct, [](const PyController& c) {
                             Check r = validate(c.config);
                             if (r && c.model) r = validate(*c.model, "Controller.model");
                             return r;
                           },
                           [] { return PyController{default_controller_config<T>(LawKind::gftsmc), std::nullopt}; })
      .def_property_readonly("kind", [](const PyController& c) {
        return c.config.position.kind == c.config.attitude.kind ? std::string(to_string(c.config.position.kind))
                                                                : std::string(to_string(c.config.position.kind)) + "/" + to_string(c.config.attitude.kind);
      }, "Law kind of both loops ('gftsmc', ...), or 'position/attitude' when they differ.");

  m.def("default_controller", [](py::handle kind) {
    const LawKind k = to_enum<LawKind>("kind", kind, law_names);
    return PyController{default_controller_config<T>(k), std::nullopt};
  }, py::arg("kind") = "gftsmc", "The default controller of a kind: 'gftsmc', 'ntsmc', 'smc', 'pid' or 'stsmc'.");

  // --- Scenario parts -----------------------------------------------------------------------
  auto ac = std::make_shared<Fields<ActuatorParams<T>>>("Actuators");
  ac->custom("model", "'ideal' (U exact, the paper) or 'rotors' (clipped rotor speeds, optional lag)",
             [](ActuatorParams<T>& a, py::handle h) { a.model = to_enum("Actuators.model", h, actuator_names); },
             [](const ActuatorParams<T>& a) { return py::object(py::str(enum_name(a.model, actuator_names))); })
      .scalar("omega_min", &ActuatorParams<T>::omega_min, "rad/s")
      .scalar("omega_max", &ActuatorParams<T>::omega_max, "rad/s")
      .scalar("motor_time_constant", &ActuatorParams<T>::motor_time_constant, "s, first-order motor lag (0: none)");
  bind_value<ActuatorParams<T>>(m, "Actuators", "Actuator model (docs/theory.md §3.4).", ac, [](const ActuatorParams<T>& a) { return validate(a, "Actuators"); });

  auto di = std::make_shared<Fields<DisturbanceParams<T>>>("Disturbance");
  di->custom("enabled", "switch the disturbance on", [](DisturbanceParams<T>& d, py::handle h) { d.enabled = to_bool("Disturbance.enabled", h); },
             [](const DisturbanceParams<T>& d) { return py::object(py::bool_(d.enabled)); })
      .scalar("t_on", &DisturbanceParams<T>::t_on, "s, onset")
      .scalar("t_off", &DisturbanceParams<T>::t_off, "s, end (inf: never)")
      .vec3("steady_position", &DisturbanceParams<T>::steady_position, "m/s^2, steady part c of (d_x, d_y, d_z)")
      .scalar("sigma_position", &DisturbanceParams<T>::sigma_position, "m/s^2, noise standard deviation")
      .vec3("steady_attitude", &DisturbanceParams<T>::steady_attitude, "rad/s^2, steady part of (d_phi, d_theta, d_psi)")
      .scalar("sigma_attitude", &DisturbanceParams<T>::sigma_attitude, "rad/s^2")
      .scalar("sample_time", &DisturbanceParams<T>::sample_time, "s, noise hold time T_s")
      .custom("seed", "noise seed (integer >= 0)",
              [](DisturbanceParams<T>& d, py::handle h) {
                if (!py::isinstance<py::int_>(h) || py::isinstance<py::bool_>(h) || h.cast<py::int_>() < py::int_(0))
                  value_error("Disturbance.seed must be an integer in [0, 2**64)");
                try { d.seed = h.cast<std::uint64_t>(); } catch (const py::cast_error&) { value_error("Disturbance.seed must be an integer in [0, 2**64)"); }
              },
              [](const DisturbanceParams<T>& d) { return py::object(py::int_(d.seed)); });
  bind_value<DisturbanceParams<T>>(m, "Disturbance", "Wind disturbance (docs/theory.md §4): steady part plus held Gaussian noise over [t_on, t_off).",
                                   di, [](const DisturbanceParams<T>& d) { return validate(d, "Disturbance"); })
      .def("evaluate", [](const DisturbanceParams<T>& d, T t) { return to_array<6>(d.evaluate(t)); }, py::arg("t"),
           "(d_x, d_y, d_z, d_phi, d_theta, d_psi) at time t.");

  m.def("gaussian_sample", &gaussian_sample, py::arg("seed"), py::arg("stream"), py::arg("k"),
        "Standard normal sample k of stream `stream` for `seed` (counter-based, docs/theory.md §4).");

  auto rf = std::make_shared<Fields<PyReference>>("Reference");
  rf->custom("kind", "'spiral', 'hover', 'circle', 'lemniscate' or 'sampled'",
             [](PyReference& r, py::handle h) { r.ref.kind = to_enum("Reference.kind", h, reference_names); },
             [](const PyReference& r) { return py::object(py::str(enum_name(r.ref.kind, reference_names))); })
      .custom("amplitude", "m, A", [](PyReference& r, py::handle h) { r.ref.amplitude = to_scalar("Reference.amplitude", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.amplitude)); })
      .custom("angular_rate", "rad/s, omega", [](PyReference& r, py::handle h) { r.ref.angular_rate = to_scalar("Reference.angular_rate", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.angular_rate)); })
      .custom("climb_rate", "m/s, v_z of the spiral", [](PyReference& r, py::handle h) { r.ref.climb_rate = to_scalar("Reference.climb_rate", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.climb_rate)); })
      .custom("center", "m, (x, y, z) offset / hover point", [](PyReference& r, py::handle h) { r.ref.center = to_vec3("Reference.center", h); },
              [](const PyReference& r) { return py::object(to_array<3>(r.ref.center)); })
      .custom("yaw", "rad, psi_0", [](PyReference& r, py::handle h) { r.ref.yaw = to_scalar("Reference.yaw", h); },
              [](const PyReference& r) { return py::object(py::float_(r.ref.yaw)); })
      .custom("times", "s, sample times of the 'sampled' kind (strictly increasing)",
              [](PyReference& r, py::handle h) { r.times = to_vector("Reference.times", h); },
              [](const PyReference& r) { return py::object(py::array_t<T>(r.times.size(), r.times.data())); })
      .custom("positions", "m, (N, 3) sample positions of the 'sampled' kind",
              [](PyReference& r, py::handle h) {
                py::array_t<T, py::array::forcecast> a;
                try { a = py::array_t<T, py::array::forcecast>::ensure(h); } catch (const py::error_already_set&) {}
                if (!a || a.ndim() != 2 || a.shape(1) != 3) value_error("Reference.positions must be an array of shape (N, 3)");
                r.xs.clear(); r.ys.clear(); r.zs.clear();
                for (py::ssize_t i = 0; i < a.shape(0); ++i) { r.xs.push_back(a.at(i, 0)); r.ys.push_back(a.at(i, 1)); r.zs.push_back(a.at(i, 2)); }
              },
              [](const PyReference& r) {
                py::array_t<T> a({static_cast<py::ssize_t>(r.xs.size()), py::ssize_t(3)});
                for (std::size_t i = 0; i < r.xs.size(); ++i) { a.mutable_at(i, 0) = r.xs[i]; a.mutable_at(i, 1) = r.ys[i]; a.mutable_at(i, 2) = r.zs[i]; }
                return py::object(a);
              })
      .custom("yaw_samples", "rad, optional yaw per sample time of the 'sampled' kind",
              [](PyReference& r, py::handle h) { r.yaws = h.is_none() ? std::vector<T>{} : to_vector("Reference.yaw_samples", h); },
              [](const PyReference& r) { return py::object(py::array_t<T>(r.yaws.size(), r.yaws.data())); });
  bind_value<PyReference>(m, "Reference", "Reference trajectory (docs/theory.md §5).", rf, validate_reference)
      .def("evaluate", [](const PyReference& r, T t) {
        const ReferenceSample<T> s = r.ref.evaluate(t);
        py::dict d;
        d["position"] = to_array<3>(s.position);
        d["velocity"] = to_array<3>(s.velocity);
        d["acceleration"] = to_array<3>(s.acceleration);
        d["yaw"] = s.yaw;
        d["yaw_rate"] = s.yaw_rate;
        d["yaw_acceleration"] = s.yaw_acceleration;
        return d;
      }, py::arg("t"), "Position, velocity, acceleration (3,) and yaw with its rates at time t.");

  auto ms = std::make_shared<Fields<MetricSettings<T>>>("MetricSettings");
  ms->scalar("tol_position", &MetricSettings<T>::tol_position, "m, settling band of x, y, z")
      .scalar("tol_yaw", &MetricSettings<T>::tol_yaw, "rad, settling band of yaw")
      .scalar("error_window_start", &MetricSettings<T>::error_window_start, "s, RMSE/IAE/ITAE window start")
      .scalar("error_window_end", &MetricSettings<T>::error_window_end, "s, window end (inf: run end)")
      .scalar("variation_window_start", &MetricSettings<T>::variation_window_start, "s, control total-variation window start")
      .scalar("variation_window_end", &MetricSettings<T>::variation_window_end, "s, window end");
  bind_value<MetricSettings<T>>(m, "MetricSettings", "Metric tolerances and windows (docs/theory.md §9).", ms,
                                [](const MetricSettings<T>& s) { return validate(s, "MetricSettings"); });

  auto db = std::make_shared<Fields<DivergenceBounds<T>>>("DivergenceBounds");
  db->scalar("max_position", &DivergenceBounds<T>::max_position, "m")
      .scalar("max_speed", &DivergenceBounds<T>::max_speed, "m/s")
      .scalar("max_tilt", &DivergenceBounds<T>::max_tilt, "rad, |roll| and |pitch|")
      .scalar("max_rate", &DivergenceBounds<T>::max_rate, "rad/s");
  bind_value<DivergenceBounds<T>>(m, "DivergenceBounds", "State bounds beyond which a run stops as 'diverged' (docs/theory.md §8).", db,
                                  [](const DivergenceBounds<T>& b) {
                                    Scenario<T> s;
                                    s.bounds = b;
                                    return validate(s);
                                  });

  // --- Scenario -----------------------------------------------------------------------------
  auto sc = std::make_shared<Fields<PyScenario>>("Scenario");
  sc->custom("vehicle", "QuadParams of the plant",
             [](PyScenario& s, py::handle h) {
               if (!py::isinstance<QuadParams<T>>(h)) value_error("Scenario.vehicle must be a QuadParams");
               s.sc.vehicle = h.cast<QuadParams<T>>();
             },
             [](const PyScenario& s) { return py::cast(s.sc.vehicle); })
      .custom("plant", "'paper' (eq. 6) or 'rigid_body' (Newton-Euler)",
              [](PyScenario& s, py::handle h) { s.sc.plant = to_enum("Scenario.plant", h, plant_names); },
              [](const PyScenario& s) { return py::object(py::str(enum_name(s.sc.plant, plant_names))); })
      .custom("actuators", "Actuators",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<ActuatorParams<T>>(h)) value_error("Scenario.actuators must be an Actuators");
                s.sc.actuators = h.cast<ActuatorParams<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.actuators); })
      .custom("reference", "Reference",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<PyReference>(h)) value_error("Scenario.reference must be a Reference");
                s.reference = h.cast<PyReference>();
              },
              [](const PyScenario& s) { return py::cast(s.reference); })
      .custom("disturbance", "Disturbance",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<DisturbanceParams<T>>(h)) value_error("Scenario.disturbance must be a Disturbance");
                s.sc.disturbance = h.cast<DisturbanceParams<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.disturbance); })
      .custom("dt", "s, RK4 step", [](PyScenario& s, py::handle h) { s.sc.dt = to_scalar("Scenario.dt", h); },
              [](const PyScenario& s) { return py::object(py::float_(s.sc.dt)); })
      .custom("duration", "s, T", [](PyScenario& s, py::handle h) { s.sc.duration = to_scalar("Scenario.duration", h); },
              [](const PyScenario& s) { return py::object(py::float_(s.sc.duration)); })
      .custom("control_every", "run the controller every n-th step",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<py::int_>(h) || py::isinstance<py::bool_>(h)) value_error("Scenario.control_every must be an integer >= 1");
                const long long v = h.cast<long long>();
                if (v < 1 || v > 1000000000) value_error("Scenario.control_every must be an integer in [1, 1e9]");
                s.sc.control_every = static_cast<int>(v);
              },
              [](const PyScenario& s) { return py::object(py::int_(s.sc.control_every)); })
      .custom("initial_state", "(12,) initial state [x y z phi theta psi vx vy vz r1 r2 r3]",
              [](PyScenario& s, py::handle h) { s.sc.initial_state = to_vec<12>("Scenario.initial_state", h); },
              [](const PyScenario& s) { return py::object(to_array<12>(s.sc.initial_state)); })
      .custom("metrics", "MetricSettings",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<MetricSettings<T>>(h)) value_error("Scenario.metrics must be a MetricSettings");
                s.sc.metrics = h.cast<MetricSettings<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.metrics); })
      .custom("bounds", "DivergenceBounds",
              [](PyScenario& s, py::handle h) {
                if (!py::isinstance<DivergenceBounds<T>>(h)) value_error("Scenario.bounds must be a DivergenceBounds");
                s.sc.bounds = h.cast<DivergenceBounds<T>>();
              },
              [](const PyScenario& s) { return py::cast(s.sc.bounds); });
  bind_value<PyScenario>(m, "Scenario", "A complete simulation problem (docs/theory.md §8); the defaults are the paper scenario.", sc,
                         [](PyScenario& s) {
                           Check c = validate_reference(s.reference);
                           if (!c) return c;
                           Scenario<T> full = s.sc;
                           full.reference = s.reference.ref;
                           return validate(full);
                         })
      .def_static("paper", [] { return PyScenario{}; }, "The paper scenario of docs/theory.md §8 (spiral, T = 10 s, wind from 5 s, seed 0).")
      .def_property_readonly("steps", [](const PyScenario& s) { return s.sc.steps(); }, "Number of RK4 steps, round(duration / dt).");

  // --- Free functions -----------------------------------------------------------------------
  m.def("mix", [](py::handle U, const QuadParams<T>& p) { return to_array<4>(mix(to_vec<4>("U", U), p)); }, py::arg("U"), py::arg("params"),
        "Inverse mixing (docs/theory.md §2): U (4,) -> rotor speeds (4,), negative squares clipped to 0.");
  m.def("unmix", [](py::handle w, const QuadParams<T>& p) {
    const Vec4<T> omega = to_vec<4>("omega", w);
    if ((omega.array() < 0).any()) value_error("omega must be >= 0 (rotor speeds, rad/s)");
    return to_array<4>(unmix(omega, p));
  }, py::arg("omega"), py::arg("params"), "Mixing (docs/theory.md §2): rotor speeds (4,) -> U (4,).");
  m.def("omega_r", [](py::handle w) { return omega_r(to_vec<4>("omega", w)); }, py::arg("omega"),
        "Net rotor speed Omega_r = w2 + w4 - w1 - w3 (docs/theory.md §2).");
  m.def("quaternion_from_euler", [](T phi, T theta, T psi) { return to_array<4>(quaternion_from_euler(phi, theta, psi)); },
        py::arg("phi"), py::arg("theta"), py::arg("psi"),
        "Unit quaternion (w, x, y, z) of ZYX Euler angles, R = Rz(psi) Ry(theta) Rx(phi) (docs/theory.md §11).");
  m.def("controller_state", [](py::handle position, py::handle velocity, py::handle quaternion, py::handle body_rates,
                               T max_pitch) {
        return to_array<12>(state_from_flight("controller_state", position, velocity, quaternion, body_rates, max_pitch));
      }, py::arg("position"), py::arg("velocity"), py::arg("quaternion"), py::arg("body_rates"), py::arg("max_pitch") = 1.5,
      "The controller's 12-state (Euler angles and Euler rates) from a flight stack's position, velocity,\n"
      "attitude quaternion (w, x, y, z) and body rates (docs/theory.md §11). ValueError for a non-unit\n"
      "quaternion or a pitch beyond max_pitch (the Euler-rate singularity).");
  py::class_<PyFlightController>(m, "FlightController",
      "A dual-loop controller stepped from your own loop (docs/theory.md §6): one update per call, the\n"
      "command filter, the PID integrators and the previous command's net rotor speed kept between calls.\n\n"
      "FlightController(controller, model=None): `controller` a quadsmc.Controller; the model it assumes is\n"
      "controller.model, else `model`, else the default vehicle QuadParams().\n\n"
      "    fc = quadsmc.FlightController(quadsmc.default_controller('gftsmc'))\n"
      "    ref = quadsmc.Scenario.paper().reference.evaluate(0.0)\n"
      "    out = fc.update(x12, ref, dt=1e-4)          # x12: [x y z phi theta psi vx vy vz, Euler rates]\n"
      "    out = fc.update_flight(p, v, q_wxyz, body_rates, ref, dt=1e-4)   # a flight stack's view\n"
      "    out['U'], out['omega']                      # U1..U4 (N, N, N, N m), rotor speeds (rad/s)\n\n"
      "Driven with the same plant, it gives quadsmc.simulate(engine='scalar') bit for bit.")
      .def(py::init([](const PyController& pc, py::object model) {
             PyFlightController fc;
             if (pc.model) fc.model = *pc.model;
             else if (!model.is_none()) fc.model = model.cast<QuadParams<T>>();
             raise_if(validate(fc.model, "model"));
             fc.ctl = Controller<T>(pc.config, fc.model);
             raise_if(fc.ctl.validate());
             fc.ctl.reset();
             return fc;
           }),
           py::arg("controller"), py::arg("model") = py::none())
      .def("update", [](PyFlightController& fc, py::handle x, py::handle reference, T dt, py::handle omega_r) {
             return flight_update(fc, "FlightController.update", to_vec<12>("x", x), reference, dt, omega_r);
           },
           py::arg("x"), py::arg("reference"), py::arg("dt"), py::arg("omega_r") = py::none(),
           "One update from the 12-state x (Euler angles and Euler rates, docs/theory.md §1) and a reference sample\n"
           "(a dict as Reference.evaluate returns). dt: the control period (s). omega_r: the measured net rotor speed\n"
           "(rad/s); None takes the previous command's (inverse mixing with the model). Returns a dict with U,\n"
           "omega, s_position, s_attitude, attitude_command, virtual_control, tilt_limited. ValueError names\n"
           "what is wrong (non-finite state or reference, dt <= 0).")
      .def("update_flight", [](PyFlightController& fc, py::handle position, py::handle velocity, py::handle quaternion,
                               py::handle body_rates, py::handle reference, T dt, T max_pitch) {
             const char* fn = "FlightController.update_flight";
             return flight_update(fc, fn, state_from_flight(fn, position, velocity, quaternion, body_rates, max_pitch), reference,
                                  dt, py::none());
           },
           py::arg("position"), py::arg("velocity"), py::arg("quaternion"), py::arg("body_rates"), py::arg("reference"),
           py::arg("dt"), py::arg("max_pitch") = 1.5,
           "One update from a flight stack's view: position, velocity (m, m/s, z up), attitude quaternion (w, x, y, z)\n"
           "and body rates (rad/s), converted as in docs/theory.md §11. ValueError for a non-unit quaternion or a\n"
           "pitch beyond max_pitch.")
      .def("reset", [](PyFlightController& fc) { fc.ctl.reset(); fc.Omega_r_prev = T(0); fc.updates = 0; },
           "Forgets the command filter, the integrators and the previous command.")
      .def_property_readonly("updates", [](const PyFlightController& fc) { return fc.updates; }, "Updates made since the last reset.")
      .def_property_readonly("model", [](const PyFlightController& fc) { return fc.model; }, "The vehicle model the controller assumes.");
  m.def("plant_derivative", [](py::handle x, py::handle U, T Wr, py::handle d, const QuadParams<T>& p, py::handle model) {
    if (!std::isfinite(Wr)) value_error("omega_r must be finite");
    return to_array<12>(plant_derivative(to_vec<12>("state", x), to_vec<4>("U", U), Wr, to_vec<6>("disturbance", d), p,
                                         to_enum("model", model, plant_names)));
  }, py::arg("state"), py::arg("U"), py::arg("omega_r"), py::arg("disturbance"), py::arg("params"), py::arg("model") = "paper",
        "State derivative (12,) of the 'paper' or 'rigid_body' model (docs/theory.md §3).");
  m.def("plant_step", [](py::handle x, py::handle U, T Wr, py::handle d, const QuadParams<T>& p, py::handle model, T dt) {
    if (!std::isfinite(Wr)) value_error("omega_r must be finite");
    if (!(dt > T(0)) || !std::isfinite(dt)) value_error("dt must be finite and > 0 (got " + std::to_string(dt) + ")");
    raise_if(validate(p, "params"));
    return to_array<12>(rk4_step(to_vec<12>("state", x), to_vec<4>("U", U), Wr, to_vec<6>("disturbance", d), p,
                                 to_enum("model", model, plant_names), dt));
  }, py::arg("state"), py::arg("U"), py::arg("omega_r"), py::arg("disturbance"), py::arg("params"), py::arg("model") = "paper",
        py::arg("dt") = 1e-4,
        "One RK4 step (docs/theory.md §8) of the plant with U, the net rotor speed omega_r and the disturbance\n"
        "(d_x, d_y, d_z, d_phi, d_theta, d_psi) held over dt: the step quadsmc.simulate takes, for a loop of your own\n"
        "(with quadsmc.FlightController it reproduces simulate(engine='scalar') bit for bit).");
  m.def("euler_rates", [](py::handle eta, py::handle w) {
    const Vec3<T> e = to_vec<3>("eta", eta);
    return to_array<3>(euler_rates(e[0], e[1], to_vec<3>("body_rate", w)));
  }, py::arg("eta"), py::arg("body_rate"), "Euler rates W(eta) omega (docs/theory.md §3.2).");

  m.def("_simulate", &run_simulation, py::arg("scenario"), py::arg("controller"), py::arg("log_every") = 1,
        py::arg("engine") = "auto");
  m.def("_simulate_python", &run_python_controller, py::arg("scenario"), py::arg("controller"), py::arg("model"),
        py::arg("log_every") = 1, "The closed loop with a Python controller (see quadsmc.simulate).");
  m.def("_run_batch", &run_batch, py::arg("scenarios"), py::arg("controllers"), py::arg("workers") = 1,
        py::arg("progress") = py::none(), py::arg("engine") = "auto",
        "Runs (scenario, controller) pairs on worker threads; metrics per run. engine: 'auto', 'scalar' or a batch path.");
  m.def("engines", &engines_info, "Study engines: the scalar one and each batch path, with whether this machine runs it.");
  m.def("engine", &engine_name, py::arg("requested") = "auto", py::arg("single_run") = false,
        "The engine a study with engine=`requested` uses here ('auto' honours QUADSMC_SIMD); with "
        "single_run=True, the one simulate() uses.");
}
