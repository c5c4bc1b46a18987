"""What three importers that cannot be installed here do with the FMUs, reproduced with fmpy's
low-level API: PyFMI's Master (outputs read inside Initialization Mode and exchanged before the
first step, then a Jacobi loop), the FMU Compliance Checker (time advanced as t += h), and a
model-exchange importer that builds a Jacobian from the declared dependencies with legal calls
only (PyFMI's FMI 3 side, CVODE). docs/fmu.md says what each importer meets."""

import xml.etree.ElementTree as ET
import zipfile
from ctypes import c_double

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Model  # noqa: E402
from fmpy.fmi3 import FMU3Model  # noqa: E402

import quadsmc as q  # noqa: E402
from test_fmu import STATE, CoSimulation, open_fmu2  # noqa: E402

REFERENCE = ["ref.position[0]", "ref.position[1]", "ref.position[2]", "ref.velocity[0]", "ref.velocity[1]",
             "ref.velocity[2]", "ref.acceleration[0]", "ref.acceleration[1]", "ref.acceleration[2]", "ref.yaw",
             "ref.yaw_rate", "ref.yaw_acceleration"]
U = ["U1", "U2", "U3", "U4"]


def reference_at(scenario, t):
    r = scenario.reference.evaluate(t)
    return list(r["position"]) + list(r["velocity"]) + list(r["acceleration"]) + [r["yaw"], r["yaw_rate"],
                                                                                  r["yaw_acceleration"]]


# ------------------------------------------------------------------------------------------------
# PyFMI's Master: values exchanged inside Initialization Mode

@pytest.mark.parametrize("name", ["controller", "closed_loop"])
def test_outputs_read_in_initialization_mode_are_the_initial_outputs(tmp_path, name):
    """After its inputs are set, an output read in Initialization Mode is the value the FMU
    publishes when initialization ends (the InitialUnknowns declare that dependency)."""
    fmu, vr, logs = open_fmu2(name, tmp_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    if name == "controller":  # hovering 0.2 m below the spiral's start: U1 is far from 0
        fmu.setReal([vr[f"state.{n}"] for n in STATE], [0.0, 0.0, -0.2] + [0.0] * 9)
        fmu.setReal([vr[n] for n in REFERENCE], reference_at(q.Scenario.paper(), 0.0))
    inside = fmu.getReal([vr[n] for n in U + ["omega1"]])
    fmu.exitInitializationMode()
    after = fmu.getReal([vr[n] for n in U + ["omega1"]])
    assert inside[0] > 1.0, inside  # thrust close to the weight or above, not the start value 0
    assert inside == after
    fmu.terminate()
    fmu.freeInstance()


def test_initial_outputs_follow_parameters_set_in_initialization_mode(tmp_path):
    """The plant's state outputs in Initialization Mode are its initial_state parameters, and a
    controller gain set there changes the controller's initial command."""
    plant, pv, _ = open_fmu2("plant", tmp_path, "p")
    plant.setupExperiment(startTime=0.0)
    plant.enterInitializationMode()
    plant.setReal([pv["initial_state.z"], pv["initial_state.phi"]], [1.5, 0.1])
    assert plant.getReal([pv["z"], pv["phi"]]) == [1.5, 0.1]
    ctl, cv, _ = open_fmu2("controller", tmp_path, "c")
    ctl.setupExperiment(startTime=0.0)
    ctl.enterInitializationMode()
    ctl.setReal([cv[f"state.{n}"] for n in STATE], [0.0, 0.0, -0.2] + [0.0] * 9)
    before = ctl.getReal([cv["U1"]])[0]
    ctl.setReal([cv["position.gftsmc.k1[2]"]], [2.0 * ctl.getReal([cv["position.gftsmc.k1[2]"]])[0]])
    assert ctl.getReal([cv["U1"]])[0] != before


def test_invalid_parameters_make_an_initialization_mode_read_a_clear_error(tmp_path):
    """A law exponent the controller refuses (the variable table has no range for the law gains,
    the controller's validation does): the read fails and the log names the parameter."""
    fmu, vr, logs = open_fmu2("controller", tmp_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["position.gftsmc.gamma2[0]"]], [1.5])
    status = fmu.dll.fmi2GetReal(fmu.component, (fmpy.fmi2.fmi2ValueReference * 1)(vr["U1"]), 1, (c_double * 1)())
    assert status == 3
    assert any("initialization mode" in m and "position.gftsmc.gamma2[0]" in m for _, m in logs.messages), logs.messages


