"""The co-simulation FMUs, driven by fmpy: conformance, agreement with quadsmc.simulate, a
plant + controller master loop, FMI 3 vs FMI 2, the FMI rules, and FMU state.

(One file over 500 lines on purpose: the tests share the exported FMUs and their fmpy helpers, and
the cross-version agreement tests belong to neither FMI version's half.)"""

import shutil
import subprocess
import zipfile
from ctypes import c_double, c_int, c_uint32

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,  # noqa: E402
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.fmi3 import FMU3Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

import quadsmc as q  # noqa: E402

ALL = [(name, version) for version in (2, 3) for name in ("closed_loop", "controller", "plant")]
STATE = ["x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "r1", "r2", "r3"]


@pytest.mark.parametrize("name,version", ALL)
def test_fmu_validates_and_has_the_standard_layout(name, version):
    path = q.fmu.path(name, fmi_version=version)
    assert validate_fmu(str(path)) == []
    ident = f"quadsmc_{name}"
    platform = "linux64" if version == 2 else "x86_64-linux"
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    assert "modelDescription.xml" in names and f"binaries/{platform}/{ident}.so" in names
    md = read_model_description(str(path))
    assert md.fmiVersion == f"{version}.0" and md.coSimulation.modelIdentifier == ident
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    for v in md.modelVariables:
        assert v.description, v.name
        if v.causality in ("parameter", "input"):
            assert v.start is not None, v.name


@pytest.mark.parametrize("name,version", ALL)
def test_only_fmi_functions_are_exported(name, version, tmp_path):
    nm = shutil.which("nm")
    if nm is None:
        pytest.skip("nm is not installed")
    d = extract(str(q.fmu.path(name, fmi_version=version)), str(tmp_path))
    platform = "linux64" if version == 2 else "x86_64-linux"
    out = subprocess.run([nm, "-D", "--defined-only", f"{d}/binaries/{platform}/quadsmc_{name}.so"],
                         capture_output=True, text=True, check=True).stdout
    symbols = [line.split()[-1] for line in out.splitlines() if line.split()[1] in ("T", "W")]
    assert symbols and all(s.startswith(f"fmi{version}") for s in symbols), symbols


def test_closed_loop_fmu_matches_simulate_on_every_output():
    # the FMU is the scalar engine; simulate()'s default AVX2 path rounds differently, and the
    # terminal laws' |s|^rho2 near s = 0 turns that into up to 5e-8 in U (docs/design.md#batch-agreement)
    ref = q.simulate(q.Scenario.paper(), q.default_controller("gftsmc"), log_every=10, engine="scalar")
    outputs = STATE + ["U1", "U2", "U3", "U4", "omega1", "omega2", "omega3", "omega4", "ex", "ey", "ez", "epsi",
                       "s_position[0]", "s_position[1]", "s_position[2]", "s_attitude[0]", "s_attitude[1]", "s_attitude[2]"]
    r = simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=10.0, output_interval=1e-3, output=outputs)
    assert len(r) == len(ref.t)
    np.testing.assert_allclose(r["time"], ref.t, atol=1e-12)
    cols = {**{n: ref.state[:, i] for i, n in enumerate(STATE)},
            **{f"U{i + 1}": ref.U[:, i] for i in range(4)}, **{f"omega{i + 1}": ref.omega[:, i] for i in range(4)},
            **{n: ref.error[:, i] for i, n in enumerate(["ex", "ey", "ez", "epsi"])},
            **{f"s_position[{i}]": ref.s_position[:, i] for i in range(3)},
            **{f"s_attitude[{i}]": ref.s_attitude[:, i] for i in range(3)}}
    for name, expected in cols.items():
        np.testing.assert_allclose(r[name], expected, rtol=0, atol=1e-9, err_msg=name)


def test_fmi3_closed_loop_gives_the_fmi2_result():
    outs = ["x", "y", "z", "psi", "U1", "U2", "ex", "ey"]
    a = simulate_fmu(str(q.fmu.path("closed_loop", 2)), stop_time=6.0, output_interval=1e-3, output=outs)
    b = simulate_fmu(str(q.fmu.path("closed_loop", 3)), stop_time=6.0, output_interval=1e-3, output=outs)
    for n in outs:
        np.testing.assert_allclose(a[n], b[n], rtol=0, atol=1e-12, err_msg=n)


def test_changing_a_gain_before_initialization_changes_the_run_as_in_python():
    start = {"controller": 2, "position.smc.k[0]": 9.0, "position.smc.c[1]": 1.5, "plant": 1}
    r = simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=6.0, output_interval=1e-3, start_values=start,
                     output=["x", "y", "ex", "ey"])
    ctl = q.default_controller("smc")
    law = ctl.position
    ctl = ctl.replace(position=law.replace(k=[9.0, law.k[1], law.k[2]], c=[law.c[0], 1.5, law.c[2]]))
    ref = q.simulate(q.Scenario.paper().replace(plant="rigid_body", duration=6.0), ctl, log_every=10, engine="scalar")
    np.testing.assert_allclose(r["ex"], ref.error[:, 0], atol=1e-9)
    np.testing.assert_allclose(r["ey"], ref.error[:, 1], atol=1e-9)
    default = simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=6.0, output_interval=1e-3,
                           start_values={"controller": 2, "plant": 1}, output=["ex"])
    assert np.max(np.abs(default["ex"] - r["ex"])) > 1e-3  # the gain really changed the behaviour


KEEP_ALIVE = []  # ctypes callbacks must outlive every FMU that may still call them


class Logged:
    """FMI 2 callbacks whose logger records (status, message). The FMUs pass a complete message
    (no printf arguments), so the logger is called directly, without fmpy's variadic proxy
    (which holds one global Python callback for the whole process)."""

    def __init__(self):
        KEEP_ALIVE.append(self)
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, message.decode()))

        self.cb = fmi2CallbackFunctions()
        self.cb.logger = fmi2CallbackLoggerTYPE(log)
        from fmpy import calloc, free

        self.cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)


def open_fmu2(name, tmp_path, instance="a"):
    path = str(q.fmu.path(name))
    md = read_model_description(path)
    d = extract(path, str(tmp_path / instance))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance)
    logs = Logged()
    fmu.instantiate(callbacks=logs.cb)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vr, logs


