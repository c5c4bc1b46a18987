// FMI 2.0 front end (co-simulation, and model exchange for models that offer it), compiled once per model (QUADSMC_FMU_MODEL_HEADER and
// QUADSMC_FMU_MODEL name it). Every function checks its instance and state through Instance<>.
#include "fmi2Functions.h"

#include QUADSMC_FMU_MODEL_HEADER

#include "instance.hpp"

#include <string>

using namespace quadsmc::fmu;
using Model = QUADSMC_FMU_MODEL;
using Inst = Instance<Model>;

namespace {

fmi2Status to_fmi2(Status s) {
  switch (s) {
    case Status::ok: return fmi2OK;
    case Status::warning: return fmi2Warning;
    case Status::discard: return fmi2Discard;
    case Status::error: return fmi2Error;
  }
  return fmi2Error;
}

struct Fmi2Env {
  fmi2CallbackFunctions cb;
};

void emit2(void* env, const char* instance, Status st, const char* category, const char* message) {
  auto* e = static_cast<Fmi2Env*>(env);
  if (e && e->cb.logger) e->cb.logger(e->cb.componentEnvironment, instance, to_fmi2(st), category, message);
}

/// The instance with its callbacks: one allocation at instantiation, none afterwards.
struct Component {
  Fmi2Env env;
  Inst inst;
  Component(const char* name, const fmi2CallbackFunctions* cb, bool logging)
      : env{*cb}, inst(name, Logger{emit2, nullptr}, logging) {
    inst.logger.env = &env;
  }
};

Component* get(fmi2Component c) { return static_cast<Component*>(c); }

const std::string& token() {
  static const std::string t = table_token(Model::identifier, Model::variables());
  return t;
}

template <class F> fmi2Status guarded(fmi2Component c, F&& f) {
  if (!c) return fmi2Error;
  return to_fmi2(f(get(c)->inst));
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t, const fmi2String[]) {
  if (!c) return fmi2Error;
  get(c)->inst.logging = loggingOn != fmi2False;
  return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String guid, fmi2String, const fmi2CallbackFunctions* functions,
                              fmi2Boolean, fmi2Boolean loggingOn) {
  static const fmi2CallbackFunctions none{nullptr, nullptr, nullptr, nullptr, nullptr};
  const fmi2CallbackFunctions* cb = functions ? functions : &none;
  const auto refuse = [&](const char* why) -> fmi2Component {
    if (cb->logger) cb->logger(cb->componentEnvironment, instanceName, fmi2Error, "logStatusError", why);
    return nullptr;
  };
  if (!instanceName || !instanceName[0]) return refuse("fmi2Instantiate: the instance name must not be empty");
  if (fmuType != fmi2CoSimulation && !(fmuType == fmi2ModelExchange && Model::model_exchange))
    return refuse(Model::model_exchange ? "fmi2Instantiate: the FMU type must be fmi2CoSimulation or fmi2ModelExchange"
                                        : "fmi2Instantiate: this FMU supports co-simulation only");
  if (!guid || token() != guid) return refuse("fmi2Instantiate: the GUID does not match this FMU's modelDescription.xml");
  try {
    auto* component = new Component(instanceName, cb, loggingOn != fmi2False);
    component->inst.model_exchange = fmuType == fmi2ModelExchange;
    return component;
  } catch (const std::bad_alloc&) {
    return refuse("fmi2Instantiate: out of memory");
  }
}

void fmi2FreeInstance(fmi2Component c) { delete get(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real startTime, fmi2Boolean, fmi2Real) {
  return guarded(c, [&](Inst& i) { return i.setup(startTime); });
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return guarded(c, [](Inst& i) { return i.enter_initialization(); }); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return guarded(c, [](Inst& i) { return i.exit_initialization(); }); }
fmi2Status fmi2Terminate(fmi2Component c) { return guarded(c, [](Inst& i) { return i.terminate(); }); }
fmi2Status fmi2Reset(fmi2Component c) { return guarded(c, [](Inst& i) { return i.reset(); }); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
  return guarded(c, [&](Inst& i) { return n && (!vr || !value) ? i.fail("GetReal: null array") : i.get_real(vr, n, value); });
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !value)) return i.fail("GetInteger: null array");
    for (size_t k = 0; k < n; ++k) {  // element by element: no allocation per call
      long long v = 0;
      const Status s = i.get_integer(&vr[k], 1, &v);
      if (s != Status::ok) return s;
      value[k] = static_cast<fmi2Integer>(v);
    }
    return Status::ok;
  });
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !value)) return i.fail("GetBoolean: null array");
    for (size_t k = 0; k < n; ++k) {
      bool v = false;
      const Status s = i.get_boolean(&vr[k], 1, &v);
      if (s != Status::ok) return s;
      value[k] = v ? fmi2True : fmi2False;
    }
    return Status::ok;
  });
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t n, fmi2String[]) {
  return guarded(c, [&](Inst& i) { return n ? i.fail("GetString: this FMU has no string variables") : Status::ok; });
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
  return guarded(c, [&](Inst& i) { return n && (!vr || !value) ? i.fail("SetReal: null array") : i.set_real(vr, n, value); });
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !value)) return i.fail("SetInteger: null array");
    for (size_t k = 0; k < n; ++k) {  // all-or-nothing is kept: values are checked one by one first
      const long long v = value[k];
      const Variable* var = i.variable(vr[k], "SetInteger");
      if (!var || !i.type_matches(*var, Type::integer, "SetInteger") || !i.settable(*var, "SetInteger")) return Status::error;
      if (!(v >= var->min && v <= var->max) || v > 2147483647LL) return i.set_integer(&vr[k], 1, &v);  // logs the range error
    }
    for (size_t k = 0; k < n; ++k) {
      const long long v = value[k];
      const Status s = i.set_integer(&vr[k], 1, &v);
      if (s != Status::ok) return s;
    }
    return Status::ok;
  });
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !value)) return i.fail("SetBoolean: null array");
    for (size_t k = 0; k < n; ++k) {
      const Variable* var = i.variable(vr[k], "SetBoolean");
      if (!var || !i.type_matches(*var, Type::boolean, "SetBoolean") || !i.settable(*var, "SetBoolean")) return Status::error;
    }
    for (size_t k = 0; k < n; ++k) {
      const bool v = value[k] != fmi2False;
      const Status s = i.set_boolean(&vr[k], 1, &v);
      if (s != Status::ok) return s;
    }
    return Status::ok;
  });
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t n, const fmi2String[]) {
  return guarded(c, [&](Inst& i) { return n ? i.fail("SetString: this FMU has no string variables") : Status::ok; });
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
  return guarded(c, [&](Inst& i) {
    if (!state) return i.fail("GetFMUstate: null pointer");
    auto* snap = static_cast<Inst::Snapshot*>(*state);
    if (snap) *snap = i.s;  // reuse the caller's earlier state object
    else *state = new Inst::Snapshot(i.s);
    return Status::ok;
  });
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
  return guarded(c, [&](Inst& i) {
    if (!state) return i.fail("SetFMUstate: null state");
    i.s = *static_cast<Inst::Snapshot*>(state);
    return Status::ok;
  });
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state) {
  return guarded(c, [&](Inst&) {
    if (state) {
      delete static_cast<Inst::Snapshot*>(*state);
      *state = nullptr;
    }
    return Status::ok;
  });
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t* size) {
  return guarded(c, [&](Inst& i) {
    if (!size) return i.fail("SerializedFMUstateSize: null pointer");
    *size = i.serialized_size();
    return Status::ok;
  });
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
  return guarded(c, [&](Inst& i) {
    if (!state || !bytes) return i.fail("SerializeFMUstate: null state or buffer");
    if (size < i.serialized_size()) return i.fail("SerializeFMUstate: the buffer is too small");
    i.serialize(*static_cast<Inst::Snapshot*>(state), reinterpret_cast<unsigned char*>(bytes));
    return Status::ok;
  });
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate* state) {
  return guarded(c, [&](Inst& i) {
    if (!bytes || !state) return i.fail("DeSerializeFMUstate: null buffer or state");
    auto* snap = new Inst::Snapshot();
    if (!i.deserialize(reinterpret_cast<const unsigned char*>(bytes), size, *snap)) {
      delete snap;
      return Status::error;
    }
    *state = snap;
    return Status::ok;
  });
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2ValueReference[], size_t,
                                        const fmi2Real[], fmi2Real[]) {
  return guarded(c, [](Inst& i) { return i.fail("GetDirectionalDerivative: not provided by this FMU"); });
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[], const fmi2Real[]) {
  return guarded(c, [](Inst& i) { return i.fail("SetRealInputDerivatives: not provided by this FMU"); });
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[], fmi2Real[]) {
  return guarded(c, [](Inst& i) { return i.fail("GetRealOutputDerivatives: not provided by this FMU"); });
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {
  return guarded(c, [&](Inst& i) { return i.do_step(t, h); });
}
fmi2Status fmi2CancelStep(fmi2Component c) {
  return guarded(c, [](Inst& i) { return i.fail("CancelStep: steps are never asynchronous here"); });
}
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status* value) {
  return guarded(c, [&](Inst& i) {
    if (!value) return i.fail("GetStatus: null pointer");
    *value = i.s.phase == Phase::step_failed ? fmi2Discard : fmi2OK;
    return Status::ok;
  });
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real* value) {
  return guarded(c, [&](Inst& i) {
    if (!value || kind != fmi2LastSuccessfulTime) return i.fail("GetRealStatus: only fmi2LastSuccessfulTime is provided");
    *value = i.s.time;
    return Status::ok;
  });
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) {
  return guarded(c, [](Inst& i) { return i.fail("GetIntegerStatus: not provided"); });
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean* value) {
  return guarded(c, [&](Inst& i) {
    if (!value || kind != fmi2Terminated) return i.fail("GetBooleanStatus: only fmi2Terminated is provided");
    *value = i.s.phase == Phase::step_failed ? fmi2True : fmi2False;
    return Status::ok;
  });
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) {
  return guarded(c, [](Inst& i) { return i.fail("GetStringStatus: not provided"); });
}

