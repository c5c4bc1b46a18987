"""FMU call-sequence fuzzing: seeded random sequences of FMI 2 and FMI 3 calls — legal
and illegal order, random value references, values including NaN, +-inf and huge numbers, random
step sizes — through fmpy's low-level API. Every call must return a status; a refused call must
return the error status and log why; the process must survive. Seeded and bounded; set
QUADSMC_FUZZ_SEQUENCES for a longer run."""

import os
import random
from ctypes import byref, c_bool, c_double, c_int, c_int32, c_int64, c_size_t, c_uint32, c_void_p, create_string_buffer

import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402,E501
from fmpy.fmi3 import FMU3Slave  # noqa: E402

import quadsmc as q  # noqa: E402

SEQUENCES = int(os.environ.get("QUADSMC_FUZZ_SEQUENCES", "120"))
CALLS_PER_SEQUENCE = 25
VALUES = [0.0, 1.0, -1.0, 1e-4, 1e-3, 0.5, 3.0, 1e300, -1e300, float("nan"), float("inf"), float("-inf"), 5e-324, 1e9]
STEPS = [1e-3, 1e-4, 2e-3, 0.0, -1e-3, float("nan"), float("inf"), 1.5e-4, 1e12, 0.01]
KEEP = []
class Tally:
    """What one fuzz test's calls did: statuses per operation. A fuzz run that never got a call
    accepted, never had one refused, or never reached the operations named in check() explored
    nothing; it fails instead of passing quietly."""

    def __init__(self):
        self.calls, self.ok, self.errors = 0, set(), 0

    def record(self, op, status):
        self.calls += 1
        if status == 0:
            self.ok.add(op)
        elif status == 3:
            self.errors += 1

    def check(self, *must_succeed):
        assert self.calls == SEQUENCES * CALLS_PER_SEQUENCE
        assert self.errors > 0 and self.ok, (self.errors, self.ok)
        missing = [op for op in must_succeed if op not in self.ok]
        assert not missing, f"never accepted: {missing}"


def fmi2_session(name, tmp_path, seed):
    path = str(q.fmu.path(name, 2))
    md = read_model_description(path)
    d = extract(path, str(tmp_path / f"{name}{seed}"))
    logs = []

    def log(env, instance, status, category, message):
        logs.append(message.decode())

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(log)
    from fmpy import calloc, free

    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    KEEP.append((cb, log))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fz")
    fmu.instantiate(callbacks=cb)
    return fmu, md, logs