def start(fmu, t0=0.0):
    fmu.setupExperiment(startTime=t0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


class CoSimulation:
    """The plant and controller FMUs (FMI 2) connected by a master of a given call order. The
    controller FMU is sampled: its outputs change only in doStep (docs/design.md#fmu-semantics)."""

    def __init__(self, tmp_path, tag, h=1e-3, scenario=None, integers=None):
        self.plant, self.pv, _ = open_fmu2("plant", tmp_path, f"plant{tag}")
        self.ctl, self.cv, _ = open_fmu2("controller", tmp_path, f"ctl{tag}")
        self.h = h
        self.ctl.setReal([self.cv["dt"]], [h])
        for name, value in (integers or {}).items():  # controller parameters, e.g. {"controller_index": 2}
            self.ctl.setInteger([self.cv[name]], [value])
        self.scenario = scenario or q.Scenario.paper()
        pv, cv = self.pv, self.cv
        self.sv = [pv[n] for n in STATE]
        self.er = [pv[f"euler_rate[{i}]"] for i in range(3)]
        self.cin = [cv[f"state.{n}"] for n in STATE]
        self.ref_in = [cv[f"ref.position[{i}]"] for i in range(3)] + [cv[f"ref.velocity[{i}]"] for i in range(3)] + \
            [cv[f"ref.acceleration[{i}]"] for i in range(3)] + [cv["ref.yaw"], cv["ref.yaw_rate"], cv["ref.yaw_acceleration"]]
        self.U_out = [cv[f"U{i}"] for i in range(1, 5)]
        self.U_in = [pv[f"U{i}"] for i in range(1, 5)]
        self.d_in = [pv[f"disturbance.{n}"] for n in ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")]
        # the controller's inputs get their values at t0 before its initialization ends, as
        # importers do with connected inputs: its initial outputs are then the update at t0
        start(self.plant)
        self.controller_inputs(self.measured(), 0.0)
        start(self.ctl)

    def measured(self):
        x = np.array(self.plant.getReal(self.sv))
        x[9:12] = self.plant.getReal(self.er)
        return x

    def controller_inputs(self, x, t):
        r = self.scenario.reference.evaluate(t)
        self.ctl.setReal(self.cin, list(x))
        self.ctl.setReal(self.ref_in, list(r["position"]) + list(r["velocity"]) + list(r["acceleration"])
                         + [r["yaw"], r["yaw_rate"], r["yaw_acceleration"]])

    def run(self, order, duration):
        """States at every communication point. Orders: 'gauss_seidel' (controller stepped, then
        the plant with its fresh command), 'jacobi' (outputs read, then inputs set, then both
        stepped), 'jacobi_inputs_first' (the controller's inputs for t set before its outputs are
        read, as PyFMI's Master does), 'delayed_gauss_seidel' (Gauss-Seidel with the command
        applied one communication step later)."""
        h, n = self.h, int(round(duration / self.h))
        held = list(self.ctl.getReal(self.U_out))  # before the first doStep: the initial update
        states = []
        for k in range(n + 1):
            t = k * h
            x = self.measured()
            states.append(x)
            if k == n:
                break
            if order == "gauss_seidel":
                self.controller_inputs(x, t)
                self.ctl.doStep(t, h)
                U = self.ctl.getReal(self.U_out)
            elif order == "jacobi":
                U = self.ctl.getReal(self.U_out)
                self.controller_inputs(x, t)
            elif order == "jacobi_inputs_first":
                self.controller_inputs(x, t)
                U = self.ctl.getReal(self.U_out)
            elif order == "delayed_gauss_seidel":
                self.controller_inputs(x, t)
                self.ctl.doStep(t, h)
                U, held = held, list(self.ctl.getReal(self.U_out))
            self.plant.setReal(self.U_in, list(U))
            self.plant.setReal(self.d_in, list(self.scenario.disturbance.evaluate(t)))
            self.plant.doStep(t, h)
            if order.startswith("jacobi"):
                self.ctl.doStep(t, h)
        for f in (self.plant, self.ctl):
            f.terminate()
            f.freeInstance()
        return np.array(states)


def test_gauss_seidel_master_reproduces_the_closed_loop(tmp_path):
    """Controller stepped first, then the plant with the command it just published: the
    closed loop with control_every = 10 (h = 1 ms, plant dt = 1e-4 s), to round-off. Against
    control_every = 1 the difference is the command held for h instead of dt, a zero-order-hold
    error of order h: it must shrink at least in proportion to h (checked with h halved, where
    the co-simulation equals control_every = 5)."""
    scenario = q.Scenario.paper().replace(duration=6.0)
    states = CoSimulation(tmp_path, "gs", scenario=scenario).run("gauss_seidel", 6.0)
    same = q.simulate(scenario.replace(control_every=10), q.default_controller("gftsmc"), log_every=10, engine="scalar")
    np.testing.assert_allclose(states[:, :9], same.state[:, :9], atol=1e-9)
    every_step = q.simulate(scenario, q.default_controller("gftsmc"), log_every=10).state[:, :3]
    half = q.simulate(scenario.replace(control_every=5), q.default_controller("gftsmc"), log_every=10).state[:, :3]
    err_h = np.max(np.abs(states[:, :3] - every_step))
    err_half = np.max(np.abs(half - every_step))
    assert 0 < err_half and err_h / err_half >= 1.8, (err_h, err_half)


def test_gauss_seidel_with_the_pid_controller_reproduces_the_closed_loop(tmp_path):
    """The same with PID, whose integrator counts every update: one update too many or too few
    per communication step would show in its command."""
    scenario = q.Scenario.paper().replace(duration=2.0)
    states = CoSimulation(tmp_path, "gspid", scenario=scenario, integers={"controller_index": 3}).run("gauss_seidel", 2.0)
    same = q.simulate(scenario.replace(control_every=10), q.default_controller("pid"), log_every=10, engine="scalar")
    np.testing.assert_allclose(states[:, :9], same.state[:, :9], atol=1e-9)


def test_sampled_controller_makes_every_call_order_predictable(tmp_path):
    """The controller FMU's outputs change only in doStep, so (1) a master that sets the inputs
    before reading the outputs sees exactly what one that reads first sees, and (2) a Jacobi
    master is exactly Gauss-Seidel with the command applied one communication step later."""
    jacobi = CoSimulation(tmp_path, "j").run("jacobi", 2.0)
    inputs_first = CoSimulation(tmp_path, "jf").run("jacobi_inputs_first", 2.0)
    delayed = CoSimulation(tmp_path, "dg").run("delayed_gauss_seidel", 2.0)
    exact = CoSimulation(tmp_path, "g").run("gauss_seidel", 2.0)
    np.testing.assert_array_equal(jacobi, inputs_first)
    np.testing.assert_array_equal(jacobi, delayed)
    # the one-step delay is there and small: a stable loop with a 1 ms lag still tracks
    gap = np.max(np.abs(jacobi[:, :3] - exact[:, :3]))
    assert 1e-7 < gap < 5e-3, gap


def test_fmi3_controller_and_plant_give_the_fmi2_co_simulation(tmp_path):
    """The same Gauss-Seidel master over the FMI 3 controller and plant: bit for bit the FMI 2 result."""

    def open3(name, tag):
        path = str(q.fmu.path(name, 3))
        md = read_model_description(path)
        fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(path, str(tmp_path / tag)),
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=tag)
        fmu.instantiate()
        return fmu, {v.name: v.valueReference for v in md.modelVariables}

    plant, pv = open3("plant", "p3")
    ctl, cv = open3("controller", "c3")
    h, sc = 1e-3, q.Scenario.paper()
    ctl.setFloat64([cv["dt"]], [h])
    for f in (plant, ctl):
        f.enterInitializationMode(startTime=0.0)
        f.exitInitializationMode()
    states = []
    for k in range(501):
        t = k * h
        x = np.array(plant.getFloat64([pv[n] for n in STATE]))
        x[9:12] = plant.getFloat64([pv[f"euler_rate[{i}]"] for i in range(3)])
        states.append(x)
        if k == 500:
            break
        r = sc.reference.evaluate(t)
        ctl.setFloat64([cv[f"state.{n}"] for n in STATE], list(x))
        ctl.setFloat64([cv[f"ref.position[{i}]"] for i in range(3)] + [cv[f"ref.velocity[{i}]"] for i in range(3)]
                       + [cv[f"ref.acceleration[{i}]"] for i in range(3)] + [cv["ref.yaw"], cv["ref.yaw_rate"], cv["ref.yaw_acceleration"]],
                       list(r["position"]) + list(r["velocity"]) + list(r["acceleration"]) + [r["yaw"], r["yaw_rate"], r["yaw_acceleration"]])
        ctl.doStep(t, h)
        plant.setFloat64([pv[f"U{i}"] for i in range(1, 5)], ctl.getFloat64([cv[f"U{i}"] for i in range(1, 5)]))
        plant.setFloat64([pv[f"disturbance.{n}"] for n in ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")],
                         list(sc.disturbance.evaluate(t)))
        plant.doStep(t, h)
    for f in (plant, ctl):
        f.terminate()
        f.freeInstance()
    fmi2 = CoSimulation(tmp_path, "f2").run("gauss_seidel", 0.5)
    np.testing.assert_array_equal(np.array(states), fmi2)


def test_model_structure_declares_the_dependencies(tmp_path):
    import xml.etree.ElementTree as ET
    from zipfile import ZipFile

    def structure(name, version):
        with ZipFile(q.fmu.path(name, version)) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        if version == 2:
            names = {str(i + 1): v.get("name") for i, v in enumerate(root.find("ModelVariables"))}
            outputs = {names[u.get("index")]: u for u in root.find("ModelStructure/Outputs")}
            initial = {names[u.get("index")]: u for u in root.find("ModelStructure/InitialUnknowns")}
        else:
            names = {v.get("valueReference"): v.get("name") for v in root.find("ModelVariables")}
            outputs = {names[u.get("valueReference")]: u for u in root.find("ModelStructure").iter("Output")}
            initial = {names[u.get("valueReference")]: u for u in root.find("ModelStructure").iter("InitialUnknown")}
        return names, outputs, initial

    names, outputs, initial = structure("controller", 2)
    assert set(outputs) >= {"U1", "U2", "U3", "U4", "omega1"}
    assert all(u.get("dependencies") == "" for u in outputs.values())  # sampled: no direct feedthrough
    first = initial["U1"].get("dependencies").split()
    assert {names[i] for i in first} >= {"state.x", "ref.yaw", "position.gftsmc.k1[0]", "dt"}
    assert initial["U1"].get("dependenciesKind").split() == ["dependent"] * len(first)
    names, outputs, initial = structure("plant", 2)
    assert sorted(names[i] for i in outputs["omega1"].get("dependencies").split()) == ["U1", "U2", "U3", "U4"]
    assert [names[i] for i in outputs["x"].get("dependencies").split()] == ["x"]  # no input; in ME its own state
    assert "U1" not in {names[i] for i in initial["x"].get("dependencies").split()}
    for version in (2, 3):
        _, outputs, _ = structure("closed_loop", version)
        assert all(u.get("dependencies") == "" for u in outputs.values())


def test_any_communication_step_is_integrated(tmp_path):
    """Steps that are not multiples of the internal dt: the plant ends each with a shorter RK4
    step (free fall is then exact: RK4 integrates a quadratic exactly), the controller updates at
    its own instants j*dt, and the closed loop keeps its sample grid."""
    plant, pv, _ = open_fmu2("plant", tmp_path, "p")
    start(plant)  # U = 0: free fall from rest
    t, h = 0.0, 3.7e-4
    for _ in range(100):
        plant.doStep(t, h)
        t += h
    assert plant.getReal([pv["z"]])[0] == pytest.approx(-0.5 * 9.81 * t * t, rel=1e-12, abs=1e-15)
    assert plant.getReal([pv["vz"]])[0] == pytest.approx(-9.81 * t, rel=1e-12)
    plant.terminate()
    plant.freeInstance()

    def controller(tag):
        ctl, cv, _ = open_fmu2("controller", tmp_path, tag)
        ctl.setInteger([cv["controller"]], [3])  # PID: its integrators make every update differ
        start(ctl)
        ctl.setReal([cv["state.x"], cv["ref.position[2]"]], [0.3, 1.0])  # held over every step
        return ctl, [cv[f"U{i}"] for i in range(1, 5)]

    fine, U = controller("fine")
    coarse, _ = controller("coarse")
    for k in range(5):
        fine.doStep(k * 1e-3, 1e-3)
    coarse.doStep(0.0, 2.5e-3)  # updates at 0, 1, 2 ms
    coarse.doStep(2.5e-3, 2.5e-3)  # updates at 3, 4 ms
    assert coarse.getReal(U) == fine.getReal(U)
    before = coarse.getReal(U)
    coarse.doStep(5e-3, 4e-4)  # holds an update at 5 ms
    after_first = coarse.getReal(U)
    coarse.doStep(5.4e-3, 4e-4)  # no sample instant in [5.4, 5.8) ms: outputs hold
    assert coarse.getReal(U) == after_first != before

    def closed(tag, h, until):
        fmu, vr, _ = open_fmu2("closed_loop", tmp_path, tag)
        start(fmu)
        out, t = {}, 0.0
        for k in range(int(round(until / h))):
            fmu.doStep(k * h, h)
            out[round((k + 1) * h, 12)] = fmu.getReal([vr["x"], vr["y"], vr["z"]])
        return out

    regular = closed("c1", 1e-4, 2e-3)
    odd = closed("c2", 2.5e-4, 2e-3)
    for t in (5e-4, 1e-3, 2e-3):  # common grid points: the same samples, bit for bit
        assert odd[round(t, 12)] == regular[round(t, 12)]
    between = np.array(odd[round(7.5e-4, 12)])
    lo, hi = np.array(regular[round(7e-4, 12)]), np.array(regular[round(8e-4, 12)])
    # half a step from the last sample: between its neighbours (the motion is monotone here), and
    # z, which grows like t^2 from rest, off the chord by 1/60 of the step's change
    assert np.all((between - lo) * (hi - between) >= 0)
    assert abs(between[2] - 0.5 * (lo[2] + hi[2])) == pytest.approx(abs(hi[2] - lo[2]) / 60, rel=0.05)


def test_illegal_calls_return_error_and_log(tmp_path):
    fmu, vr, logs = open_fmu2("closed_loop", tmp_path)
    vref = (c_uint32 * 1)(vr["vehicle.mass"])
    value = (c_double * 1)(0.0)

    def status(fname, *args):
        logs.messages.clear()
        st = getattr(fmu.dll, fname)(fmu.component, *args)
        return st, " ".join(m for _, m in logs.messages)

    st, msg = status("fmi2DoStep", c_double(0.0), c_double(1e-3), c_int(1))
    assert st == 3 and "Illegal call sequence" in msg
    st, msg = status("fmi2GetReal", vref, 1, value)
    assert st == 0  # reading start values before initialization is allowed here
    bad = (c_uint32 * 1)(99999)
    st, msg = status("fmi2SetReal", bad, 1, (c_double * 1)(1.0))
    assert st == 3 and "unknown value reference 99999" in msg
    st, msg = status("fmi2SetReal", vref, 1, (c_double * 1)(float("nan")))
    assert st == 3 and "'vehicle.mass' must be finite and > 0" in msg
    st, msg = status("fmi2SetReal", vref, 1, (c_double * 1)(-1.0))
    assert st == 3 and "vehicle.mass" in msg
    gamma = (c_uint32 * 1)(vr["position.gftsmc.gamma2[0]"])
    assert status("fmi2SetReal", gamma, 1, (c_double * 1)(1.5))[0] == 0  # range checked at initialization
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    st, msg = status("fmi2ExitInitializationMode")
    # the message names the variable as the FMU does (loop, law, gain, axis)
    assert st == 3 and "position.gftsmc.gamma2[0] must be in (0, 1)" in msg and "position.gftsmc.gamma2[0]" in vr
    fmu.reset()  # back to start values
    start(fmu)
    st, msg = status("fmi2DoStep", c_double(0.5), c_double(1e-3), c_int(1))
    assert st == 3 and "does not match the FMU time" in msg
    st, msg = status("fmi2DoStep", c_double(0.0), c_double(0.0), c_int(1))
    assert st == 3 and "must be finite and > 0" in msg
    st, msg = status("fmi2DoStep", c_double(0.0), c_double(1e5), c_int(1))
    assert st == 3 and "more than 1e8 internal steps" in msg
    st, msg = status("fmi2SetReal", vref, 1, (c_double * 1)(1.0))
    assert st == 3 and "can only be set before the end of initialization" in msg
    out = (c_uint32 * 1)(vr["x"])
    st, msg = status("fmi2SetReal", out, 1, (c_double * 1)(1.0))
    assert st == 3 and "is an output" in msg
    fmu.doStep(0.0, 1e-3)  # still usable after refused calls (fmpy raises on a failed call)
    assert fmu.getReal([vr["x"]])[0] != 0.0
    fmu.terminate()
    fmu.freeInstance()


def test_wrong_guid_is_refused(tmp_path):
    path = str(q.fmu.path("plant"))
    md = read_model_description(path)
    d = extract(path, str(tmp_path))
    fmu = FMU2Slave(guid="{not-this}", unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="g")
    with pytest.raises(Exception):
        fmu.instantiate()


def test_get_set_and_serialize_state_restore_the_run(tmp_path):
    fmu, vr, _ = open_fmu2("closed_loop", tmp_path)
    start(fmu)
    outs = [vr[n] for n in ("x", "y", "z", "U1", "ex")]
    h = 1e-3
    t = 0.0
    for _ in range(3000):
        fmu.doStep(t, h)
        t += h
    saved = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(saved)

    def run_to_6(t0):
        t, rows = t0, []
        for _ in range(3000):
            fmu.doStep(t, h)
            t += h
            rows.append(fmu.getReal(outs))
        return np.array(rows)

    first = run_to_6(3.0)
    fmu.setFMUstate(saved)
    again = run_to_6(3.0)
    np.testing.assert_array_equal(first, again)
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    third = run_to_6(3.0)
    np.testing.assert_array_equal(first, third)
    fmu.freeFMUstate(saved)
    fmu.freeFMUstate(restored)
    fmu.terminate()
    fmu.freeInstance()


def test_instances_are_independent_and_reset_restarts(tmp_path):
    a, vr, _ = open_fmu2("closed_loop", tmp_path, "a")
    b, _, _ = open_fmu2("closed_loop", tmp_path, "b")
    b.setInteger([vr["controller"]], [3])  # pid
    start(a)
    start(b)
    t = 0.0
    for _ in range(500):
        a.doStep(t, 1e-3)
        b.doStep(t, 1e-3)
        t += 1e-3
    xa, xb = a.getReal([vr["x"]])[0], b.getReal([vr["x"]])[0]
    solo = q.simulate(q.Scenario.paper().replace(duration=0.5), q.default_controller("gftsmc"), engine="scalar")
    assert xa == pytest.approx(solo.state[-1, 0], abs=1e-12) and abs(xa - xb) > 1e-4
    a.reset()
    start(a)
    assert a.getReal([vr["x"]])[0] == 0.0
    for f in (a, b):
        f.terminate()
        f.freeInstance()


def test_a_diverging_closed_loop_discards_and_keeps_finite_outputs(tmp_path):
    fmu, vr, logs = open_fmu2("closed_loop", tmp_path)
    fmu.setReal([vr["disturbance.steady_position[0]"], vr["disturbance.t_on"]], [5000.0, 0.0])
    start(fmu)
    st = fmu.dll.fmi2DoStep(fmu.component, c_double(0.0), c_double(5.0), c_int(1))
    assert st == 2  # fmi2Discard
    assert any("diverged" in m or "left" in m for _, m in logs.messages)
    values = fmu.getReal([vr[n] for n in STATE])
    assert np.all(np.isfinite(values)) and fmu.getInteger([vr["status"]])[0] == 1
    fmu.terminate()
    fmu.freeInstance()


def test_fmi3_low_level_rules(tmp_path):
    path = str(q.fmu.path("closed_loop", 3))
    md = read_model_description(path)
    d = extract(path, str(tmp_path))
    msgs = []
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="f3")
    fmu.instantiate(logMessage=lambda env, status, cat, msg: msgs.append(msg.decode()))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setInt64([vr["controller"]], [1])
    with pytest.raises(Exception):
        fmu.setInt64([vr["controller"]], [10])
    assert any("must be an integer in [0, 9]" in m for m in msgs)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 1e-3)
    assert fmu.getFloat64([vr["time"]])[0] == pytest.approx(1e-3)
    fmu.terminate()
    fmu.freeInstance()


