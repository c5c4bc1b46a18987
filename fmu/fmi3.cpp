// FMI 3.0 co-simulation front end over the same generic Instance<> as fmi2.cpp. Every FMI 3
// function is exported; what this FMU does not provide (model exchange, scheduled execution,
// clocks, derivatives) returns fmi3Error with a log message.
#include "fmi3Functions.h"

#include QUADSMC_FMU_MODEL_HEADER

#include "instance.hpp"

#include <string>

using namespace quadsmc::fmu;
using Model = QUADSMC_FMU_MODEL;
using Inst = Instance<Model>;

namespace {

fmi3Status to_fmi3(Status s) {
  switch (s) {
    case Status::ok: return fmi3OK;
    case Status::warning: return fmi3Warning;
    case Status::discard: return fmi3Discard;
    case Status::error: return fmi3Error;
  }
  return fmi3Error;
}

struct Fmi3Env {
  fmi3InstanceEnvironment env;
  fmi3LogMessageCallback log;
};

void emit3(void* env, const char*, Status st, const char* category, const char* message) {
  auto* e = static_cast<Fmi3Env*>(env);
  if (e && e->log) e->log(e->env, to_fmi3(st), category, message);
}

struct Component {
  Fmi3Env env;
  Inst inst;
  Component(const char* name, fmi3InstanceEnvironment ie, fmi3LogMessageCallback log, bool logging)
      : env{ie, log}, inst(name, Logger{emit3, nullptr}, logging) {
    inst.logger.env = &env;
  }
};

Component* get(fmi3Instance c) { return static_cast<Component*>(c); }

const std::string& token() {
  static const std::string t = table_token(Model::identifier, Model::variables());
  return t;
}

template <class F> fmi3Status guarded(fmi3Instance c, F&& f) {
  if (!c) return fmi3Error;
  return to_fmi3(f(get(c)->inst));
}

fmi3Status unsupported(fmi3Instance c, const char* function) {
  return guarded(c, [&](Inst& i) { return i.fail("%s: not provided by this co-simulation FMU", function); });
}

/// Variables of FMI type `want` only (FMI 3 keeps Int32 and enumerations (Int64) apart).
bool all_of_type(Inst& i, const fmi3ValueReference vr[], size_t n, Type want, const char* function) {
  for (size_t k = 0; k < n; ++k) {
    const Variable* v = i.variable(vr[k], function);
    if (!v) return false;
    if (v->type != want) {
      i.log(Status::error, "logStatusError", "%s: variable '%s' (value reference %u) has another type", function, v->name.c_str(), v->vr);
      return false;
    }
  }
  return true;
}

bool counts_match(Inst& i, size_t nvr, size_t nvalues, const char* function) {
  if (nvr == nvalues) return true;
  i.log(Status::error, "logStatusError", "%s: %u value references but %u values (all variables here are scalars)", function,
        static_cast<unsigned>(nvr), static_cast<unsigned>(nvalues));
  return false;
}

template <class Wide, class Narrow>
fmi3Status get_int(fmi3Instance c, const fmi3ValueReference vr[], size_t n, Narrow values[], size_t nv, Type want, const char* fn) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !values)) return i.fail("%s: null array", fn);
    if (!counts_match(i, n, nv, fn) || !all_of_type(i, vr, n, want, fn)) return Status::error;
    for (size_t k = 0; k < n; ++k) {
      long long v = 0;
      const Status s = i.get_integer(&vr[k], 1, &v);
      if (s != Status::ok) return s;
      values[k] = static_cast<Narrow>(v);
    }
    return Status::ok;
  });
}

template <class Narrow>
fmi3Status set_int(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const Narrow values[], size_t nv, Type want, const char* fn) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !values)) return i.fail("%s: null array", fn);
    if (!counts_match(i, n, nv, fn) || !all_of_type(i, vr, n, want, fn)) return Status::error;
    for (size_t k = 0; k < n; ++k) {
      const long long v = static_cast<long long>(values[k]);
      const Status s = i.set_integer(&vr[k], 1, &v);
      if (s != Status::ok) return s;
    }
    return Status::ok;
  });
}