@pytest.mark.parametrize("name", ["closed_loop", "controller", "plant"])
def test_fmi2_random_call_sequences(name, tmp_path):
    rng = random.Random(1234 + len(name))
    fmu, md, logs = fmi2_session(name, tmp_path, 0)
    dll, c = fmu.dll, fmu.component
    n_vars = len(md.modelVariables)
    reals = [v.valueReference for v in md.modelVariables if v.type == "Real"]
    ints = [v.valueReference for v in md.modelVariables if v.type in ("Integer", "Enumeration")]
    bools = [v.valueReference for v in md.modelVariables if v.type == "Boolean"]
    t = [0.0]
    states = []

    def vr(pool):
        return rng.choice(pool) if pool and rng.random() < 0.85 else rng.choice([n_vars, n_vars + 7, 2**31, 2**32 - 1])

    ops = {
        "setup": lambda: dll.fmi2SetupExperiment(c, 0, c_double(0.0), c_double(rng.choice([0.0, 0.0, 1.0, float("nan")])), 0, c_double(0.0)),
        "enter": lambda: dll.fmi2EnterInitializationMode(c),
        "exit": lambda: dll.fmi2ExitInitializationMode(c),
        "legal_step": lambda: dll.fmi2DoStep(c, c_double(t[0]), c_double(1e-3), 1),
        "step": lambda: dll.fmi2DoStep(c, c_double(rng.choice([t[0], t[0], t[0] + 1.0, float("nan")])),
                                       c_double(rng.choice(STEPS)), 1),
        "set_real": lambda: dll.fmi2SetReal(c, (c_uint32 * 1)(vr(reals)), 1, (c_double * 1)(rng.choice(VALUES))),
        "get_real": lambda: dll.fmi2GetReal(c, (c_uint32 * 1)(vr(reals)), 1, (c_double * 1)()),
        "set_int": lambda: dll.fmi2SetInteger(c, (c_uint32 * 1)(vr(ints)), 1, (c_int * 1)(rng.choice([0, 1, 2, 3, 4, -1, 2**31 - 1]))),
        "get_int": lambda: dll.fmi2GetInteger(c, (c_uint32 * 1)(vr(ints)), 1, (c_int * 1)()),
        "set_bool": lambda: dll.fmi2SetBoolean(c, (c_uint32 * 1)(vr(bools)), 1, (c_int * 1)(rng.choice([0, 1, 7]))),
        "get_bool": lambda: dll.fmi2GetBoolean(c, (c_uint32 * 1)(vr(bools)), 1, (c_int * 1)()),
        "terminate": lambda: dll.fmi2Terminate(c),
        "reset": lambda: dll.fmi2Reset(c),
        "get_state": lambda: get_state(),
        "set_state": lambda: dll.fmi2SetFMUstate(c, rng.choice(states)) if states else dll.fmi2SetFMUstate(c, None),
        "serialize": lambda: serialize(),
        "deserialize_garbage": lambda: dll.fmi2DeSerializeFMUstate(c, create_string_buffer(bytes(range(32)), 32), 32,
                                                                   byref(c_void_p())),
    }

    def get_state():
        s = c_void_p()
        st = dll.fmi2GetFMUstate(c, byref(s))
        if st == 0:
            states.append(s)
        return st

    def serialize():
        if not states:
            return dll.fmi2SerializedFMUstateSize(c, None, None)
        size = c_size_t()
        st = dll.fmi2SerializedFMUstateSize(c, states[-1], byref(size))
        if st != 0:
            return st
        buf = create_string_buffer(size.value)
        st = dll.fmi2SerializeFMUstate(c, states[-1], buf, size.value)
        if st != 0:
            return st
        out = c_void_p()
        st = dll.fmi2DeSerializeFMUstate(c, buf, size.value, byref(out))
        if st == 0:
            states.append(out)
        return st

    names = [n for n in ops if n != "legal_step"]
    tally = Tally()
    for seq in range(SEQUENCES):
        dll.fmi2Reset(c)
        t[0] = 0.0
        # every other sequence starts from the legal way into step mode, so that the random calls
        # also explore a running FMU (random orders alone rarely get there in 25 calls); the random
        # calls never pick the legal step, so "step" below must still be reached by them
        prefix = ["setup", "enter", "exit", "legal_step"] if seq % 2 else []
        for call in range(CALLS_PER_SEQUENCE):
            op = prefix[call] if call < len(prefix) else rng.choice(names)
            before = len(logs)
            st = ops[op]()
            tally.record(op, st)
            assert st in (0, 1, 2, 3), (op, st)  # never fatal, always a status
            if st == 3:
                assert len(logs) > before and logs[-1], f"{op} returned fmi2Error without a log message"
            if op in ("step", "legal_step") and st == 0:
                real_time = (c_double * 1)()
                dll.fmi2GetRealStatus(c, 2, real_time)
                t[0] = real_time[0]
    for s in states:
        dll.fmi2FreeFMUstate(c, byref(s))
    fmu.freeInstance()
    tally.check("enter", "exit", "step", "get_real", "set_real", "get_state", "set_state", "serialize")


