"""A user's own controller (quadsmc.user) in simulate, compare, montecarlo and sweep: the library's
closed loop with a Python update(t, state, reference) -> U. A user controller that is the built-in
law stepped by hand flies exactly what the built-in one flies; its errors are one-line messages
that name the call and its time; a study keeps the runs that finished."""

import numpy as np
import pytest

import quadsmc as q

SHORT = q.Scenario.paper().replace(duration=1.5, disturbance=q.Scenario.paper().disturbance.replace(t_on=0.8))


class SteppedSMC:
    """The built-in SMC (the ideal-loop robust set: the law without an observer) stepped through
    FlightController: a user controller whose answer is known."""

    name = "stepped_smc"

    def __init__(self, dt, model=None):
        self.dt, self.model = dt, model
        self.reset()

    def reset(self):
        self.fc = q.FlightController(q.default_controller("smc", "robust"), model=self.model)

    def update(self, t, state, reference):
        return self.fc.update(state, reference, dt=self.dt)["U"]

    def __repr__(self):
        return f"SteppedSMC(dt={self.dt})"


def test_a_user_controller_flies_what_the_built_in_law_flies_bit_for_bit():
    ours = q.simulate(SHORT, SteppedSMC(SHORT.dt, SHORT.vehicle), log_every=1)
    ref = q.simulate(SHORT, q.default_controller("smc", "robust"), log_every=1, engine="scalar")
    assert ours.engine == "scalar (Python controller)" and ours.controller == "stepped_smc"
    np.testing.assert_array_equal(ours.state, ref.state)
    np.testing.assert_array_equal(ours.U, ref.U)
    # every metric but the count of the built-in inversion's tilt limit, which a user controller
    # does not report (0)
    assert ours.metrics["tilt_limited_steps"] == 0 < ref.metrics["tilt_limited_steps"]
    assert {k: v for k, v in ours.metrics.items() if k != "tilt_limited_steps"} == \
        {k: v for k, v in ref.metrics.items() if k != "tilt_limited_steps"}


def test_compare_takes_user_controllers_beside_the_built_in_ones():
    res = q.compare(SHORT, {"smc": q.default_controller("smc", "robust"), "mine": SteppedSMC(SHORT.dt, SHORT.vehicle)})
    assert set(res) == {"smc", "mine"}
    assert res["mine"]["max_disturbance_error"] == pytest.approx(res["smc"]["max_disturbance_error"], rel=1e-12)


def test_a_monte_carlo_with_a_user_controller_keeps_the_nominal_model_like_the_built_in_one():
    """The plant varies per draw; both controllers keep the nominal vehicle (the user's by
    construction, its mixer through UserController.model = None -> the scenario's vehicle)."""
    ctls = {"smc": q.default_controller("smc", "robust"), "mine": SteppedSMC(SHORT.dt, SHORT.vehicle)}
    df = q.montecarlo(SHORT, ctls, n=3, seed=5, progress=False, engine="scalar")
    cols = [c for c in df.columns if c.startswith(("settling_time", "max_disturbance_error", "itae"))]
    a, b = df[df.controller == "smc"], df[df.controller == "mine"]
    assert len(a) == len(b) == 3
    np.testing.assert_allclose(b[cols].to_numpy(float), a[cols].to_numpy(float), rtol=1e-12, atol=1e-15)
    assert set(df[df.controller == "mine"].engine) == {"scalar (Python controller)"}


def test_a_sweep_runs_user_controllers_on_scenario_keys_and_says_where_a_law_key_does_not_apply():
    ctls = {"smc": q.default_controller("smc", "robust"), "mine": SteppedSMC(SHORT.dt, SHORT.vehicle)}
    df = q.sweep(SHORT, {"disturbance.sigma_position": [0.0, 0.3], "position.phi": [0.2]}, controllers=ctls, progress=False)
    assert len(df) == 4
    assert set(df[df.controller == "mine"].not_applied) == {"position.phi"}
    with pytest.raises(ValueError, match="user controller, which has no options"):
        q.sweep(SHORT, {"controller.max_tilt": [0.3]}, controllers={"mine": SteppedSMC(SHORT.dt)}, progress=False)