fmi3Status no_variables(fmi3Instance c, size_t n, const char* fn) {
  return guarded(c, [&](Inst& i) { return n ? i.fail("%s: this FMU has no variables of that type", fn) : Status::ok; });
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t, const fmi3String[]) {
  if (!c) return fmi3Error;
  get(c)->inst.logging = loggingOn;
  return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken, fmi3String, fmi3Boolean,
                                          fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
  const auto refuse = [&](const char* why) -> fmi3Instance {
    if (log) log(env, fmi3Error, "logStatusError", why);
    return nullptr;
  };
  if (!Model::model_exchange) return refuse("fmi3InstantiateModelExchange: this FMU supports co-simulation only");
  if (!instanceName || !instanceName[0]) return refuse("fmi3InstantiateModelExchange: the instance name must not be empty");
  if (!instantiationToken || token() != instantiationToken)
    return refuse("fmi3InstantiateModelExchange: the instantiation token does not match this FMU's modelDescription.xml");
  try {
    auto* component = new Component(instanceName, env, log, loggingOn);
    component->inst.model_exchange = true;
    return component;
  } catch (const std::bad_alloc&) {
    return refuse("fmi3InstantiateModelExchange: out of memory");
  }
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken, fmi3String, fmi3Boolean,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean, const fmi3ValueReference[],
                                         size_t, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback) {
  const auto refuse = [&](const char* why) -> fmi3Instance {
    if (log) log(env, fmi3Error, "logStatusError", why);
    return nullptr;
  };
  if (!instanceName || !instanceName[0]) return refuse("fmi3InstantiateCoSimulation: the instance name must not be empty");
  if (!instantiationToken || token() != instantiationToken)
    return refuse("fmi3InstantiateCoSimulation: the instantiation token does not match this FMU's modelDescription.xml");
  if (eventModeUsed) return refuse("fmi3InstantiateCoSimulation: event mode is not supported");
  try {
    return new Component(instanceName, env, log, loggingOn);
  } catch (const std::bad_alloc&) {
    return refuse("fmi3InstantiateCoSimulation: out of memory");
  }
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log, fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
  if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only");
  return nullptr;
}

void fmi3FreeInstance(fmi3Instance c) { delete get(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean, fmi3Float64, fmi3Float64 startTime, fmi3Boolean, fmi3Float64) {
  return guarded(c, [&](Inst& i) {
    const Status s = i.setup(startTime);
    return s == Status::ok ? i.enter_initialization() : s;
  });
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return guarded(c, [](Inst& i) { return i.exit_initialization(); }); }
fmi3Status fmi3EnterEventMode(fmi3Instance c) {
  return guarded(c, [](Inst& i) { return i.model_exchange ? i.enter_event_mode() : i.fail("EnterEventMode: event mode is not supported in co-simulation"); });
}
fmi3Status fmi3Terminate(fmi3Instance c) { return guarded(c, [](Inst& i) { return i.terminate(); }); }
fmi3Status fmi3Reset(fmi3Instance c) { return guarded(c, [](Inst& i) { return i.reset(); }); }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 values[], size_t nv) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !values)) return i.fail("fmi3GetFloat64: null array");
    if (!counts_match(i, n, nv, "fmi3GetFloat64")) return Status::error;
    const std::size_t time_vr = Model::variables().size();  // the independent variable (describe.cpp)
    for (size_t k = 0; k < n; ++k) {
      if (vr[k] == time_vr) {
        values[k] = i.s.time;
        continue;
      }
      const Status s = i.get_real(&vr[k], 1, &values[k]);
      if (s != Status::ok) return s;
    }
    return Status::ok;
  });
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 values[], size_t nv) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !values)) return i.fail("fmi3SetFloat64: null array");
    return counts_match(i, n, nv, "fmi3SetFloat64") ? i.set_real(vr, n, values) : Status::error;
  });
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 values[], size_t nv) {
  return get_int<long long>(c, vr, n, values, nv, Type::integer, "fmi3GetInt32");
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 values[], size_t nv) {
  return set_int(c, vr, n, values, nv, Type::integer, "fmi3SetInt32");
}
fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int64 values[], size_t nv) {
  return get_int<long long>(c, vr, n, values, nv, Type::enumeration, "fmi3GetInt64");
}
fmi3Status fmi3SetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int64 values[], size_t nv) {
  return set_int(c, vr, n, values, nv, Type::enumeration, "fmi3SetInt64");
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Boolean values[], size_t nv) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !values)) return i.fail("fmi3GetBoolean: null array");
    return counts_match(i, n, nv, "fmi3GetBoolean") ? i.get_boolean(vr, n, values) : Status::error;
  });
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Boolean values[], size_t nv) {
  return guarded(c, [&](Inst& i) {
    if (n && (!vr || !values)) return i.fail("fmi3SetBoolean: null array");
    return counts_match(i, n, nv, "fmi3SetBoolean") ? i.set_boolean(vr, n, values) : Status::error;
  });
}