def test_documented_variable_tables_are_generated_from_the_fmu():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    full = (root / "docs" / "fmu_closed_loop_variables.md").read_text().strip()
    assert full == q.fmu.variables_markdown("closed_loop").strip()
    assert q.fmu.variables_markdown("closed_loop", ("input", "output")).strip() in (root / "docs" / "fmu.md").read_text()
    assert q.fmu.enumerations_markdown("closed_loop") in (root / "docs" / "fmu.md").read_text()


def test_fmu_path_and_export(tmp_path):
    with pytest.raises(ValueError, match="name must be one of"):
        q.fmu.path("drone")
    with pytest.raises(ValueError, match="fmi_version must be 2 or 3"):
        q.fmu.path("plant", fmi_version=1)
    copied = q.fmu.export(tmp_path / "fmus")
    files = {f"quadsmc_{n}{'_fmi3' if v == 3 else ''}.fmu": (n, v) for n, v in ALL}
    assert sorted(p.name for p in copied) == sorted(files)
    assert all(p.read_bytes() == q.fmu.path(*files[p.name]).read_bytes() for p in copied)


def test_enumeration_names_become_the_numbers_fmpy_takes():
    enums = q.fmu.enumerations("closed_loop")
    assert enums["controller"] == {"gftsmc": 0, "ntsmc": 1, "smc": 2, "pid": 3, "stsmc": 4, "composite": 5, "mellinger": 6,
                                   "se3": 7, "indi": 8, "l1": 9}
    assert enums["plant"] == {"paper": 0, "rigid_body": 1}
    assert enums["gftsmc.reaching"] == {"paper": 0, "saturated": 1}
    assert q.fmu.start_values({"controller": "smc", "plant": "rigid_body", "dt": 1e-4}) == \
        {"controller": 2, "plant": 1, "dt": 1e-4}
    with pytest.raises(ValueError, match="controller must be one of gftsmc, ntsmc, smc, pid"):
        q.fmu.start_values({"controller": "lqr"})
    assert ("Enumeration (0 = gftsmc, 1 = ntsmc, 2 = smc, 3 = pid, 4 = stsmc, 5 = composite, 6 = mellinger, 7 = se3, 8 = indi, 9 = l1)"
            in q.fmu.variables_markdown("closed_loop"))