def test_a_controller_option_outside_its_described_interval_is_refused_when_set(tmp_path):
    """The controller's options carry their interval from the one description into the variable
    table: a tilt limit of 2 rad is refused by fmi2SetReal itself, with the range in the log."""
    fmu, vr, logs = open_fmu2("controller", tmp_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for value in (2.0, 1.5):  # 1.5 itself is outside: the interval is open there
        status = fmu.dll.fmi2SetReal(fmu.component, (fmpy.fmi2.fmi2ValueReference * 1)(vr["controller.max_tilt"]), 1,
                                     (c_double * 1)(value))
        assert status == 3
        assert any(m == f"'controller.max_tilt' must be in (0, 1.5) rad (got {value:g})" for _, m in logs.messages), logs.messages
    status = fmu.dll.fmi2SetReal(fmu.component, (fmpy.fmi2.fmi2ValueReference * 1)(vr["controller.max_tilt"]), 1,
                                 (c_double * 1)(1.4))
    assert status == 0  # inside: accepted


class PyFMIMaster(CoSimulation):
    """Controller and plant connected the way PyFMI's Master runs them: both enter
    Initialization Mode, the plant's outputs are read there and set on the controller, the
    controller's outputs are read there and set on the plant, initialization ends; then each
    step steps both FMUs and exchanges the values at its end (Jacobi), so the plant's first step
    runs on the command exchanged inside Initialization Mode."""

    def __init__(self, tmp_path, tag, h=1e-3):
        self.plant, self.pv, _ = open_fmu2("plant", tmp_path, f"plant{tag}")
        self.ctl, self.cv, _ = open_fmu2("controller", tmp_path, f"ctl{tag}")
        self.h, self.scenario = h, q.Scenario.paper()
        pv, cv = self.pv, self.cv
        self.sv = [pv[n] for n in STATE]
        self.er = [pv[f"euler_rate[{i}]"] for i in range(3)]
        self.cin = [cv[f"state.{n}"] for n in STATE]
        self.ref_in = [cv[n] for n in REFERENCE]
        self.U_out = [cv[n] for n in U]
        self.U_in = [pv[n] for n in U]
        self.d_in = [pv[f"disturbance.{n}"] for n in ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")]
        for f in (self.plant, self.ctl):
            f.setupExperiment(startTime=0.0)
        self.ctl.setReal([cv["dt"]], [h])
        for f in (self.plant, self.ctl):
            f.enterInitializationMode()
        self.ctl.setReal(self.ref_in, reference_at(self.scenario, 0.0))  # the outside signal at the start
        self.ctl.setReal(self.cin, list(self.measured()))  # the exchange inside initialization
        self.plant.setReal(self.U_in, self.ctl.getReal(self.U_out))
        for f in (self.plant, self.ctl):
            f.exitInitializationMode()

    def run(self, duration):
        h, n = self.h, int(round(duration / self.h))
        states = []
        for k in range(n + 1):
            t = k * h
            states.append(self.measured())
            if k == n:
                break
            # the signals from outside the two FMUs for [t, t + h): reference and wind
            self.ctl.setReal(self.ref_in, reference_at(self.scenario, t))
            self.plant.setReal(self.d_in, list(self.scenario.disturbance.evaluate(t)))
            self.plant.doStep(t, h)
            self.ctl.doStep(t, h)
            # the exchange at t + h: every output read, then every connected input set
            x, U_now = self.measured(), self.ctl.getReal(self.U_out)
            self.ctl.setReal(self.cin, list(x))
            self.plant.setReal(self.U_in, list(U_now))
        return np.array(states)


def test_pyfmi_style_master_is_the_predicted_jacobi_loop(tmp_path):
    """docs/fmu.md's prediction for a Jacobi master: the loop with the command one communication
    step late, bit for bit, whether the first values are exchanged inside Initialization Mode
    (PyFMI) or set before initialization ends (the other masters of tests/fmu/test_fmu.py)."""
    pyfmi = PyFMIMaster(tmp_path, "m").run(0.5)
    predicted = CoSimulation(tmp_path, "j").run("jacobi", 0.5)
    np.testing.assert_array_equal(pyfmi, predicted)
    assert pyfmi[1, 2] > -1e-6  # no free fall in the first step: z stays near 0


# ------------------------------------------------------------------------------------------------
# The FMU Compliance Checker: time advanced as t += h

def test_accumulated_communication_points_stay_on_the_sample_grid(tmp_path):
    """t += h over 10^4 steps of 1 ms drifts up to ~1e-12 s off the grid; every communication
    point still reports the sample it lies on: state, U and rotor speeds as quadsmc.simulate
    (scalar engine) gives them at the same instants."""
    ref = q.simulate(q.Scenario.paper(), q.default_controller("gftsmc"), log_every=10, engine="scalar")
    fmu, vr, _ = open_fmu2("closed_loop", tmp_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    names = ["x", "y", "z"] + U + ["omega1", "omega2", "omega3", "omega4"]
    refs = [vr[n] for n in names]
    expected = np.column_stack([ref.state[:, :3], ref.U, ref.omega])
    t, h = 0.0, 1e-3
    drift, rows = 0.0, [fmu.getReal(refs)]
    for k in range(10_000):
        fmu.doStep(t, h)
        t += h
        drift = max(drift, abs(t - (k + 1) * h))
        rows.append(fmu.getReal(refs))
    got = np.array(rows)
    assert drift > 1e-14  # the accumulation really drifted
    assert len(got) == len(expected)
    for j, n in enumerate(names):
        np.testing.assert_allclose(got[:, j], expected[:, j], rtol=0, atol=1e-9, err_msg=n)
    fmu.terminate()
    fmu.freeInstance()


def test_controller_under_accumulated_time_equals_exact_time(tmp_path):
    """The controller FMU makes its updates at j*dt whichever way the master forms t."""

    def run(accumulate):
        ctl, cv, _ = open_fmu2("controller", tmp_path, f"c{accumulate}")
        ctl.setReal([cv["dt"]], [1e-3])
        ctl.setupExperiment(startTime=0.0)
        ctl.enterInitializationMode()
        ctl.exitInitializationMode()
        t, out = 0.0, []
        for k in range(3000):
            x = [0.01 * np.sin(1e-3 * k)] * 3 + [0.0] * 9
            ctl.setReal([cv[f"state.{n}"] for n in STATE], x)
            ctl.doStep(t if accumulate else k * 1e-3, 1e-3)
            t += 1e-3
            out.append(ctl.getReal([cv[n] for n in U]))
        return np.array(out)

    np.testing.assert_array_equal(run(True), run(False))


# ------------------------------------------------------------------------------------------------
# Model exchange: dependencies and a finite-difference Jacobian through the legal calls

def derivative_structure(version):
    """{derivative name: set of state and input names it is declared to depend on}."""
    md = read_model_description(str(q.fmu.path("plant", version)))
    structure = {}
    for u in md.derivatives:
        assert u.dependencies is not None, f"{u.variable.name} declares no dependencies (read as 'depends on all')"
        structure[u.variable.name] = {v.name for v in u.dependencies}
    return md, structure


def open_me(version, tmp_path, tag, plant_model):
    path = str(q.fmu.path("plant", version))
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    cls = FMU2Model if version == 2 else FMU3Model
    fmu = cls(guid=md.guid, unzipDirectory=extract(path, str(tmp_path / tag)), modelIdentifier=md.modelExchange.modelIdentifier,
              instanceName=tag)
    set_real = fmu.setReal if version == 2 else fmu.setFloat64
    if version == 2:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.instantiate()
        fmu.enterInitializationMode(startTime=0.0)
    # an asymmetric vehicle with rotor inertia, so that no coupling vanishes by symmetry
    # and with both air drags, so that the accelerations read the velocities and the air's velocity
    set_real([vr["vehicle.Ixx"], vr["vehicle.Iyy"], vr["vehicle.Izz"], vr["vehicle.rotor_inertia"], vr["vehicle.arm_length"],
              vr["vehicle.air_drag_linear"], vr["vehicle.air_drag_quadratic"]],
             [6.1e-3, 8.3e-3, 1.4e-2, 9e-5, 0.21, 0.15, 0.02])
    (fmu.setInteger if version == 2 else fmu.setInt32)([vr["plant_index"]], [plant_model])
    fmu.exitInitializationMode()
    if version == 2:
        fmu.enterContinuousTimeMode()
    else:
        fmu.enterContinuousTimeMode()
    return fmu, vr, set_real


INPUTS = U + [f"disturbance.{n}" for n in ("d_x", "d_y", "d_z", "d_phi", "d_theta", "d_psi")] + \
    [f"air_velocity.{a}" for a in "xyz"]


def jacobian(version, tmp_path, plant_model, seed):
    """d(der)/d(state, input) by central differences, states through SetContinuousStates and
    inputs through SetReal/SetFloat64 (the calls Continuous-Time Mode allows)."""
    fmu, vr, set_real = open_me(version, tmp_path, f"me{version}{plant_model}{seed}", plant_model)
    rng = np.random.default_rng(seed)
    x0 = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.4, 0.4, 3), rng.uniform(-1, 1, 3), rng.uniform(-2, 2, 3)])
    u0 = np.concatenate([[rng.uniform(4, 9)], rng.uniform(-0.3, 0.3, 2), [rng.uniform(-0.02, 0.02)], rng.uniform(-1, 1, 6),
                         rng.uniform(-3, 3, 3)])
    inputs = [vr[n] for n in INPUTS]

    def f(x, u):
        fmu.setContinuousStates((c_double * 12)(*x), 12)
        set_real(inputs, list(u))
        dx = (c_double * 12)()
        fmu.getDerivatives(dx, 12) if version == 2 else fmu.getContinuousStateDerivatives(dx, 12)
        return np.array(dx)

    cols = []
    for j in range(12 + len(INPUTS)):
        h = 1e-6
        e = np.zeros(12 + len(INPUTS))
        e[j] = h
        plus = f(x0 + e[:12], u0 + e[12:])
        minus = f(x0 - e[:12], u0 - e[12:])
        cols.append((plus - minus) / (2 * h))
    fmu.terminate()
    fmu.freeInstance()
    return np.column_stack(cols)