class Failing:
    def __init__(self, kind, after=0.5):
        self.kind_, self.after = kind, after

    def update(self, t, state, reference):
        if t >= self.after:
            if self.kind_ == "raise":
                raise RuntimeError("sensor timeout")
            if self.kind_ == "shape":
                return np.zeros((2, 2))
            if self.kind_ == "nan":
                return [np.nan, 0.0, 0.0, 0.0]
        return [0.65 * 9.81, 0.0, 0.0, 0.0]


@pytest.mark.parametrize("kind,needle", [
    ("raise", r"controller\.update\(t=0\.5 s\) raised RuntimeError: sensor timeout$"),
    ("shape", r"controller\.update\(t=0\.5 s\) returned shape \(2, 2\); it must return U1\.\.U4, shape \(4,\)"),
    ("nan", r"controller\.update\(t=0\.5 s\) returned a non-finite command"),
])
def test_user_errors_are_one_line_value_errors_naming_the_call_and_its_time(kind, needle):
    with pytest.raises(ValueError, match=needle):
        q.simulate(SHORT, Failing(kind))


def test_a_user_controller_is_refused_on_a_simd_engine_and_without_update():
    with pytest.raises(ValueError, match="runs on the scalar engine, at Python speed"):
        q.simulate(SHORT, Failing("raise"), engine="avx2")
    with pytest.raises(ValueError, match=r"update\(t, state, reference\) -> U \(got object\)"):
        q.simulate(SHORT, object())


class FailsOnRun:
    """Fails during its third run (runs are counted by reset)."""

    def __init__(self):
        self.runs = 0

    def reset(self):
        self.runs += 1

    def update(self, t, state, reference):
        if self.runs == 3 and t > 0.2:
            raise ValueError("third run")
        return [0.65 * 9.81, 0.0, 0.0, 0.0]

    def __repr__(self):
        return "FailsOnRun()"


def test_a_study_keeps_the_runs_that_finished_before_a_user_error(tmp_path):
    out = tmp_path / "mc.sqlite"
    with pytest.raises(ValueError, match=r"run \d+: controller\.update\(t=0\.2\d* s\) raised ValueError: third run \(\d+ finished"):
        q.montecarlo(SHORT, {"pid": q.default_controller("pid"), "mine": FailsOnRun()}, n=4, seed=1, progress=False,
                     out=out, chunk_size=2)
    import sqlite3

    done = {i for (i,) in sqlite3.connect(str(out)).execute("SELECT idx FROM runs")}
    # chunks of two runs (pid, mine) per draw: draws 0 and 1 finished; in draw 2 pid finished
    assert {0, 1, 2, 3, 4} <= done and 5 not in done


class TunableSMC(SteppedSMC):
    """SteppedSMC with its position loop's c and k declared for the tuner."""

    name = "tunable_smc"
    parameters = {"c": (0.5, 10.0), "k": (0.5, 10.0)}

    def __init__(self, dt, c=2.0, k=2.0):
        self.c, self.k = c, k
        super().__init__(dt, q.Scenario.paper().vehicle)

    def reset(self):
        base = q.default_controller("smc")
        self.fc = q.FlightController(base.replace(position=base.position.replace(c=self.c, k=self.k)), model=self.model)

    def with_parameters(self, c, k):
        return TunableSMC(self.dt, c, k)

    def __repr__(self):
        return f"TunableSMC(dt={self.dt}, c={self.c}, k={self.k})"


def test_the_tuner_tunes_a_user_controller_with_the_same_budget_per_parameter():
    pytest.importorskip("optuna")
    from quadsmc import tune

    sc = SHORT.replace(duration=1.0)
    res = tune.tune(TunableSMC(sc.dt), budget_per_parameter=6, seed=0, workers=1, scenarios=[sc])
    assert res.variant == "tunable_smc" and res.evaluations == 12
    assert isinstance(res.controller, q.UserController) and isinstance(res.controller.law, TunableSMC)
    centre = tune.evaluate(q.UserController(TunableSMC(sc.dt, c=10 ** 0.5 * 0.5 ** 0.5, k=10 ** 0.5 * 0.5 ** 0.5)), [sc])
    assert res.cost <= centre  # the centre is the first candidate
    with pytest.raises(ValueError, match="declares parameters"):
        tune.tune(SteppedSMC(sc.dt), budget_per_parameter=1, scenarios=[sc])