def test_saturated_reaching_law_through_the_fmu_matches_simulate():
    import fmpy

    sc = q.Scenario.paper().replace(duration=1.0)
    ctl = q.default_controller("gftsmc")
    sat = ctl.replace(position=ctl.position.replace(reaching="saturated"),
                      attitude=ctl.attitude.replace(reaching="saturated"))
    direct = q.simulate(sc, sat, log_every=10, engine="scalar")
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=1.0, output_interval=1e-3,
                            start_values=q.fmu.start_values({"gftsmc.reaching": "saturated"}), output=["x", "y"])
    np.testing.assert_allclose(res["x"][-1], direct.state[-1, 0], rtol=1e-9, atol=1e-12)
    other = q.simulate(sc, ctl, log_every=10, engine="scalar")
    assert abs(other.state[-1, 1] - direct.state[-1, 1]) > 1e-6  # the option changes the run


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_super_twisting_with_disturbance_observers_through_the_fmu_matches_simulate(fmi_version):
    """The fifth law by its enumeration name and the observers' bandwidths as parameters: the
    closed-loop FMU flies what simulate() flies (scalar engine) through the wind's onset."""
    import fmpy

    sc = q.Scenario.paper().replace(duration=6.0)
    ctl = q.default_controller("stsmc").replace(position_observer_bandwidth=15.0, attitude_observer_bandwidth=40.0)
    direct = q.simulate(sc, ctl, log_every=10, engine="scalar")
    start = q.fmu.start_values({"controller": "stsmc", "controller.position_observer_bandwidth": 15.0,
                                "controller.attitude_observer_bandwidth": 40.0})
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop", fmi_version)), stop_time=6.0, output_interval=1e-3,
                            start_values=start, output=["x", "y", "z", "U2"])
    for i, n in enumerate(("x", "y", "z")):
        np.testing.assert_allclose(res[n], direct.state[:, i], rtol=0, atol=1e-9, err_msg=n)
    without = q.simulate(sc, q.default_controller("stsmc"), log_every=10, engine="scalar")
    assert np.abs(without.state[:, 0] - direct.state[:, 0]).max() > 1e-4  # the observer changes the run