fmi3Status fmi3GetFloat32(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3Float32[], size_t) { return no_variables(c, n, "fmi3GetFloat32"); }
fmi3Status fmi3GetInt8(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3Int8[], size_t) { return no_variables(c, n, "fmi3GetInt8"); }
fmi3Status fmi3GetUInt8(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3UInt8[], size_t) { return no_variables(c, n, "fmi3GetUInt8"); }
fmi3Status fmi3GetInt16(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3Int16[], size_t) { return no_variables(c, n, "fmi3GetInt16"); }
fmi3Status fmi3GetUInt16(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3UInt16[], size_t) { return no_variables(c, n, "fmi3GetUInt16"); }
fmi3Status fmi3GetUInt32(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3UInt32[], size_t) { return no_variables(c, n, "fmi3GetUInt32"); }
fmi3Status fmi3GetUInt64(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3UInt64[], size_t) { return no_variables(c, n, "fmi3GetUInt64"); }
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3String[], size_t) { return no_variables(c, n, "fmi3GetString"); }
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, size_t[], fmi3Binary[], size_t) { return no_variables(c, n, "fmi3GetBinary"); }
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3Clock[]) { return no_variables(c, n, "fmi3GetClock"); }
fmi3Status fmi3SetFloat32(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3Float32[], size_t) { return no_variables(c, n, "fmi3SetFloat32"); }
fmi3Status fmi3SetInt8(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3Int8[], size_t) { return no_variables(c, n, "fmi3SetInt8"); }
fmi3Status fmi3SetUInt8(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3UInt8[], size_t) { return no_variables(c, n, "fmi3SetUInt8"); }
fmi3Status fmi3SetInt16(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3Int16[], size_t) { return no_variables(c, n, "fmi3SetInt16"); }
fmi3Status fmi3SetUInt16(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3UInt16[], size_t) { return no_variables(c, n, "fmi3SetUInt16"); }
fmi3Status fmi3SetUInt32(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3UInt32[], size_t) { return no_variables(c, n, "fmi3SetUInt32"); }
fmi3Status fmi3SetUInt64(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3UInt64[], size_t) { return no_variables(c, n, "fmi3SetUInt64"); }
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3String[], size_t) { return no_variables(c, n, "fmi3SetString"); }
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, const size_t[], const fmi3Binary[], size_t) { return no_variables(c, n, "fmi3SetBinary"); }
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3Clock[]) { return no_variables(c, n, "fmi3SetClock"); }

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t*) {
  return unsupported(c, "fmi3GetNumberOfVariableDependencies");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[], fmi3DependencyKind[],
                                       size_t) {
  return unsupported(c, "fmi3GetVariableDependencies");
}

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState* state) {
  return guarded(c, [&](Inst& i) {
    if (!state) return i.fail("fmi3GetFMUState: null pointer");
    if (*state) *static_cast<Inst::Snapshot*>(*state) = i.s;
    else *state = new Inst::Snapshot(i.s);
    return Status::ok;
  });
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
  return guarded(c, [&](Inst& i) {
    if (!state) return i.fail("fmi3SetFMUState: null state");
    i.s = *static_cast<Inst::Snapshot*>(state);
    return Status::ok;
  });
}
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState* state) {
  return guarded(c, [&](Inst&) {
    if (state) {
      delete static_cast<Inst::Snapshot*>(*state);
      *state = nullptr;
    }
    return Status::ok;
  });
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState, size_t* size) {
  return guarded(c, [&](Inst& i) {
    if (!size) return i.fail("fmi3SerializedFMUStateSize: null pointer");
    *size = i.serialized_size();
    return Status::ok;
  });
}
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size) {
  return guarded(c, [&](Inst& i) {
    if (!state || !bytes) return i.fail("fmi3SerializeFMUState: null state or buffer");
    if (size < i.serialized_size()) return i.fail("fmi3SerializeFMUState: the buffer is too small");
    i.serialize(*static_cast<Inst::Snapshot*>(state), bytes);
    return Status::ok;
  });
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState* state) {
  return guarded(c, [&](Inst& i) {
    if (!bytes || !state) return i.fail("fmi3DeserializeFMUState: null buffer or state");
    auto* snap = new Inst::Snapshot();
    if (!i.deserialize(bytes, size, *snap)) {
      delete snap;
      return Status::error;
    }
    *state = snap;
    return Status::ok;
  });
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t,
                                        const fmi3Float64[], size_t, fmi3Float64[], size_t) {
  return unsupported(c, "fmi3GetDirectionalDerivative");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t,
                                    const fmi3Float64[], size_t, fmi3Float64[], size_t) {
  return unsupported(c, "fmi3GetAdjointDerivative");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3EnterConfigurationMode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[], fmi3IntervalQualifier[]) {
  return unsupported(c, "fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[], fmi3IntervalQualifier[]) {
  return unsupported(c, "fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[]) { return unsupported(c, "fmi3GetShiftDecimal"); }
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[]) {
  return unsupported(c, "fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) {
  return unsupported(c, "fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) {
  return unsupported(c, "fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) { return unsupported(c, "fmi3SetShiftDecimal"); }
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) {
  return unsupported(c, "fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return unsupported(c, "fmi3EvaluateDiscreteStates"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean* needUpdate, fmi3Boolean* terminate, fmi3Boolean* nominalsChanged,
                                    fmi3Boolean* valuesChanged, fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime) {
  return guarded(c, [&](Inst& i) {
    if (!i.model_exchange) return i.fail("UpdateDiscreteStates: not available in co-simulation (no event mode)");
    if (!needUpdate || !terminate || !nominalsChanged || !valuesChanged || !nextEventTimeDefined || !nextEventTime)
      return i.fail("UpdateDiscreteStates: null pointer");
    const Status s = i.update_discrete_states();  // no events: nothing changes, no time event
    if (s == Status::ok) {
      *needUpdate = *terminate = *nominalsChanged = *valuesChanged = *nextEventTimeDefined = fmi3False;
      *nextEventTime = 0.0;
    }
    return s;
  });
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return guarded(c, [](Inst& i) { return i.enter_continuous_time(); }); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean, fmi3Boolean* enterEventMode, fmi3Boolean* terminate) {
  return guarded(c, [&](Inst& i) {
    if (!enterEventMode || !terminate) return i.fail("CompletedIntegratorStep: null pointer");
    const Status s = i.completed_integrator_step();
    if (s == Status::ok) *enterEventMode = *terminate = fmi3False;
    return s;
  });
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { return guarded(c, [&](Inst& i) { return i.set_time(t); }); }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !x ? i.fail("SetContinuousStates: null array") : i.set_states(x, n); });
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !dx ? i.fail("GetContinuousStateDerivatives: null array") : i.get_derivatives(dx, n); });
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64[], size_t n) { return guarded(c, [&](Inst& i) { return i.get_event_indicators(n); }); }
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !x ? i.fail("GetContinuousStates: null array") : i.get_states(x, n); });
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
  return guarded(c, [&](Inst& i) { return n && !x ? i.fail("GetNominalsOfContinuousStates: null array") : i.get_nominals(x, n); });
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t* n) {
  return guarded(c, [&](Inst& i) {
    if (!n) return i.fail("GetNumberOfEventIndicators: null pointer");
    *n = 0;
    return Status::ok;
  });
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t* n) {
  return guarded(c, [&](Inst& i) {
    if (!n) return i.fail("GetNumberOfContinuousStates: null pointer");
    *n = i.model_exchange ? Inst::states() : 0;
    return Status::ok;
  });
}
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return unsupported(c, "fmi3EnterStepMode"); }
fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Int32[], fmi3Float64[], size_t) {
  return unsupported(c, "fmi3GetOutputDerivatives");
}
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean, fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation,
                      fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
  return guarded(c, [&](Inst& i) {
    const Status s = i.do_step(t, h);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (terminateSimulation) *terminateSimulation = s == Status::discard ? fmi3True : fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = i.s.time;
    return s;
  });
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference, fmi3Float64) { return unsupported(c, "fmi3ActivateModelPartition"); }

}  // extern "C"