@pytest.mark.parametrize("name", ["closed_loop", "controller", "plant"])
def test_fmi3_random_call_sequences(name, tmp_path):
    rng = random.Random(99)
    path = str(q.fmu.path(name, 3))
    md = read_model_description(path)
    d = extract(path, str(tmp_path / "f3"))
    logs = []
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fz3")
    log = lambda env, status, cat, msg: logs.append(msg.decode())  # noqa: E731
    KEEP.append(log)
    fmu.instantiate(logMessage=log)
    dll, c = fmu.dll, fmu.component
    n_vars = len(md.modelVariables)
    floats = [v.valueReference for v in md.modelVariables if v.type == "Float64"]
    enums = [v.valueReference for v in md.modelVariables if v.type == "Enumeration"]
    t = [0.0]

    def vr(pool):
        return rng.choice(pool) if rng.random() < 0.85 else rng.choice([n_vars + 3, 2**32 - 1])

    def do_step():
        flags = [c_bool(), c_bool(), c_bool()]
        last = c_double()
        st = dll.fmi3DoStep(c, c_double(rng.choice([t[0], t[0], float("nan")])), c_double(rng.choice(STEPS)), c_bool(True),
                            byref(flags[0]), byref(flags[1]), byref(flags[2]), byref(last))
        if st == 0:
            t[0] = last.value
        return st

    def legal_step():
        flags = [c_bool(), c_bool(), c_bool()]
        last = c_double()
        st = dll.fmi3DoStep(c, c_double(t[0]), c_double(1e-3), c_bool(True), byref(flags[0]), byref(flags[1]),
                            byref(flags[2]), byref(last))
        if st == 0:
            t[0] = last.value
        return st

    ops = [
        lambda: dll.fmi3EnterInitializationMode(c, c_bool(False), c_double(0), c_double(rng.choice([0.0, 2.0])), c_bool(False), c_double(0)),
        lambda: dll.fmi3ExitInitializationMode(c),
        do_step,
        lambda: dll.fmi3SetFloat64(c, (c_uint32 * 1)(vr(floats)), 1, (c_double * 1)(rng.choice(VALUES)), 1),
        lambda: dll.fmi3GetFloat64(c, (c_uint32 * 1)(vr(floats)), 1, (c_double * 1)(), rng.choice([1, 1, 2])),
        lambda: dll.fmi3SetInt64(c, (c_uint32 * 1)(vr(enums)), 1, (c_int64 * 1)(rng.choice([0, 1, 3, 4, -1])), 1),
        lambda: dll.fmi3GetInt32(c, (c_uint32 * 1)(vr(enums)), 1, (c_int32 * 1)(), 1),
        lambda: dll.fmi3EnterEventMode(c),
        lambda: dll.fmi3Terminate(c),
        lambda: dll.fmi3Reset(c),
        lambda: dll.fmi3GetClock(c, (c_uint32 * 1)(0), 1, (c_bool * 1)()),
    ]
    tally = Tally()
    for seq in range(SEQUENCES):
        dll.fmi3Reset(c)
        t[0] = 0.0
        # half the sequences start running, with one legal step (see the FMI 2 test): how many
        # random calls reach a stepping FMU must not depend on the luck of the draws
        prefix = [0, 1, "step"] if seq % 2 else []
        for call in range(CALLS_PER_SEQUENCE):
            before = len(logs)
            i = prefix[call] if call < len(prefix) else rng.randrange(len(ops))
            st = legal_step() if i == "step" else ops[i]()
            i = 2 if i == "step" else i
            tally.record(i, st)
            assert st in (0, 1, 2, 3)
            if st == 3:
                assert len(logs) > before
    fmu.freeInstance()
    tally.check(0, 1, 2, 3, 4)  # entered and left initialization, stepped, set and read values


