// The generic part of every quadsmc FMU, independent of the FMI version: the instance (plain
// data plus a state), the rules on which call is legal when, the value checks driven by the
// variable table, stepping with the internal step, snapshots for get/set/serialize state.
#pragma once

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <new>

#include "variables.hpp"

namespace quadsmc::fmu {

// Co-simulation runs instantiated → initialization → step_complete (↔ step_failed) → terminated;
// model exchange runs instantiated → initialization → event_mode ↔ continuous_time → terminated.
enum class Phase { instantiated, initialization, step_complete, step_failed, terminated, error, event_mode, continuous_time };

inline const char* to_string(Phase p) {
  switch (p) {
    case Phase::instantiated: return "instantiated";
    case Phase::initialization: return "initialization mode";
    case Phase::step_complete: return "step complete";
    case Phase::step_failed: return "step failed";
    case Phase::terminated: return "terminated";
    case Phase::error: return "error";
    case Phase::event_mode: return "event mode";
    case Phase::continuous_time: return "continuous-time mode";
  }
  return "?";
}

enum class Status { ok, warning, discard, error };

/// Logger adapter: the FMI-version front end turns (status, category, text) into a callback.
struct Logger {
  void (*emit)(void* env, const char* instance, Status status, const char* category, const char* message) = nullptr;
  void* env = nullptr;
};

template <class Model> struct Instance {
  using Data = typename Model::Data;

  /// Everything a snapshot (get/set/serialize FMU state) must restore: plain data only.
  struct Snapshot {
    Phase phase = Phase::instantiated;
    double time = 0, start_time = 0;
    Data data;
  };

  char name[256] = {0};
  Logger logger;
  bool logging = false;
  bool model_exchange = false;  // instantiated for model exchange (the plant only)
  Snapshot s;
  Data preview;  // Initialization Mode: the outputs exitInitializationMode would publish (see readable)

  Instance(const char* instance_name, Logger log, bool logging_on) : logger(log), logging(logging_on) {
    std::snprintf(name, sizeof(name), "%s", instance_name ? instance_name : "");
  }

  void log(Status st, const char* category, const char* fmt, ...) const {
    if (!logger.emit) return;
    if (st == Status::ok && !logging) return;  // errors and warnings are always reported
    char msg[1024];
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(msg, sizeof(msg), fmt, args);
    va_end(args);
    for (char* c = msg; *c; ++c)
      if (*c == '%') *c = ' ';  // the message goes to a printf-style logger as its format
    logger.emit(logger.env, name, st, category, msg);
  }

  /// Logs `fmt` (with up to one %s argument) as an error and returns Status::error.
  Status fail(const char* fmt, const char* arg = "") {
    log(Status::error, "logStatusError", fmt, arg);
    return Status::error;
  }

  /// Checks that `function` may be called now; logs "Illegal call sequence" otherwise.
  bool allowed(const char* function, std::initializer_list<Phase> phases) {
    for (Phase p : phases)
      if (s.phase == p) return true;
    log(Status::error, "logStatusError", "Illegal call sequence: %s is not allowed in state '%s'", function, to_string(s.phase));
    return false;
  }

  const Variable* variable(unsigned vr, const char* function) {
    const auto& table = Model::variables();
    if (vr >= table.size()) {
      log(Status::error, "logStatusError", "%s: unknown value reference %u (the model has %u variables)", function, vr,
          static_cast<unsigned>(table.size()));
      return nullptr;
    }
    return &table[vr];
  }

  bool type_matches(const Variable& v, Type t, const char* function) {
    const bool ok = v.type == t || (t == Type::integer && v.type == Type::enumeration);
    if (!ok) log(Status::error, "logStatusError", "%s: variable '%s' (value reference %u) has another type", function, v.name.c_str(), v.vr);
    return ok;
  }

  /// May variable v be set now? Parameters before the end of initialization, inputs until the end.
  bool settable(const Variable& v, const char* function) {
    if (v.causality == Causality::output || v.causality == Causality::local) {
      log(Status::error, "logStatusError", "%s: '%s' is an output and cannot be set", function, v.name.c_str());
      return false;
    }
    const bool before_run = s.phase == Phase::instantiated || s.phase == Phase::initialization;
    if (v.causality == Causality::parameter && !before_run) {
      log(Status::error, "logStatusError", "%s: parameter '%s' can only be set before the end of initialization (state '%s')",
          function, v.name.c_str(), to_string(s.phase));
      return false;
    }
    const bool running = s.phase == Phase::step_complete || s.phase == Phase::event_mode || s.phase == Phase::continuous_time;
    if (v.causality == Causality::input && !(before_run || running)) {
      log(Status::error, "logStatusError", "%s: input '%s' cannot be set in state '%s'", function, v.name.c_str(), to_string(s.phase));
      return false;
    }
    return true;
  }

  /// The value check of the table: finite (or +inf where legal), > 0 / within [min, max].
  bool legal(const Variable& v, double x) {
    char range[96];
    if (v.positive) std::snprintf(range, sizeof(range), "> 0");
    else std::snprintf(range, sizeof(range), "in [%g, %g]", v.min, v.max);
    const bool inf_ok = v.allow_inf && x == HUGE_VAL;
    const bool ok = !std::isnan(x) && (std::isfinite(x) || inf_ok) &&
                    (inf_ok || (x >= v.min && (v.max_open ? x < v.max : x <= v.max))) && (!v.positive || x > 0);
    if (!ok && v.allowed)  // a described setting: its own words, as the library's validation gives them
      log(Status::error, "logStatusError", "'%s' must be %s (got %g)", v.name.c_str(), v.allowed, x);
    else if (!ok)
      log(Status::error, "logStatusError", "'%s' must be finite and %s%s (got %g)", v.name.c_str(), range,
          v.allow_inf ? " or +inf" : "", x);
    return ok;
  }

  Status set_real(const unsigned* vr, std::size_t n, const double* values) {
    if (!allowed("SetReal", {Phase::instantiated, Phase::initialization, Phase::step_complete, Phase::event_mode, Phase::continuous_time}))
      return Status::error;
    for (std::size_t i = 0; i < n; ++i) {
      const Variable* v = variable(vr[i], "SetReal");
      if (!v || !type_matches(*v, Type::real, "SetReal") || !settable(*v, "SetReal") || !legal(*v, values[i])) return Status::error;
    }
    for (std::size_t i = 0; i < n; ++i) at<double>(s.data, Model::variables()[vr[i]]) = values[i];
    Model::inputs_changed(s.data);
    return Status::ok;
  }

  Status set_integer(const unsigned* vr, std::size_t n, const long long* values) {
    if (!allowed("SetInteger", {Phase::instantiated, Phase::initialization, Phase::step_complete, Phase::event_mode, Phase::continuous_time}))
      return Status::error;
    for (std::size_t i = 0; i < n; ++i) {
      const Variable* v = variable(vr[i], "SetInteger");
      if (!v || !type_matches(*v, Type::integer, "SetInteger") || !settable(*v, "SetInteger")) return Status::error;
      const double x = static_cast<double>(values[i]);
      if (!(x >= v->min && x <= v->max) || x > 2147483647.0) {
        log(Status::error, "logStatusError", "'%s' must be an integer in [%g, %g] (got %lld)", v->name.c_str(), v->min,
            std::fmin(v->max, 2147483647.0), values[i]);
        return Status::error;
      }
    }
    for (std::size_t i = 0; i < n; ++i) at<int>(s.data, Model::variables()[vr[i]]) = static_cast<int>(values[i]);
    Model::inputs_changed(s.data);
    return Status::ok;
  }

  Status set_boolean(const unsigned* vr, std::size_t n, const bool* values) {
    if (!allowed("SetBoolean", {Phase::instantiated, Phase::initialization, Phase::step_complete, Phase::event_mode, Phase::continuous_time}))
      return Status::error;
    for (std::size_t i = 0; i < n; ++i) {
      const Variable* v = variable(vr[i], "SetBoolean");
      if (!v || !type_matches(*v, Type::boolean, "SetBoolean") || !settable(*v, "SetBoolean")) return Status::error;
    }
    for (std::size_t i = 0; i < n; ++i) at<bool>(s.data, Model::variables()[vr[i]]) = values[i];
    Model::inputs_changed(s.data);
    return Status::ok;
  }

  bool gettable(const char* function) {
    return allowed(function, {Phase::instantiated, Phase::initialization, Phase::step_complete, Phase::step_failed, Phase::terminated,
                              Phase::error, Phase::event_mode, Phase::continuous_time});
  }

  /// Applies the Integer aliases of the enumerations that were set (>= 0) to `d`.
  static void apply_aliases(Data& d) {
    for (const Variable& v : Model::variables()) {
      if (v.alias_of == static_cast<std::size_t>(-1) || at<int>(d, v) < 0) continue;
      *reinterpret_cast<int*>(reinterpret_cast<char*>(&d) + v.alias_of) = at<int>(d, v);
    }
  }

  /// The data a get call reads. In Initialization Mode the outputs are the InitialUnknowns the
  /// model description declares: what exitInitializationMode will publish from the parameters
  /// and inputs set so far (docs/design.md#fmu-semantics), made on a copy at each call so that nothing is
  /// committed (a few microseconds). Parameters that cannot be initialized make the call an
  /// error that says why.
  const Data* readable(const char* function) {
    if (s.phase != Phase::initialization) {
      Model::refresh_outputs(s.data);
      return &s.data;
    }
    preview = s.data;
    apply_aliases(preview);
    const Check c = Model::initialize(preview, s.start_time);
    if (!c) {
      log(Status::error, "logStatusError", "%s in initialization mode: the initial outputs cannot be computed: invalid parameters: %s",
          function, c.message);
      return nullptr;
    }
    return &preview;
  }

  Status get_real(const unsigned* vr, std::size_t n, double* values) {
    if (!gettable("GetReal")) return Status::error;
    for (std::size_t i = 0; i < n; ++i) {
      const Variable* v = variable(vr[i], "GetReal");
      if (!v || !type_matches(*v, Type::real, "GetReal")) return Status::error;
    }
    const Data* d = readable("GetReal");
    if (!d) return Status::error;
    for (std::size_t i = 0; i < n; ++i) values[i] = at<double>(*d, Model::variables()[vr[i]]);
    return Status::ok;
  }

  Status get_integer(const unsigned* vr, std::size_t n, long long* values) {
    if (!gettable("GetInteger")) return Status::error;
    for (std::size_t i = 0; i < n; ++i) {
      const Variable* v = variable(vr[i], "GetInteger");
      if (!v || !type_matches(*v, Type::integer, "GetInteger")) return Status::error;
    }
    const Data* d = readable("GetInteger");
    if (!d) return Status::error;
    for (std::size_t i = 0; i < n; ++i) values[i] = at<int>(*d, Model::variables()[vr[i]]);
    return Status::ok;
  }

  Status get_boolean(const unsigned* vr, std::size_t n, bool* values) {
    if (!gettable("GetBoolean")) return Status::error;
    for (std::size_t i = 0; i < n; ++i) {
      const Variable* v = variable(vr[i], "GetBoolean");
      if (!v || !type_matches(*v, Type::boolean, "GetBoolean")) return Status::error;
    }
    const Data* d = readable("GetBoolean");
    if (!d) return Status::error;
    for (std::size_t i = 0; i < n; ++i) values[i] = at<bool>(*d, Model::variables()[vr[i]]);
    return Status::ok;
  }

  Status setup(double start_time) {
    if (!allowed("SetupExperiment", {Phase::instantiated})) return Status::error;
    if (!std::isfinite(start_time)) return fail("SetupExperiment: the start time must be finite");
    if (Model::needs_zero_start && start_time != 0.0) {
      log(Status::error, "logStatusError", "SetupExperiment: %s runs its reference from t = 0; the start time must be 0 (got %g)",
          Model::identifier, start_time);
      return Status::error;
    }
    s.start_time = s.time = start_time;
    return Status::ok;
  }

  Status enter_initialization() {
    if (!allowed("EnterInitializationMode", {Phase::instantiated})) return Status::error;
    s.phase = Phase::initialization;
    return Status::ok;
  }

  Status exit_initialization() {
    if (!allowed("ExitInitializationMode", {Phase::initialization})) return Status::error;
    apply_aliases(s.data);  // Integer aliases of enumerations take effect
    const Check c = Model::initialize(s.data, s.start_time);
    if (!c) {
      log(Status::error, "logStatusError", "invalid parameters: %s", c.message);
      s.phase = Phase::error;
      return Status::error;
    }
    s.phase = model_exchange ? Phase::event_mode : Phase::step_complete;
    log(Status::ok, "logEvents", "initialized at t = %g", s.time);
    return Status::ok;
  }

  Status do_step(double t, double h) {
    if (!allowed("DoStep", {Phase::step_complete})) return Status::error;
    if (!(h > 0) || !std::isfinite(h)) {
      log(Status::error, "logStatusError", "DoStep: the communication step size must be finite and > 0 (got %g)", h);
      return Status::error;
    }
    if (!std::isfinite(t) || std::fabs(t - s.time) > 1e-9 * std::fmax(1.0, std::fabs(s.time))) {
      log(Status::error, "logStatusError", "DoStep: the communication point %.17g does not match the FMU time %.17g", t, s.time);
      return Status::error;
    }
    // Any step is integrated (docs/design.md#simulation): whole internal steps, then a shorter one where
    // the model has one; the bound keeps one call's work finite (never a hang).
    const double dt = Model::internal_step(s.data);
    if (h / dt > 1e8) {
      log(Status::error, "logStatusError", "DoStep: the communication step %g is more than 1e8 internal steps of dt = %g", h, dt);
      return Status::error;
    }
    const char* why = "";
    if (!Model::step(s.data, t - s.start_time, h, why)) {
      s.phase = Phase::step_failed;
      log(Status::discard, "logStatusDiscard", "DoStep at t = %g: %s", t, why);
      return Status::discard;
    }
    s.time = t + h;
    return Status::ok;
  }

  Status terminate() {
    if (!allowed("Terminate", {Phase::initialization, Phase::step_complete, Phase::step_failed, Phase::event_mode, Phase::continuous_time}))
      return Status::error;
    s.phase = Phase::terminated;
    return Status::ok;
  }

  Status reset() {
    s = Snapshot{};  // start values again, state 'instantiated'
    return Status::ok;
  }

  // --- model exchange (docs/design.md#fmu-semantics): continuous states, no events ------------------
  // Only models with `model_exchange = true` (the plant) are instantiated this way.
  static constexpr std::size_t states() { return Model::model_exchange ? Model::continuous_states : 0; }

  Status enter_event_mode() {
    if (!allowed("EnterEventMode", {Phase::event_mode, Phase::continuous_time})) return Status::error;
    s.phase = Phase::event_mode;
    return Status::ok;
  }
  /// No time, state or step events: the discrete update is empty.
  Status update_discrete_states() {
    if (!allowed("NewDiscreteStates", {Phase::event_mode})) return Status::error;
    return Status::ok;
  }
  Status enter_continuous_time() {
    if (!allowed("EnterContinuousTimeMode", {Phase::event_mode})) return Status::error;
    s.phase = Phase::continuous_time;
    return Status::ok;
  }
  Status completed_integrator_step() {
    if (!allowed("CompletedIntegratorStep", {Phase::continuous_time})) return Status::error;
    return Status::ok;
  }
  Status set_time(double t) {
    if (!allowed("SetTime", {Phase::event_mode, Phase::continuous_time})) return Status::error;
    if (!std::isfinite(t)) {
      log(Status::error, "logStatusError", "SetTime: the time must be finite (got %g)", t);
      return Status::error;
    }
    s.time = t;
    return Status::ok;
  }
  bool state_count(std::size_t n, const char* function) {
    if (n == states()) return true;
    log(Status::error, "logStatusError", "%s: %u continuous states given, the model has %u", function, static_cast<unsigned>(n),
        static_cast<unsigned>(states()));
    return false;
  }
  Status set_states(const double* x, std::size_t n) {
    if (!allowed("SetContinuousStates", {Phase::continuous_time})) return Status::error;
    if (!state_count(n, "SetContinuousStates")) return Status::error;
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(x[i])) {
        log(Status::error, "logStatusError", "SetContinuousStates: state %u must be finite (got %g)", static_cast<unsigned>(i), x[i]);
        return Status::error;
      }
    if constexpr (Model::model_exchange) Model::set_states(s.data, x);
    return Status::ok;
  }
  Status get_states(double* x, std::size_t n) {
    if (!allowed("GetContinuousStates", {Phase::initialization, Phase::event_mode, Phase::continuous_time, Phase::terminated})) return Status::error;
    if (!state_count(n, "GetContinuousStates")) return Status::error;
    if constexpr (Model::model_exchange) {
      const Data* d = s.phase == Phase::initialization ? readable("GetContinuousStates") : &s.data;
      if (!d) return Status::error;
      Model::get_states(*d, x);
    }
    return Status::ok;
  }
  Status get_derivatives(double* dx, std::size_t n) {
    if (!allowed("GetDerivatives", {Phase::initialization, Phase::event_mode, Phase::continuous_time, Phase::terminated})) return Status::error;
    if (!state_count(n, "GetDerivatives")) return Status::error;
    if constexpr (Model::model_exchange) {
      const Data* d = s.phase == Phase::initialization ? readable("GetDerivatives") : &s.data;
      if (!d) return Status::error;
      Model::derivatives(*d, dx);
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(dx[i])) {
          log(Status::error, "logStatusError", "GetDerivatives: derivative %u is not finite at t = %g", static_cast<unsigned>(i), s.time);
          return Status::error;
        }
    }
    return Status::ok;
  }
  Status get_nominals(double* x, std::size_t n) {
    if (!state_count(n, "GetNominalsOfContinuousStates")) return Status::error;
    for (std::size_t i = 0; i < n; ++i) x[i] = 1.0;  // metres, radians and their rates: order one
    return Status::ok;
  }
  Status get_event_indicators(std::size_t n) {
    if (n == 0) return Status::ok;
    log(Status::error, "logStatusError", "GetEventIndicators: the model has no event indicators (%u asked)", static_cast<unsigned>(n));
    return Status::error;
  }

  // --- snapshots -------------------------------------------------------------------------
  static constexpr std::uint64_t magic = 0x31434d5351534d51ull;  // "QMSQSMC1"

  std::size_t serialized_size() const { return sizeof(magic) + sizeof(std::uint64_t) + sizeof(Snapshot); }

  void serialize(const Snapshot& snap, unsigned char* out) const {
    const std::uint64_t size = sizeof(Snapshot);
    std::memcpy(out, &magic, sizeof(magic));
    std::memcpy(out + sizeof(magic), &size, sizeof(size));
    // The snapshot is plain data: fixed-size Eigen matrices keep their coefficients inline.
    std::memcpy(out + sizeof(magic) + sizeof(size), static_cast<const void*>(&snap), sizeof(Snapshot));
  }

  bool deserialize(const unsigned char* in, std::size_t n, Snapshot& snap) {
    std::uint64_t m = 0, size = 0;
    if (n != serialized_size()) {
      log(Status::error, "logStatusError", "DeSerializeFMUstate: %u bytes given, %u expected", static_cast<unsigned>(n),
          static_cast<unsigned>(serialized_size()));
      return false;
    }
    std::memcpy(&m, in, sizeof(m));
    std::memcpy(&size, in + sizeof(m), sizeof(size));
    if (m != magic || size != sizeof(Snapshot)) {
      log(Status::error, "logStatusError", "DeSerializeFMUstate: not a state of %s", Model::identifier);
      return false;
    }
    std::memcpy(static_cast<void*>(&snap), in + sizeof(m) + sizeof(size), sizeof(Snapshot));
    return true;
  }
};

}  // namespace quadsmc::fmu