// --- model exchange -------------------------------------------------------------------------

fmi2Status fmi2EnterEventMode(fmi2Component c) { return guarded(c, [](Inst& i) { return i.enter_event_mode(); }); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
  return guarded(c, [&](Inst& i) {
    if (!info) return i.fail("NewDiscreteStates: null event info");
    const Status s = i.update_discrete_states();
    if (s == Status::ok) *info = fmi2EventInfo{fmi2False, fmi2False, fmi2False, fmi2False, fmi2False, 0.0};
    return s;
  });
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return guarded(c, [](Inst& i) { return i.enter_continuous_time(); }); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean, fmi2Boolean* enterEventMode, fmi2Boolean* terminate) {
  return guarded(c, [&](Inst& i) {
    if (!enterEventMode || !terminate) return i.fail("CompletedIntegratorStep: null pointer");
    const Status s = i.completed_integrator_step();
    if (s == Status::ok) *enterEventMode = *terminate = fmi2False;
    return s;
  });
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { return guarded(c, [&](Inst& i) { return i.set_time(t); }); }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !x ? i.fail("SetContinuousStates: null array") : i.set_states(x, n); });
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !dx ? i.fail("GetDerivatives: null array") : i.get_derivatives(dx, n); });
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real[], size_t n) {
  return guarded(c, [&](Inst& i) { return i.get_event_indicators(n); });
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !x ? i.fail("GetContinuousStates: null array") : i.get_states(x, n); });
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !x ? i.fail("GetNominalsOfContinuousStates: null array") : i.get_nominals(x, n); });
}

}  // extern "C"