@pytest.mark.parametrize("version", [2, 3])
def test_model_exchange_random_call_sequences(version, tmp_path):
    """The plant instantiated for model exchange: random orders of the mode changes, states with
    NaN and infinities, wrong array sizes, times, inputs and co-simulation calls it must refuse."""
    from fmpy.fmi2 import FMU2Model, fmi2EventInfo
    from fmpy.fmi3 import FMU3Model

    rng = random.Random(77 + version)
    path = str(q.fmu.path("plant", version))
    md = read_model_description(path)
    d = extract(path, str(tmp_path / f"me{version}"))
    logs = []
    if version == 2:
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, cat, msg: logs.append(msg.decode()))
        from fmpy import calloc, free

        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        KEEP.append(cb)
        fmu = FMU2Model(guid=md.guid, unzipDirectory=d, modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
        fmu.instantiate(callbacks=cb)
    else:
        log = lambda env, status, cat, msg: logs.append(msg.decode())  # noqa: E731
        KEEP.append(log)
        fmu = FMU3Model(guid=md.guid, unzipDirectory=d, modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me3")
        fmu.instantiate(logMessage=log)
    dll, c, p = fmu.dll, fmu.component, f"fmi{version}"
    reals = [v.valueReference for v in md.modelVariables if v.type in ("Real", "Float64")]
    arr = lambda n, pick=lambda: rng.choice(VALUES): (c_double * max(n, 1))(*[pick() for _ in range(max(n, 1))])  # noqa: E731
    sizes = [12, 12, 12, 11, 0, 13]
    flags = lambda k: [byref(c_bool()) if version == 3 else byref(c_int()) for _ in range(k)]  # noqa: E731
    ops = {
        "init": (lambda: dll.fmi2SetupExperiment(c, 0, c_double(0.0), c_double(0.0), 0, c_double(0.0)) or
                 dll.fmi2EnterInitializationMode(c)) if version == 2 else
                (lambda: dll.fmi3EnterInitializationMode(c, c_bool(False), c_double(0), c_double(0.0), c_bool(False), c_double(0))),
        "exit": lambda: getattr(dll, f"{p}ExitInitializationMode")(c),
        "event": lambda: getattr(dll, f"{p}EnterEventMode")(c),
        "discrete": (lambda: dll.fmi2NewDiscreteStates(c, byref(fmi2EventInfo()))) if version == 2 else
                    (lambda: dll.fmi3UpdateDiscreteStates(c, *flags(5), byref(c_double()))),
        "continuous": lambda: getattr(dll, f"{p}EnterContinuousTimeMode")(c),
        "time": lambda: getattr(dll, f"{p}SetTime")(c, c_double(rng.choice([0.0, 0.5, 1.0, float("nan"), float("inf")]))),
        "set_states": lambda: getattr(dll, f"{p}SetContinuousStates")(c, arr(n := rng.choice(sizes)), n),
        "get_states": lambda: getattr(dll, f"{p}GetContinuousStates")(c, arr(n := rng.choice(sizes)), n),
        "derivatives": lambda: getattr(dll, "fmi2GetDerivatives" if version == 2 else "fmi3GetContinuousStateDerivatives")(
            c, arr(n := rng.choice(sizes)), n),
        "nominals": lambda: getattr(dll, f"{p}GetNominalsOfContinuousStates")(c, arr(n := rng.choice(sizes)), n),
        "indicators": lambda: getattr(dll, f"{p}GetEventIndicators")(c, arr(1), rng.choice([0, 0, 1])),
        "completed": lambda: getattr(dll, f"{p}CompletedIntegratorStep")(c, 1, *flags(2)),
        "set_input": lambda: getattr(dll, "fmi2SetReal" if version == 2 else "fmi3SetFloat64")(
            c, (c_uint32 * 1)(rng.choice(reals)), 1, arr(1), *([] if version == 2 else [1])),
        "get_real": lambda: getattr(dll, "fmi2GetReal" if version == 2 else "fmi3GetFloat64")(
            c, (c_uint32 * 1)(rng.choice(reals)), 1, arr(1), *([] if version == 2 else [1])),
        # the model-exchange wrappers declare no argument types for doStep: pass the instance as a pointer
        "do_step": (lambda: dll.fmi2DoStep(c_void_p(c), c_double(0.0), c_double(1e-3), 1)) if version == 2 else
                   (lambda: dll.fmi3DoStep(c_void_p(c), c_double(0.0), c_double(1e-3), c_bool(True), *flags(3), byref(c_double()))),
        "terminate": lambda: getattr(dll, f"{p}Terminate")(c),
    }
    names = list(ops)
    tally = Tally()
    for seq in range(SEQUENCES):
        getattr(dll, f"{p}Reset")(c)
        prefix = ["init", "exit", "continuous"] if seq % 2 else []  # half start in continuous-time mode
        for call in range(CALLS_PER_SEQUENCE):
            op = prefix[call] if call < len(prefix) else rng.choice(names)
            before = len(logs)
            st = ops[op]()
            tally.record(op, st)
            assert st in (0, 1, 2, 3), (op, st)
            if st == 3:
                assert len(logs) > before and logs[-1], f"{op} returned an error without a log message"
    fmu.freeInstance()
    assert "do_step" not in tally.ok  # a model-exchange instance never steps itself
    tally.check("init", "exit", "continuous", "get_states", "derivatives", "get_real", "set_input")