def test_a_composite_law_through_the_fmu_matches_simulate():
    """The composite law by its enumerations (surface, reaching law) and its pieces' parameters:
    the closed-loop FMU flies what simulate() flies with the same Composite in both loops."""
    import fmpy

    sc = q.Scenario.paper().replace(duration=6.0)
    base = q.default_controller("smc")
    pos = q.Composite(surface=q.IntegralSurface(c=base.position.c, ci=1.5, i_max=0.3),
                      reaching=q.SuperTwisting(k1=1.0, k2=2.0))
    att = q.Composite(surface=q.IntegralSurface(c=base.attitude.c, ci=[2.0, 2.0, 1.0], i_max=0.2),
                      reaching=q.SuperTwisting(k1=[3.0, 3.0, 1.0], k2=[40.0, 40.0, 10.0]))
    direct = q.simulate(sc, base.replace(position=pos, attitude=att), log_every=10, engine="scalar")
    start = {"controller": "composite", "composite.surface": "integral", "composite.reaching": "super_twisting"}
    for loop, law in (("position", pos), ("attitude", att)):
        for name, key in (("integral.c", ("surface", "c")), ("integral.ci", ("surface", "ci")),
                          ("integral.i_max", ("surface", "i_max")), ("twisting.k1", ("reaching", "k1")),
                          ("twisting.k2", ("reaching", "k2"))):
            values = getattr(getattr(law, key[0]), key[1])
            for i in range(3):
                start[f"{loop}.composite.{name}[{i}]"] = float(values[i])
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=6.0, output_interval=1e-3,
                            start_values=q.fmu.start_values(start), output=["x", "y", "z"])
    for i, n in enumerate(("x", "y", "z")):
        np.testing.assert_allclose(res[n], direct.state[:, i], rtol=0, atol=1e-9, err_msg=n)
    assert q.fmu.enumerations("controller")["composite.reaching"] == {"exponential": 0, "double_power": 1, "super_twisting": 2}


