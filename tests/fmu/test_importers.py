"""The FMUs under two more importers from PyPI: ecospy (FMI 2 and 3) and libcosimpy (FMI 2; it
must not be handed an FMI 3 FMU). Each runs the closed-loop FMU, compared with
quadsmc.simulate, and the controller + plant co-simulation, compared with what the controller's
sampled semantics predict for the importer's master (docs/design.md#fmu-semantics): both step their FMUs
in parallel and exchange values between steps, a Jacobi master, so they must equal the Jacobi
master of tests/fmu/test_fmu.py bit for bit. The controller is chosen through its Integer alias,
since neither importer sets enumerations."""

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

import quadsmc as q
from test_fmu import STATE, CoSimulation

REQUIRED = os.environ.get("QUADSMC_REQUIRE_IMPORTERS") == "1"  # .ci/run installs both and sets it


def importer(module):
    try:
        return __import__(module, fromlist=["_"])
    except (ImportError, OSError) as e:  # ecospy needs libtbb.so.12 (Debian libtbb12)
        if REQUIRED:
            raise
        pytest.skip(f"{module} is not usable here: {e}")


HOVER = q.Scenario.paper().replace(reference=q.Reference(kind="hover", center=[0.0, 0.0, 1.0], yaw=0.0))
HOVER = HOVER.replace(disturbance=HOVER.disturbance.replace(enabled=False))
STEPS = 500  # 0.5 s at h = 1 ms


def predicted_jacobi():
    """Positions after every step of a Jacobi master over the FMI 2 controller (SMC) and plant."""
    states = CoSimulation(Path(tempfile.mkdtemp()), "j", scenario=HOVER, integers={"controller_index": 2}).run(
        "jacobi", STEPS * 1e-3)
    return states[1:, :3]


def reference_of_closed_loop(duration):
    return q.simulate(q.Scenario.paper().replace(duration=duration), engine="scalar").state[-1]  # the FMU's engine


@pytest.mark.parametrize("version", [2, 3])
def test_ecospy_runs_the_closed_loop_and_the_co_simulation(version):
    eco = importer("ecospy")
    structure = eco.EcosSimulationStructure()
    structure.add_model("cl", str(q.fmu.path("closed_loop", version)))
    sim = eco.EcosSimulation(structure=structure, step_size=1e-3)
    sim.init()
    sim.step_until(2.0)
    x = [sim.get_real(f"cl::{n}") for n in ("x", "y", "z")]
    sim.terminate()
    sim.free()
    np.testing.assert_allclose(x, reference_of_closed_loop(2.0)[:3], rtol=0, atol=1e-9)

    structure = eco.EcosSimulationStructure()
    structure.add_model("ctl", str(q.fmu.path("controller", version)))
    structure.add_model("plant", str(q.fmu.path("plant", version)))
    for i, n in enumerate(STATE):
        structure.make_real_connection(f"plant::{n}" if i < 9 else f"plant::euler_rate[{i - 9}]", f"ctl::state.{n}")
    for i in range(1, 5):
        structure.make_real_connection(f"ctl::U{i}", f"plant::U{i}")
    structure.add_parameter_set("init", {"ctl::dt": 1e-3, "ctl::controller_index": 2, "ctl::ref.position[2]": 1.0})
    sim = eco.EcosSimulation(structure=structure, step_size=1e-3)
    sim.init(parameter_set="init")
    positions = []
    for _ in range(STEPS):
        sim.step()
        positions.append([sim.get_real(f"plant::{n}") for n in ("x", "y", "z")])
    sim.terminate()
    sim.free()
    np.testing.assert_array_equal(np.array(positions), predicted_jacobi())
    assert positions[-1][2] > 0.1  # it took off towards the hover point


def test_libcosimpy_runs_the_closed_loop_and_the_co_simulation():
    importer("libcosimpy")
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    vrs = lambda name: {v.name: v.valueReference for v in read_model_description(str(q.fmu.path(name))).modelVariables}  # noqa: E731
    step = int(1e6)  # 1 ms in nanoseconds

    ex = CosimExecution.from_step_size(step)
    cl = ex.add_local_slave(CosimLocalSlave(fmu_path=str(q.fmu.path("closed_loop")), instance_name="cl"))
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    ex.simulate_until(int(2e9))
    v = vrs("closed_loop")
    x = observer.last_real_values(cl, [v["x"], v["y"], v["z"]])
    np.testing.assert_allclose(x, reference_of_closed_loop(2.0)[:3], rtol=0, atol=1e-9)

    ex = CosimExecution.from_step_size(step)
    c = ex.add_local_slave(CosimLocalSlave(fmu_path=str(q.fmu.path("controller")), instance_name="ctl"))
    p = ex.add_local_slave(CosimLocalSlave(fmu_path=str(q.fmu.path("plant")), instance_name="plant"))
    cv, pv = vrs("controller"), vrs("plant")
    for i, n in enumerate(STATE):
        ex.connect_real_variables(p, pv[n] if i < 9 else pv[f"euler_rate[{i - 9}]"], c, cv[f"state.{n}"])
    for i in range(1, 5):
        ex.connect_real_variables(c, cv[f"U{i}"], p, pv[f"U{i}"])
    ex.real_initial_value(c, cv["dt"], 1e-3)
    ex.integer_initial_value(c, cv["controller_index"], 2)
    ex.real_initial_value(c, cv["ref.position[2]"], 1.0)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    positions = []
    for _ in range(STEPS):
        ex.step(1)
        positions.append(observer.last_real_values(p, [pv["x"], pv["y"], pv["z"]]))
    np.testing.assert_array_equal(np.array(positions), predicted_jacobi())