@pytest.mark.parametrize("version", [2, 3])
def test_declared_derivative_dependencies_match_a_finite_difference_jacobian(version, tmp_path):
    """Each derivative lists exactly what it reads: an entry outside its dependencies is zero
    for both plant models at random states and inputs, and every listed entry is non-zero for
    at least one of them (nothing listed that has no effect)."""
    md, structure = derivative_structure(version)
    names = STATE + INPUTS
    der_names = [f"der({n})" for n in STATE]
    assert set(structure) == set(der_names)
    seen = np.zeros((12, len(names)), dtype=bool)
    for plant_model in (0, 1):
        for seed in (0, 1):
            J = jacobian(version, tmp_path, plant_model, seed)
            for i, d in enumerate(der_names):
                for j, n in enumerate(names):
                    if n not in structure[d]:
                        assert abs(J[i, j]) < 1e-9, f"{d} reads {n} (dJ = {J[i, j]:.3g}) but does not declare it"
                    elif abs(J[i, j]) > 1e-9:
                        seen[i, j] = True
    for i, d in enumerate(der_names):
        for j, n in enumerate(names):
            if n in structure[d]:
                assert seen[i, j], f"{d} declares {n} but never depends on it"


@pytest.mark.parametrize("version", [2, 3])
def test_state_outputs_declare_their_states_in_model_exchange(version):
    md = read_model_description(str(q.fmu.path("plant", version)))
    deps = {u.variable.name: {v.name for v in u.dependencies} for u in md.outputs}
    for n in STATE:
        assert deps[n] == {n}
    assert deps["omega1"] == set(U)
    assert deps["euler_rate[1]"] == {"phi", "r2", "r3"}
    assert deps["status"] == set()


@pytest.mark.parametrize("name", ["closed_loop", "controller", "plant"])
@pytest.mark.parametrize("version", [2, 3])
def test_default_experiment_gives_a_tolerance(name, version):
    with zipfile.ZipFile(q.fmu.path(name, version)) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    assert float(root.find("DefaultExperiment").get("tolerance")) == 1e-8
