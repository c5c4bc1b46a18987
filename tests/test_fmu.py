"""The co-simulation FMUs, driven by fmpy: conformance, agreement with quadsmc.simulate, a
plant + controller master loop, FMI 3 vs FMI 2, the FMI rules, and FMU state."""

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

ALL = [("closed_loop", 2), ("controller", 2), ("plant", 2), ("closed_loop", 3)]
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
    ref = q.simulate(q.Scenario.paper(), q.default_controller("gftsmc"), log_every=10)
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
    ref = q.simulate(q.Scenario.paper().replace(plant="rigid_body", duration=6.0), ctl, log_every=10)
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


def test_plant_and_controller_fmus_in_a_master_loop_reproduce_the_closed_loop(tmp_path):
    """With the controller updated every communication step h = 1 ms and the plant integrating
    10 internal steps of 1e-4 s, the co-simulation is the closed loop with control_every = 10,
    to round-off. Against control_every = 1 the difference is the command held for h instead of
    dt, a zero-order-hold error of order h: it must shrink at least in proportion to h (checked
    with h halved, where the co-simulation equals control_every = 5)."""
    plant, pv, _ = open_fmu2("plant", tmp_path, "plant")
    ctl, cv, _ = open_fmu2("controller", tmp_path, "ctl")
    h = 1e-3
    ctl.setReal([cv["dt"]], [h])
    start(plant)
    start(ctl)
    scenario = q.Scenario.paper().replace(duration=6.0)
    dist, reference = scenario.disturbance, scenario.reference
    sv = [pv[n] for n in STATE]
    er = [pv[f"euler_rate[{i}]"] for i in range(3)]
    cin = [cv[f"state.{n}"] for n in STATE]
    ref_in = [cv[f"ref.position[{i}]"] for i in range(3)] + [cv[f"ref.velocity[{i}]"] for i in range(3)] + \
             [cv[f"ref.acceleration[{i}]"] for i in range(3)] + [cv["ref.yaw"], cv["ref.yaw_rate"], cv["ref.yaw_acceleration"]]
    U_out = [cv[f"U{i}"] for i in range(1, 5)]
    U_in = [pv[f"U{i}"] for i in range(1, 5)]
    d_in = [pv[f"disturbance.{n}"] for n in ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")]
    states = []
    n = int(round(6.0 / h))
    for k in range(n + 1):
        t = k * h
        x = np.array(plant.getReal(sv))
        x[9:12] = plant.getReal(er)
        states.append(x.copy())
        if k == n:
            break
        r = reference.evaluate(t)
        ctl.setReal(cin, list(x))
        ctl.setReal(ref_in, list(r["position"]) + list(r["velocity"]) + list(r["acceleration"])
                    + [r["yaw"], r["yaw_rate"], r["yaw_acceleration"]])
        plant.setReal(U_in, ctl.getReal(U_out))
        plant.setReal(d_in, list(dist.evaluate(t)))
        plant.doStep(t, h)
        ctl.doStep(t, h)
    states = np.array(states)
    same = q.simulate(scenario.replace(control_every=10), q.default_controller("gftsmc"), log_every=10)
    np.testing.assert_allclose(states[:, :9], same.state[:, :9], atol=1e-9)
    every_step = q.simulate(scenario, q.default_controller("gftsmc"), log_every=10).state[:, :3]
    half = q.simulate(scenario.replace(control_every=5), q.default_controller("gftsmc"), log_every=10).state[:, :3]
    err_h = np.max(np.abs(states[:, :3] - every_step))
    err_half = np.max(np.abs(half - every_step))
    assert 0 < err_half and err_h / err_half >= 1.8, (err_h, err_half)
    for f in (plant, ctl):
        f.terminate()
        f.freeInstance()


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
    assert st == 3 and "gamma2[0] must be in (0, 1)" in msg
    fmu.reset()  # back to start values
    start(fmu)
    st, msg = status("fmi2DoStep", c_double(0.5), c_double(1e-3), c_int(1))
    assert st == 3 and "does not match the FMU time" in msg
    st, msg = status("fmi2DoStep", c_double(0.0), c_double(0.0), c_int(1))
    assert st == 3 and "must be finite and > 0" in msg
    st, msg = status("fmi2DoStep", c_double(0.0), c_double(1.5e-4), c_int(1))
    assert st == 3 and "not a whole multiple" in msg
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
    solo = q.simulate(q.Scenario.paper().replace(duration=0.5), q.default_controller("gftsmc"))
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
        fmu.setInt64([vr["controller"]], [7])
    assert any("must be an integer in [0, 3]" in m for m in msgs)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 1e-3)
    assert fmu.getFloat64([vr["time"]])[0] == pytest.approx(1e-3)
    fmu.terminate()
    fmu.freeInstance()


