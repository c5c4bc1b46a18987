// Shared by the binding files (one per subsystem: vehicle, laws, controller, scenario and runs,
// engines): conversions between Python objects and the library's structs, the field tables every
// bound value class is described by, the wrappers more than one file passes around (scenario,
// controller, reference) and the metrics' dict. What one file alone uses lives in that file. No
// control law or model is written here.
#pragma once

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
#include <condition_variable>
#include <mutex>
#include <functional>
#include <map>
#include <thread>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace py = pybind11;

namespace quadsmc_py {
using namespace quadsmc;
using T = double;


[[noreturn]] inline void value_error(const std::string& msg) { throw py::value_error(msg); }

/// The Crazyflie variant called `name`, or a ValueError that lists the published ones.
inline const CrazyflieData& crazyflie_variant(const std::string& name) {
  const CrazyflieData* d = find_crazyflie(name.c_str());
  if (!d) value_error("variant must be one of the Crazyflie variants drone-models publishes: " + std::string(crazyflie_variants) +
                      " (got '" + name + "')");
  return *d;
}

inline void raise_if(const Check& c) {
  if (!c) value_error(c.message);
}

// ---------------------------------------------------------------------------------------------
// Conversions with messages that name the parameter.

inline T to_scalar(const std::string& name, py::handle h) {
  if (py::isinstance<py::bool_>(h)) value_error(name + " must be a number (got a bool)");
  try {
    return h.cast<T>();
  } catch (const py::cast_error&) {
    value_error(name + " must be a number (got " + std::string(py::str(py::type::of(h).attr("__name__"))) + ")");
  }
}

/// A scalar (broadcast to the three axes) or a sequence of three numbers.
inline Vec3<T> to_vec3(const std::string& name, py::handle h) {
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

inline std::vector<T> to_vector(const std::string& name, py::handle h) {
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

inline bool to_bool(const std::string& name, py::handle h) {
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

inline const std::vector<std::pair<const char*, PlantModel>> plant_names = {{"paper", PlantModel::paper}, {"rigid_body", PlantModel::rigid_body}};
inline const std::vector<std::pair<const char*, RotorLayout>> layout_names = {{"plus", RotorLayout::plus}, {"x", RotorLayout::x}};
inline const std::vector<std::pair<const char*, ActuatorModel>> actuator_names = {{"ideal", ActuatorModel::ideal}, {"rotors", ActuatorModel::rotors}};
inline const std::vector<std::pair<const char*, RotorMixer>> mixer_names = {{"clip", RotorMixer::clip}, {"prioritized", RotorMixer::prioritized}};
inline const std::vector<std::pair<const char*, ReferenceKind>> reference_names = {
    {"spiral", ReferenceKind::spiral}, {"hover", ReferenceKind::hover}, {"circle", ReferenceKind::circle},
    {"lemniscate", ReferenceKind::lemniscate}, {"sampled", ReferenceKind::sampled}};
inline const std::vector<std::pair<const char*, Reaching>> reaching_names = {{"paper", Reaching::paper}, {"saturated", Reaching::saturated}};
inline const std::vector<std::pair<const char*, LawKind>> law_names = {
    {"gftsmc", LawKind::gftsmc}, {"ntsmc", LawKind::ntsmc}, {"smc", LawKind::smc}, {"pid", LawKind::pid}, {"stsmc", LawKind::stsmc},
    {"mellinger", LawKind::mellinger}, {"se3", LawKind::se3}, {"indi", LawKind::indi}, {"l1", LawKind::l1}};

// ---------------------------------------------------------------------------------------------
// A field table per bound struct: one description drives the keyword constructor, the read-only
// properties, replace(), to_dict(), repr and equality, so every class behaves the same way.

template <class S> struct Field {
  std::string name, doc;
  std::function<void(S&, py::handle)> set;
  std::function<py::object(const S&)> get;
  bool repr_if_set = false;  // a later addition: left out of repr at its default (see Fields::added_later)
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

  /// Marks the field added last as added after a release: repr leaves it out while it has its
  /// default value, so that the repr of a value that does not use it — which studies store as their
  /// definition (quadsmc.store, the tuner's storage) — is the one earlier releases wrote, and their
  /// results files and studies resume.
  Fields& added_later() {
    fields_.back().repr_if_set = true;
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

/// Raises the validation failure of a value built from `kw`. A per-axis gain given as one number
/// (broadcast to the three axes) is named without an axis: "SMC.k must be ..." rather than
/// "SMC.k[0] ...", which would point at an index the caller never wrote.
inline void raise_if(const Check& c, const py::kwargs& kw) {
  if (c) return;
  std::string msg = c.message;
  for (auto item : kw) {
    if (!(py::isinstance<py::float_>(item.second) || py::isinstance<py::int_>(item.second))) continue;
    for (const char* sep : {".", "/"}) {  // "SMC.k[0]", and a ratio such as "NTSMC.p/q[0]"
      const std::string key = sep + item.first.cast<std::string>();
      for (const char* axis : {"[0]", "[1]", "[2]"}) {
        const std::string indexed = key + axis;
        for (std::size_t at = msg.find(indexed); at != std::string::npos; at = msg.find(indexed, at + key.size()))
          msg.replace(at, indexed.size(), key);
      }
    }
  }
  value_error(msg);
}

/// One field's value for str(): a nested value indented under its name, an array whose axes are
/// equal as one number (the way a gain given as one number was written), other arrays as lists.
inline std::string readable(const py::object& v, const std::string& indent) {
  if (py::hasattr(v, "to_dict") && py::hasattr(v, "replace")) {
    std::string text = py::str(v);
    for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1 + indent.size()))
      text.insert(at + 1, indent);
    return text;
  }
  if (py::isinstance<py::array>(v)) {
    const auto a = py::array_t<T, py::array::forcecast>::ensure(v);
    if (a && a.ndim() == 1 && a.size() > 1) {
      bool same = true;
      for (py::ssize_t i = 1; i < a.size(); ++i) same = same && a.at(i) == a.at(0);
      if (same) return std::string(py::repr(py::float_(a.at(0))));
    }
    return std::string(py::repr(v.attr("tolist")()));
  }
  return std::string(py::repr(v));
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
            raise_if(validate_fn(s), kw);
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
    raise_if(validate_fn(s), kw);
    return s;
  }, "A validated copy with the given parameters changed.");
  cls.def("to_dict", [fields](const S& s) { return fields->to_dict(s); }, "The parameters as a plain dict.");
  cls.def("__repr__", [fields, make_default](const S& s) {
    std::string r = fields->owner() + "(";
    bool first = true;
    const S defaults = make_default();
    for (const auto& f : fields->all()) {
      if (f.repr_if_set && values_equal(f.get(s), f.get(defaults))) continue;
      r += (first ? "" : ", ") + f.name + "=" + std::string(py::repr(f.get(s)));
      first = false;
    }
    return r + ")";
  });
  // str() is for reading: one parameter per line, nested values indented; repr() stays the one-line
  // evaluable form that studies store as their definition.
  cls.def("__str__", [fields, make_default](const S& s) {
    std::string r = fields->owner() + "(";
    const S defaults = make_default();
    for (const auto& f : fields->all()) {
      if (f.repr_if_set && values_equal(f.get(s), f.get(defaults))) continue;
      r += "\n  " + f.name + "=" + readable(f.get(s), "  ") + ",";
    }
    return r + "\n)";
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

// ---------------------------------------------------------------------------------------------
// Metrics and simulation.

inline py::dict channel_dict(const Vec4<T>& v, bool inputs) {
  static const char* channels[4] = {"x", "y", "z", "yaw"};
  static const char* us[4] = {"U1", "U2", "U3", "U4"};
  py::dict d;
  for (int i = 0; i < 4; ++i) d[inputs ? us[i] : channels[i]] = v[i];
  return d;
}

inline py::dict metrics_dict(const Metrics<T>& m) {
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
  // chattering and estimation (docs/methods.md#chattering-metrics, theory.md#kalman-filter)
  py::dict hf;
  hf["U2"] = m.high_frequency_share[0], hf["U3"] = m.high_frequency_share[1], hf["U4"] = m.high_frequency_share[2];
  d["high_frequency_share"] = hf;
  d["rotor_command_variation"] = m.rotor_command_variation;
  d["saturation_share"] = m.saturation_share;
  const auto axes = [](const Vec3<T>& v, T scale) {
    py::dict a;
    a["x"] = v[0] * scale, a["y"] = v[1] * scale, a["z"] = v[2] * scale;
    return a;
  };
  d["estimation_rms_position"] = axes(m.estimation_rms_position, T(1));
  d["estimation_rms_velocity"] = axes(m.estimation_rms_velocity, T(1));
  d["estimation_rms_attitude_deg"] = axes(m.estimation_rms_attitude, T(180.0 / 3.14159265358979323846));
  return d;
}

/// The controller's 12-state from a flight stack's view (docs/design.md#flight-adapter); ValueError names `fn`.
inline Vec12<T> state_from_flight(const char* fn, py::handle position, py::handle velocity, py::handle quaternion,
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

/// Arrays for every `log_every`-th sample of a run and the sink that fills them.

// --- engines.cpp ------------------------------------------------------------------------------
/// The kernel simulate() runs one vehicle on, or null for the scalar engine.
quadsmc_batch_kernel_simulate_fn single_run_kernel(const std::string& engine);
/// The engine a study (or, with single_run, one simulate()) with `requested` uses here.
std::string engine_name(const std::string& requested, bool single_run);
py::list engines_info();
py::list run_batch(const std::vector<PyScenario>& scenarios, const std::vector<PyController>& controllers, int workers,
                   py::object progress, const std::string& engine);

// --- one function per subsystem, called in this order by the module ---------------------------
void bind_vehicle(py::module_& m);
void bind_laws(py::module_& m);
void bind_controller(py::module_& m);
void bind_scenario(py::module_& m);
void bind_runs(py::module_& m);
void bind_wind(py::module_& m);
void bind_formation(py::module_& m);
void bind_stack(py::module_& m);
FlightStack<T> stack_preset(const std::string& name);

}  // namespace quadsmc_py