def test_only_the_fmi_functions_are_exported_and_the_description_says_when_it_was_made(tmp_path):
    import re
    import shutil
    import subprocess
    import zipfile

    if shutil.which("nm") is None:
        pytest.skip("nm (binutils) not installed")
    for f in q.fmu.available():
        with zipfile.ZipFile(f) as z:
            lib = next(n for n in z.namelist() if n.endswith(".so"))
            md = z.read("modelDescription.xml").decode()
            data = z.read(lib)
        assert re.search(r'generationDateAndTime="\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ"', md), f.name
        assert 'generationTool="quadsmc ' in md
        so = tmp_path / f"{f.stem}.so"
        so.write_bytes(data)
        out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
        names = [line.split()[-1] for line in out.splitlines() if line.strip()]
        kinds = [line.split()[1] for line in out.splitlines() if line.strip()]
        assert names and all(n.startswith(("fmi2", "fmi3")) for n in names), [n for n in names if not n.startswith("fmi")]
        assert "u" not in kinds  # no GNU_UNIQUE symbol, which would pin the library in memory


def test_no_description_declares_an_infinite_start_value():
    """FMI Library refuses a modelDescription with start="INF"; "no limit" and "never" are the
    largest double instead, which the FMU reads as the same thing."""
    import zipfile

    for f in q.fmu.available():
        with zipfile.ZipFile(f) as z:
            md = z.read("modelDescription.xml").decode()
        assert 'start="INF"' not in md and 'start="-INF"' not in md, f.name
    import fmpy

    sc = q.Scenario.paper().replace(duration=1.0)
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=1.0, output_interval=1e-3, output=["x"])
    direct = q.simulate(sc, q.default_controller("gftsmc"), log_every=10, engine="scalar")
    assert res["x"][-1] == pytest.approx(direct.state[-1, 0], rel=1e-9, abs=1e-12)


def test_integer_aliases_choose_what_the_enumerations_choose(tmp_path):
    """Importers without enumerations (libcosimpy, ecospy) set `<name>_index` instead."""
    from fmpy import simulate_fmu

    fmu = str(q.fmu.path("closed_loop"))
    kw = dict(stop_time=0.3, output_interval=1e-2, output=["x", "U1"])
    by_enum = simulate_fmu(fmu, start_values={"controller": 2, "plant": 1}, **kw)
    by_alias = simulate_fmu(fmu, start_values={"controller_index": 2, "plant_index": 1}, **kw)
    default = simulate_fmu(fmu, **kw)
    np.testing.assert_array_equal(by_alias["x"], by_enum["x"])
    assert not np.array_equal(by_alias["x"], default["x"])
    ctl, cv, logs = open_fmu2("controller", tmp_path, "alias")
    refused = ctl.dll.fmi2SetInteger(ctl.component, (c_uint32 * 1)(cv["controller_index"]), 1, (c_int * 1)(10))
    assert refused == 3 and any("'controller_index' must be an integer in [-1, 9]" in m for _, m in logs.messages)


@pytest.mark.parametrize("version", [2, 3])
def test_plant_model_exchange_under_cvode(version):
    """The plant as a model-exchange FMU integrated by fmpy's CVode: hand-derived free fall and
    hover, climb at 5 % excess thrust (z = 0.05 g t^2 / 2), and the co-simulation plant (RK4 at
    1e-4 s) with all four inputs non-zero, to within the integrators' tolerances."""
    from fmpy import simulate_fmu

    path = str(q.fmu.path("plant", version))
    me = dict(fmi_type="ModelExchange", solver="CVode", stop_time=1.0, output_interval=0.01, relative_tolerance=1e-10)
    m, g = 0.65, 9.81
    fall = simulate_fmu(path, output=["z", "vz"], **me)
    assert fall["z"][-1] == pytest.approx(-0.5 * g, rel=1e-8) and fall["vz"][-1] == pytest.approx(-g, rel=1e-10)
    hover = simulate_fmu(path, start_values={"U1": m * g}, output=["x", "z", "phi"], **me)
    assert np.all(hover["z"] == 0.0) and np.all(hover["x"] == 0.0)
    climb = simulate_fmu(path, start_values={"U1": 1.05 * m * g}, output=["z"], **me)
    assert climb["z"][-1] == pytest.approx(0.5 * 0.05 * g, rel=1e-8)
    inputs = {"U1": 1.05 * m * g, "U2": 1e-3, "U3": -1e-3, "U4": 1e-4}
    names = ["x", "y", "z", "phi", "theta", "psi"]
    exchanged = simulate_fmu(path, start_values=inputs, output=names, **me)
    stepped = simulate_fmu(path, fmi_type="CoSimulation", stop_time=1.0, output_interval=0.01, start_values=inputs, output=names)
    assert abs(exchanged["phi"][-1]) > 1e-3  # the torques really turned it
    for n in names:
        np.testing.assert_allclose(exchanged[n], stepped[n], rtol=0, atol=1e-8)


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_wind_and_air_drag_through_the_closed_loop_fmu_match_simulate(fmi_version):
    """The air velocity (steady part, Dryden turbulence with its seed, a 1 − cos gust) and the
    plant's air drag as FMU parameters: the closed-loop FMU flies what simulate() flies."""
    import fmpy

    vehicle = q.QuadParams(air_drag_linear=0.2, air_drag_quadratic=0.02)
    wind = q.Wind(steady=[1.5, -1.0, 0.0], turbulence="moderate", seed=7, gust=True, gust_amplitude=[0.0, 2.0, 0.0],
                  gust_start=3.0, gust_length=8.0, gust_speed=4.0)
    sc = q.Scenario.paper().replace(duration=6.0, vehicle=vehicle, wind=wind)
    ctl = q.default_controller("gftsmc").replace(model=q.Scenario.paper().vehicle)
    direct = q.simulate(sc, ctl, log_every=10, engine="scalar")
    values = {"vehicle.air_drag_linear": 0.2, "vehicle.air_drag_quadratic": 0.02,
              "wind.turbulence.enabled": True, "wind.turbulence.wind_speed_6m": 30 * 0.514444,  # moderate: 30 knots
              "wind.turbulence.seed": 7, "wind.gust.enabled": True, "wind.gust.start": 3.0, "wind.gust.length": 8.0,
              "wind.gust.speed": 4.0}
    values.update({f"wind.steady[{i}]": v for i, v in enumerate(wind.steady)})
    values.update({f"wind.gust.amplitude[{i}]": v for i, v in enumerate(wind.gust_amplitude)})
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop", fmi_version)), stop_time=6.0, output_interval=1e-3,
                            start_values=q.fmu.start_values(values), output=["x", "y", "z"])
    for i, n in enumerate(("x", "y", "z")):
        np.testing.assert_allclose(res[n], direct.state[:, i], rtol=0, atol=1e-9, err_msg=n)
    calm = q.simulate(sc.replace(wind=q.Wind()), ctl, log_every=10, engine="scalar")
    assert np.abs(calm.state[:, 1] - direct.state[:, 1]).max() > 1e-3  # the wind moved the vehicle