def test_documented_variable_tables_are_generated_from_the_fmu():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    full = (root / "docs" / "fmu_closed_loop_variables.md").read_text().strip()
    assert full == q.fmu.variables_markdown("closed_loop").strip()
    assert q.fmu.variables_markdown("closed_loop", ("input", "output")).strip() in (root / "docs" / "fmu.md").read_text()


def test_fmu_path_and_export(tmp_path):
    with pytest.raises(ValueError, match="name must be one of"):
        q.fmu.path("drone")
    with pytest.raises(ValueError, match="FMI 3 is available for closed_loop"):
        q.fmu.path("plant", fmi_version=3)
    copied = q.fmu.export(tmp_path / "fmus")
    assert sorted(p.name for p in copied) == ["quadsmc_closed_loop.fmu", "quadsmc_closed_loop_fmi3.fmu",
                                              "quadsmc_controller.fmu", "quadsmc_plant.fmu"]
    assert all(p.read_bytes() == q.fmu.path(*{"quadsmc_closed_loop.fmu": ("closed_loop", 2),
                                               "quadsmc_closed_loop_fmi3.fmu": ("closed_loop", 3),
                                               "quadsmc_controller.fmu": ("controller", 2),
                                               "quadsmc_plant.fmu": ("plant", 2)}[p.name]).read_bytes() for p in copied)


def test_enumeration_names_become_the_numbers_fmpy_takes():
    enums = q.fmu.enumerations("closed_loop")
    assert enums["controller"] == {"gftsmc": 0, "ntsmc": 1, "smc": 2, "pid": 3}
    assert enums["plant"] == {"paper": 0, "rigid_body": 1}
    assert enums["gftsmc.reaching"] == {"paper": 0, "saturated": 1}
    assert q.fmu.start_values({"controller": "smc", "plant": "rigid_body", "dt": 1e-4}) == \
        {"controller": 2, "plant": 1, "dt": 1e-4}
    with pytest.raises(ValueError, match="controller must be one of gftsmc, ntsmc, smc, pid"):
        q.fmu.start_values({"controller": "lqr"})
    assert "Enumeration (0 = gftsmc, 1 = ntsmc, 2 = smc, 3 = pid)" in q.fmu.variables_markdown("closed_loop")


def test_saturated_reaching_law_through_the_fmu_matches_simulate():
    import fmpy

    sc = q.Scenario.paper().replace(duration=1.0)
    ctl = q.default_controller("gftsmc")
    sat = ctl.replace(position=ctl.position.replace(reaching="saturated"),
                      attitude=ctl.attitude.replace(reaching="saturated"))
    direct = q.simulate(sc, sat, log_every=10)
    res = fmpy.simulate_fmu(str(q.fmu.path("closed_loop")), stop_time=1.0, output_interval=1e-3,
                            start_values=q.fmu.start_values({"gftsmc.reaching": "saturated"}), output=["x", "y"])
    np.testing.assert_allclose(res["x"][-1], direct.state[-1, 0], rtol=1e-9, atol=1e-12)
    other = q.simulate(sc, ctl, log_every=10)
    assert abs(other.state[-1, 1] - direct.state[-1, 1]) > 1e-6  # the option changes the run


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
    direct = q.simulate(sc, q.default_controller("gftsmc"), log_every=10)
    assert res["x"][-1] == pytest.approx(direct.state[-1, 0], rel=1e-9, abs=1e-12)