def test_a_bad_wind_parameter_is_an_fmi_error_naming_it(tmp_path):
    fmu, vr, logs = open_fmu2("closed_loop", tmp_path)
    st = fmu.dll.fmi2SetReal(fmu.component, (c_uint32 * 1)(vr["wind.gust.length"]), 1, (c_double * 1)(-1.0))
    assert st == 3 and any("'wind.gust.length' must be finite and > 0" in m for _, m in logs.messages)
    fmu.setBoolean([vr["wind.turbulence.enabled"]], [True])
    fmu.setReal([vr["wind.turbulence.altitude"]], [400.0])  # above the standard's low-altitude range
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    logs.messages.clear()
    st = fmu.dll.fmi2ExitInitializationMode(fmu.component)
    assert st == 3 and any("wind.turbulence.altitude must be in (0, 304.8] m" in m for _, m in logs.messages)
    fmu.freeInstance()


@pytest.mark.parametrize("plant_model", [0, 1])
def test_the_plant_fmu_takes_the_air_velocity_through_its_drag(plant_model, tmp_path):
    """Co-simulation: 0.2 s of a hovering vehicle with drag in a 3 m/s cross wind equals the
    library's RK4 steps with the same air velocity, and a vehicle without drag ignores the wind."""
    vehicle = q.QuadParams(air_drag_linear=0.2, air_drag_quadratic=0.02)
    U = [vehicle.mass * vehicle.gravity, 0.0, 0.0, 0.0]
    air = [3.0, -1.0, 0.5]
    fmu, vr, _ = open_fmu2("plant", tmp_path, f"air{plant_model}")
    fmu.setReal([vr["vehicle.air_drag_linear"], vr["vehicle.air_drag_quadratic"]], [0.2, 0.02])
    fmu.setInteger([vr["plant_index"]], [plant_model])
    start(fmu)
    fmu.setReal([vr[f"U{i + 1}"] for i in range(4)] + [vr[f"air_velocity.{a}"] for a in "xyz"], U + air)
    for k in range(20):
        fmu.doStep(k * 0.01, 0.01)
    got = np.array(fmu.getReal([vr[n] for n in ("x", "y", "z", "vx", "vy", "vz")]))
    fmu.terminate()
    fmu.freeInstance()
    x = np.zeros(12)
    model = ("paper", "rigid_body")[plant_model]
    for _ in range(2000):
        x = q.plant_step(x, U, 0.0, np.zeros(6), vehicle, model, 1e-4, air=air)
    np.testing.assert_allclose(got, x[[0, 1, 2, 6, 7, 8]], rtol=0, atol=1e-12)
    assert got[3] > 0.05 and got[4] < -0.01  # carried downwind


def test_the_closed_loop_fmu_flies_a_preset_stack_as_simulate_does(tmp_path):
    """The flight loop of docs/theory.md#flight-loop in the FMU: stack.preset = crazyflie gives the run
    simulate() gives for that stack, state and estimate, to rounding."""
    fmu, vr, _ = open_fmu2("closed_loop", tmp_path)
    fmu.setInteger([vr["stack.preset"], vr["stack.seed"]], [1, 3])  # crazyflie
    start(fmu)
    t = 0.0
    for _ in range(300):
        fmu.doStep(t, 1e-3)
        t += 1e-3
    x = fmu.getReal([vr["x"], vr["y"], vr["z"]])
    est = fmu.getReal([vr["estimate.x"], vr["estimate.y"], vr["estimate.z"]])
    sc = q.Scenario.paper().replace(duration=0.3, stack=q.FlightStack.preset("crazyflie").replace(seed=3))
    ref = q.simulate(sc, q.default_controller("gftsmc"), engine="scalar")
    np.testing.assert_allclose(x, ref.state[-1, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(est, ref.controller_state[-1, :3], rtol=0, atol=1e-12)
    assert np.max(np.abs(np.array(est) - np.array(x))) > 0  # the estimate, not the truth
    fmu.terminate()
    fmu.freeInstance()


def test_the_closed_loop_fmu_refuses_a_bad_custom_stack_naming_the_variable(tmp_path):
    fmu, vr, logs = open_fmu2("closed_loop", tmp_path)
    fmu.setInteger([vr["stack.estimator.kind"], vr["stack.position_sensor.kind"]], [1, 1])  # eskf, motion capture
    fmu.setReal([vr["stack.imu.rate"], vr["stack.imu.gyro_noise_density"], vr["stack.imu.accel_noise_density"],
                 vr["stack.position_sensor.rate"], vr["stack.position_sensor.position_noise"], vr["stack.position_sensor.latency"]],
                [1000.0, 1e-4, 1e-3, 100.0, 1e-3, 0.0105])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    st = fmu.dll.fmi2ExitInitializationMode(fmu.component)
    assert st == 3 and any("stack.position_sensor.latency must be a whole number of IMU periods" in m for _, m in logs.messages)
    assert "stack.position_sensor.latency" in vr
    fmu.freeInstance()


def test_the_fmi3_closed_loop_flies_the_same_stack(tmp_path):
    """The same flight stack through FMI 3.0: enumerations set as Int64, the estimate as output."""
    path = str(q.fmu.path("closed_loop", 3))
    md = read_model_description(path)
    d = extract(path, str(tmp_path))
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="f3")
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setInt64([vr["stack.preset"]], [1])  # an enumeration: Int64 in FMI 3
    fmu.setInt32([vr["stack.seed"]], [3])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(300):
        fmu.doStep(t, 1e-3)
        t += 1e-3
    sc = q.Scenario.paper().replace(duration=0.3, stack=q.FlightStack.preset("crazyflie").replace(seed=3))
    ref = q.simulate(sc, q.default_controller("gftsmc"), engine="scalar")
    np.testing.assert_allclose(fmu.getFloat64([vr["x"], vr["y"], vr["z"]]), ref.state[-1, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(fmu.getFloat64([vr["estimate.x"], vr["estimate.y"], vr["estimate.z"]]),
                               ref.controller_state[-1, :3], rtol=0, atol=1e-12)
    fmu.terminate()
    fmu.freeInstance()


def test_the_controller_fmu_feeds_measured_rotor_speeds_to_indi_as_the_library_does(tmp_path):
    """With rotors_measured, each doStep's update takes measured_omega1..4 (INDI's motor-speed feedback,
    docs/theory.md#indi): the commands equal FlightController's given the same speeds, to 1e-12; without
    it the same inputs leave the commands those of the actuator model."""
    model = q.QuadParams()
    hover = np.sqrt(model.mass * model.gravity / (4 * model.thrust_coeff))
    law = q.default_controller("indi")
    ctl = law.replace(position=law.position.replace(rotor_feedback=1.0), attitude=law.attitude.replace(rotor_feedback=1.0))
    rng = np.random.default_rng(3)
    speeds = [hover * (1 + 0.05 * rng.normal(size=4)) for _ in range(20)]
    ref = {"position": np.array([0.1, 0.0, 0.2]), "velocity": np.zeros(3), "acceleration": np.zeros(3), "yaw": 0.0,
           "yaw_rate": 0.0, "yaw_acceleration": 0.0}

    def fmu_run(measured):
        fmu, vr, _ = open_fmu2("controller", tmp_path, f"indi{measured}")
        fmu.setInteger([vr["controller"]], [8])
        fmu.setReal([vr["dt"]] + [vr[f"{loop}.indi.rotor_feedback[{i}]"] for loop in ("position", "attitude") for i in range(3)],
                    [1e-3] + [1.0] * 6)
        fmu.setBoolean([vr["rotors_measured"]], [measured])
        start(fmu)
        fmu.setReal([vr["ref.position[0]"], vr["ref.position[2]"]], [0.1, 0.2])
        out = []
        for k, w in enumerate(speeds):
            fmu.setReal([vr[f"measured_omega{i + 1}"] for i in range(4)], list(w))
            fmu.doStep(k * 1e-3, 1e-3)
            out.append(fmu.getReal([vr[f"U{i}"] for i in range(1, 5)]))
        fmu.terminate()
        fmu.freeInstance()
        return np.array(out)

    fc, plain = q.FlightController(ctl), q.FlightController(ctl)
    lib, lib_plain = [], []
    for w in speeds:
        fc.measure_rotor_speeds(w)
        lib.append(fc.update(np.zeros(12), ref, 1e-3)["U"])
        lib_plain.append(plain.update(np.zeros(12), ref, 1e-3)["U"])
    np.testing.assert_allclose(fmu_run(True), lib, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fmu_run(False), lib_plain, rtol=1e-12, atol=1e-12)
    assert np.abs(np.array(lib) - np.array(lib_plain)).max() > 1e-3
    # a negative or non-finite speed is refused on set, by name, as the library refuses it
    fmu, vr, log = open_fmu2("controller", tmp_path, "indi_bad")
    start(fmu)
    for bad in (-1.0, float("nan")):
        with pytest.raises(Exception):
            fmu.setReal([vr["measured_omega2"]], [bad])
    assert any("'measured_omega2' must be finite and in [0," in m for _, m in log.messages), log.messages
    fmu.terminate()
    fmu.freeInstance()


def test_an_uneven_vehicle_through_the_closed_loop_fmu_matches_simulate(tmp_path):
    """The rotors' efficiencies (docs/theory.md#rotor-efficiency) as FMU parameters fly what simulate() flies,
    and an uneven vehicle on ideal actuators is refused at initialisation with the variable's name."""
    import fmpy

    eta = [0.8, 1.0, 1.1, 0.95]
    sc = q.Scenario.paper().replace(duration=4.0)
    sc = sc.replace(actuators=sc.actuators.replace(model="rotors", omega_max=500.0, motor_time_constant=0.01),
                    vehicle=sc.vehicle.replace(rotor_efficiency=eta))
    ctl = q.default_controller("gftsmc").replace(model=q.Scenario.paper().vehicle)
    direct = q.simulate(sc, ctl, log_every=10, engine="scalar")
    values = {"actuators.model": 1, "actuators.omega_max": 500.0, "actuators.motor_time_constant": 0.01}
    values.update({f"vehicle.rotor_efficiency{i + 1}": e for i, e in enumerate(eta)})
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=4.0, output_interval=1e-3,
                            start_values=q.fmu.start_values(values), output=["x", "y", "z"])
    for i, n in enumerate(("x", "y", "z")):
        np.testing.assert_allclose(res[n], direct.state[:, i], rtol=0, atol=1e-9, err_msg=n)
    even = q.simulate(sc.replace(vehicle=q.Scenario.paper().vehicle), ctl, log_every=10, engine="scalar")
    assert np.abs(even.state[:, 2] - direct.state[:, 2]).max() > 1e-4  # the weak rotors moved the vehicle
    fmu, vr, logs = open_fmu2("closed_loop", tmp_path)
    st = fmu.dll.fmi2SetReal(fmu.component, (c_uint32 * 1)(vr["vehicle.rotor_efficiency2"]), 1, (c_double * 1)(0.0))
    assert st == 3 and any("'vehicle.rotor_efficiency2' must be finite and > 0" in m for _, m in logs.messages)
    fmu.setReal([vr["vehicle.rotor_efficiency2"]], [0.9])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    logs.messages.clear()
    assert fmu.dll.fmi2ExitInitializationMode(fmu.component) == 3
    assert any("vehicle.rotor_efficiency acts through the rotors" in m for _, m in logs.messages)
    fmu.freeInstance()


def test_the_prioritized_mixer_through_the_closed_loop_fmu_matches_simulate():
    """actuators.mixer = prioritized (docs/theory.md#mixer-priorities) flies what simulate() flies, on a
    vehicle light enough and rotors slow enough that the mixer's priorities act."""
    import fmpy

    sc = q.Scenario.paper().replace(duration=4.0)
    sc = sc.replace(actuators=sc.actuators.replace(model="rotors", omega_max=300.0, motor_time_constant=0.01, mixer="prioritized"),
                    vehicle=sc.vehicle.replace(mass=0.55))
    ctl = q.default_controller("gftsmc").replace(model=sc.vehicle)  # the FMU's controller knows its vehicle
    direct = q.simulate(sc, ctl, log_every=10, engine="scalar")
    clipped = q.simulate(sc.replace(actuators=sc.actuators.replace(mixer="clip")), ctl, log_every=10, engine="scalar")
    assert np.abs(clipped.state[:, 2] - direct.state[:, 2]).max() > 1e-4  # the priorities acted
    values = {"actuators.model": 1, "actuators.omega_max": 300.0, "actuators.motor_time_constant": 0.01,
              "actuators.mixer": 1, "vehicle.mass": 0.55}
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=4.0, output_interval=1e-3,
                            start_values=q.fmu.start_values(values), output=["x", "y", "z"])
    for i, n in enumerate(("x", "y", "z")):
        np.testing.assert_allclose(res[n], direct.state[:, i], rtol=0, atol=1e-9, err_msg=n)
