"""The verdict under uncertainty (quadsmc.robust, docs/methods.md#uncertainty): the uncertainty set and its
checks, reproducible paired draws with the controllers on their nominal model, the verdict's
statistics against hand-made results, the mixer that knows only the model, and the command."""

import json
import math

import numpy as np
import pytest

import quadsmc as q
from quadsmc import robust as R
from quadsmc import scenario_file as sf


@pytest.mark.parametrize("key,value,needle", [
    ("mass", (0.0, 1.1), "mass must be a range [low, high] with 0 < low <= high"),
    ("inertia", (1.2, 0.8), "inertia must be a range"),
    ("noise", (-0.1, 0.2), "noise must be a range [low, high] with 0 <= low <= high (got [-0.1, 0.2])"),
    ("wind", (0.0, math.inf), "wind must be a range"),
    ("motor_time_constant", 0.02, "motor_time_constant must be a range [low, high] of two numbers"),
    ("initial_attitude", (0.0, 1.2), "initial_attitude must be below 1 rad"),
])
def test_an_unphysical_range_is_an_error_naming_the_key_and_the_allowed_range(key, value, needle):
    with pytest.raises(ValueError, match=__import__("re").escape(needle)):
        R.UncertaintySet(**{key: value})


def test_the_uncertainty_section_of_a_scenario_file_round_trips_and_is_checked():
    study = sf.loads('[uncertainty]\nmass = [0.9, 1.1]\nwind = [0.5, 1.5]\n', "u.toml")
    assert study.uncertainty.mass == (0.9, 1.1) and study.uncertainty.wind == (0.5, 1.5)
    assert study.uncertainty.inertia == R.DEFAULT_RANGES["inertia"]
    again = sf.loads(sf.dumps(study), "again.toml")
    assert again.uncertainty == study.uncertainty
    with pytest.raises(sf.ScenarioFileError, match=r"u.toml: \[uncertainty\] unknown key 'weight'"):
        sf.loads('[uncertainty]\nweight = [0.9, 1.1]\n', "u.toml")
    with pytest.raises(sf.ScenarioFileError, match=r"\[uncertainty\] noise must be a range .* \(line 2\)"):
        sf.loads('[uncertainty]\nnoise = [0.3, 0.1]\n', "u.toml")
    assert sf.loads("[vehicle]\nmass = 0.7\n").uncertainty is None


def point(**values):
    """An uncertainty set whose every range is the single value given (or the nominal one)."""
    from quadsmc import uncertainty as U

    neutral = U.SENSING + U.BENCHMARK  # their defaults are their neutral values
    ranges = {k: ((1.0, 1.0) if k in R.FACTORS else R.DEFAULT_RANGES[k] if k in neutral else (0.0, 0.0))
              for k in R.DEFAULT_RANGES}
    ranges.update({k: (v, v) for k, v in values.items()})
    return R.UncertaintySet(**ranges)


def test_a_draw_applies_each_value_where_the_theory_says():
    base = R.robust_scenario()
    d = R.draws(point(mass=1.1, inertia=0.9, thrust_coeff=1.05, wind=1.5, noise=0.3, motor_time_constant=0.02,
                      initial_position=0.04), 3, seed=5, base=base)
    for draw in d:
        sc, v0 = draw.scenario, base.vehicle
        assert sc.vehicle.mass == pytest.approx(1.1 * v0.mass) and sc.vehicle.Izz == pytest.approx(0.9 * v0.Izz)
        assert sc.vehicle.thrust_coeff == pytest.approx(1.05 * v0.thrust_coeff)
        assert np.all(np.abs(sc.disturbance.steady_position) == 1.5)
        assert sc.disturbance.sigma_position == 0.3 and sc.actuators.motor_time_constant == 0.02
        assert sc.actuators.model == "rotors"
        np.testing.assert_allclose(np.abs(np.asarray(sc.initial_state)[:3]), 0.04)
    signs = {tuple(np.sign(dr.scenario.disturbance.steady_position)) for dr in R.draws(point(wind=1.0), 40, seed=1)}
    assert len(signs) > 4  # the wind's sign is drawn per axis


def test_monte_carlo_takes_the_keys_the_verdicts_draws_are_made_of():
    """One uncertainty model: the per-axis wind and the initial offsets that a verdict draw sets
    are Monte Carlo keys too, applied where they belong and nowhere else."""
    from quadsmc import uncertainty as U

    base = q.Scenario.paper()
    sc = U.apply(base, {"steady_wind_z": -0.5, "initial_x": 0.1, "initial_theta": -0.02}, seed=7)
    assert list(sc.disturbance.steady_position) == [1.0, 1.0, -0.5] and sc.disturbance.seed == 7
    x0, b0 = np.asarray(sc.initial_state), np.asarray(base.initial_state)
    assert x0[0] == b0[0] + 0.1 and x0[4] == b0[4] - 0.02 and np.array_equal(np.delete(x0, [0, 4]), np.delete(b0, [0, 4]))
    assert sc.vehicle == base.vehicle
    # scaled first, then one axis set: the order a perturb mapping cannot change
    both = U.apply(base, {"steady_wind_y": 0.25, "steady_wind": 2.0}, seed=0)
    assert list(both.disturbance.steady_position) == [2.0, 0.25, 2.0]
    short = base.replace(duration=2.0, disturbance=q.Disturbance(t_on=1.0))
    t = q.montecarlo(short, {"smc": q.default_controller("smc")}, n=2, perturb={"initial_x": q.Choice([0.3])},
                     progress=False)
    assert list(t["initial_x"]) == [0.3, 0.3]
    # the same run built by hand (the wind starts after the settling window, so no seed matters here)
    x0 = np.asarray(short.initial_state, dtype=float)
    x0[0] += 0.3
    by_hand = q.simulate(short.replace(initial_state=x0), q.default_controller("smc")).metrics["settling_time"]["x"]
    nominal = q.simulate(short, q.default_controller("smc")).metrics["settling_time"]["x"]
    assert list(t["settling_time_x"]) == [by_hand, by_hand] and by_hand != nominal
    with pytest.raises(ValueError, match="unknown key 'initial_w'"):
        q.montecarlo(base, {"smc": q.default_controller("smc")}, n=1, perturb={"initial_w": q.Normal(0.1)})


def test_draws_are_reproducible_paired_and_the_held_out_stream_is_its_own():
    u = R.UncertaintySet()
    a, b = R.held_out(u, 8, seed=3), R.held_out(u, 8, seed=3)
    assert [repr(x.scenario) for x in a] == [repr(x.scenario) for x in b]
    assert [repr(x.scenario) for x in R.held_out(u, 4, seed=3)] == [repr(x.scenario) for x in a[:4]]  # draw i fixed
    train = R.training(u, 8, seed=3)
    assert repr(train[0]) == repr(R.robust_scenario())  # the nominal scenario comes first
    assert not {repr(s) for s in train[1:]} & {repr(x.scenario) for x in a}
    for x in a:
        m = x.values
        assert u.mass[0] <= m["mass"] <= u.mass[1] and 0 <= abs(m["wind_x"]) <= u.wind[1]


def test_the_controllers_keep_the_nominal_model_while_the_plant_varies():
    base = R.robust_scenario()
    ctls = R.nominal_models({"smc": q.default_controller("smc")}, base)
    assert ctls["smc"].model == base.vehicle
    mine = q.default_controller("smc").replace(model=base.vehicle.replace(mass=0.7))
    assert R.nominal_models({"smc": mine}, base)["smc"].model.mass == 0.7  # a model given is kept
    draw = R.draws(point(mass=0.9), 1, base=base)[0]
    res = R.evaluate(ctls, [draw.scenario], workers=1, engine="scalar")["smc"][0]
    direct = q.simulate(draw.scenario, ctls["smc"], log_every=10 ** 6, engine="scalar")
    assert res[list(R.METRICS).index("max_error")] == max(direct.metrics["max_disturbance_error"][c] for c in "xyz")
    light = q.simulate(draw.scenario, q.default_controller("smc"), log_every=10 ** 6, engine="scalar")  # model = plant
    assert light.metrics["mean_disturbance_error"]["z"] != direct.metrics["mean_disturbance_error"]["z"]


def test_the_rotor_mixer_knows_only_the_models_coefficients():
    """docs/theory.md#actuators: with the model's b 10 % above the plant's, the rotors get the speeds
    for the model's b, and the plant receives U1..U3 scaled by b/b_model, U4 by d/d_model."""
    x0 = [0.02, -0.01, -0.03, 0.01, -0.02, 0.45] + [0.0] * 6  # near a hover: a feasible first command
    sc = q.Scenario.paper().replace(actuators=q.Actuators(model="rotors", omega_max=1e4), duration=0.01,
                                    reference=q.Reference(kind="hover"), initial_state=x0)
    model = sc.vehicle.replace(thrust_coeff=1.1 * sc.vehicle.thrust_coeff, drag_coeff=0.8 * sc.vehicle.drag_coeff)
    ctl = q.default_controller("smc", "nominal").replace(model=model)
    r = q.simulate(sc, ctl, log_every=1, engine="scalar")
    cmd = q.FlightController(ctl).update(r.state[0], sc.reference.evaluate(0.0), dt=sc.dt, omega_r=0.0)["U"]
    assert np.all(q.mix(cmd, model) > 0)  # nothing clipped
    np.testing.assert_allclose(r.U[0], cmd * np.array([1 / 1.1, 1 / 1.1, 1 / 1.1, 1 / 0.8]), rtol=1e-12)
    exact = q.simulate(sc, q.default_controller("smc", "nominal").replace(model=sc.vehicle), log_every=1, engine="scalar")
    same = q.simulate(sc, q.default_controller("smc", "nominal"), log_every=1, engine="scalar")
    np.testing.assert_array_equal(exact.U, same.U)  # model = plant: the two mixings cancel exactly


def hand_results(n=40):
    rng = np.random.default_rng(0)
    base = rng.uniform(1.0, 2.0, size=(n, len(R.METRICS)))
    return {"a": base, "b": base + 0.5, "c": base.copy()}


def test_verdict_statistics_against_hand_made_paired_results():
    res = hand_results()
    v = R.verdict(res, resamples=500, seed=1)
    for j, m in enumerate(R.METRICS):
        x = np.sort(res["a"][:, j])
        assert v.median[m]["a"].value == x[int(math.ceil(0.5 * len(x))) - 1]  # the order statistic
        assert v.p90[m]["a"].value == x[int(math.ceil(0.9 * len(x))) - 1]
        s = v.median[m]["a"]
        assert s.low <= s.value <= s.high
        assert v.beats[m][("a", "b")].value == 1.0 and v.beats[m][("a", "b")].low == 1.0  # a better in every draw
        assert v.beats[m][("a", "c")].value == 0.5  # the same values: a tie in every draw
        assert v.winner[m] == "tie (a, c)"  # a beats b for sure, but not c
    v2 = R.verdict({"a": res["a"], "b": res["b"]}, resamples=500)
    assert all(w == "a" for w in v2.winner.values())
    assert json.loads(json.dumps(v2.to_dict()))["metrics"]["tv"]["winner"] == "a"


def test_never_settled_and_diverged_runs_count_as_the_worst_value():
    a = np.ones((10, len(R.METRICS)))
    b = np.ones((10, len(R.METRICS))) * 2
    b[:6, :] = math.inf  # six of ten diverged
    v = R.verdict({"a": a, "b": b}, resamples=200)
    assert math.isinf(v.median["max_error"]["b"].value) and v.p90["max_error"]["b"].value == math.inf
    assert v.winner["max_error"] == "a"
    assert R.run_metrics({"status": "diverged", "metrics": {}})["z_offset"] == math.inf
    with pytest.raises(ValueError, match="at least 2 draws"):
        R.verdict({"a": a[:1]})


def test_curves_cover_both_sweeps_for_every_controller():
    ctls = {"smc": q.default_controller("smc"), "pid": q.default_controller("pid")}
    c = R.curves(ctls, mass_errors=(-0.1, 0.0), wind_magnitudes=(0.0, 1.0), seeds=(0, 1), workers=2)
    assert len(c) == 2 * 2 * 2 and set(c["curve"]) == {"mass", "wind"}
    calm = c[(c["curve"] == "wind") & (c["x"] == 0.0)]
    windy = c[(c["curve"] == "wind") & (c["x"] == 1.0)]
    assert np.all(windy["max_error"].to_numpy() > calm["max_error"].to_numpy())  # more wind, more error


def test_the_robust_command_prints_and_writes_the_verdict(tmp_path, run_quadsmc):
    out = tmp_path / "r"
    p = run_quadsmc("robust", "--draws", "6", "--controllers", "gftsmc,smc", "--resamples", "200", "--no-curves", "--out", out)
    assert p.returncode == 0, p.stderr
    assert "Verdict over 6 held-out draws" in p.stdout and "winner:" in p.stdout
    payload = json.loads((out / "verdict.json").read_text())
    ctls = R.nominal_models({k: q.default_controller(k) for k in ("gftsmc", "smc")}, R.robust_scenario())
    draws = R.held_out(R.UncertaintySet(), 6, 0, R.robust_scenario())
    again = R.verdict(R.evaluate(ctls, [d.scenario for d in draws]), resamples=200, seed=0)
    assert payload["metrics"]["max_error"]["median"]["smc"]["value"] == pytest.approx(
        again.median["max_error"]["smc"].value, rel=1e-9)
    bad = run_quadsmc("robust", "--draws", "1", cwd=tmp_path)
    assert bad.returncode == 2 and "--draws must be >= 2" in bad.stderr and "Traceback" not in bad.stderr


def test_the_risk_measure_counts_the_worst_tenth_twice():
    from quadsmc import tune

    costs = [1.0] * 18 + [5.0, 9.0]  # the worst tenth of 20: the two largest
    assert tune.aggregate(costs, "mean") == pytest.approx(np.mean(costs))
    assert tune.aggregate(costs, "cvar") == pytest.approx(np.mean(costs) + 7.0)
    assert tune.aggregate([2.0, 4.0], "cvar") == pytest.approx(3.0 + 4.0)  # at least one scenario
    assert tune.aggregate([1.0, tune.FAILED], "cvar") == tune.FAILED
    with pytest.raises(ValueError, match="risk must be one of mean, cvar"):
        tune.tune("smc", risk="worst")


def test_with_saturation_the_peak_inputs_are_not_penalised_again():
    from quadsmc import tune

    m = q.simulate(q.Scenario.paper().replace(duration=6.0), q.default_controller("smc"), log_every=10 ** 6).metrics
    hot = dict(m, peak_abs_U=dict(m["peak_abs_U"], U2=10.0))  # twice the 5 N limit
    pen, = tune.scenario_costs([hot], ["ok"], "penalty")
    sat, = tune.scenario_costs([hot], ["ok"], "saturation")
    assert pen - sat == pytest.approx(10.0 * (10.0 / tune.LIMITS["U2"] - 1.0) +
                                      10.0 * sum(max(0.0, m["peak_abs_U"][u] / lim - 1.0) for u, lim in tune.LIMITS.items()
                                                 if u != "U2"))


def test_robust_tuning_candidates_assume_the_nominal_model(monkeypatch):
    from quadsmc import tune

    seen = []
    real = tune.run_many

    def spy(controllers, scenarios, workers, engine="auto", executor=None):
        seen.extend(c.model for c in controllers if c is not None)
        return real(controllers, scenarios, workers, engine, executor)

    monkeypatch.setattr(tune, "run_many", spy)
    rb = R.robust_scenario(q.Scenario.paper().replace(duration=6.0))
    train = R.training(R.UncertaintySet(), 2, 0, rb)
    r = tune.tune("smc", budget_per_parameter=1, seed=0, workers=2, scenarios=train, risk="cvar", limits="saturation",
                  model=rb.vehicle)
    assert seen and all(m == rb.vehicle for m in seen)
    assert r.controller.model is None  # what is written to the defaults carries no model
    assert np.isfinite(r.cost)


def test_the_robust_command_judges_a_tune_json_beside_the_defaults(tmp_path, run_quadsmc):
    from quadsmc import tune

    values = tune.values_from("smc", q.default_controller("smc", "robust"))  # a set without the observer
    (tmp_path / "tune.json").write_text(json.dumps({"variants": {"smc": {"best_seed": 0, "runs": [{"seed": 0, "values": values}]}}}))
    out = tmp_path / "r"
    p = run_quadsmc("robust", "--draws", "4", "--controllers", "smc", "--preset", "robust", "--resamples", "200", "--no-curves", "--tuned",
                    tmp_path / "tune.json", "--out", out)
    assert p.returncode == 0, p.stderr
    m = json.loads((out / "verdict.json").read_text())["metrics"]["max_error"]["median"]
    assert m["smc_tuned"]["value"] == pytest.approx(m["smc"]["value"], rel=1e-12)  # the same parameters: the same runs


def test_a_lead_inside_the_noise_is_a_tie_not_a_win():
    """a beats b in 12 of 20 draws: a share of 0.6 whose 95 % interval still holds one half, so
    the verdict says tie; with 19 of 20 the interval excludes it and a wins."""
    base = np.linspace(1.0, 2.0, 20)[:, None] * np.ones((1, len(R.METRICS)))
    better = np.where(np.arange(20)[:, None] < 12, -0.1, 0.1)
    close = R.verdict({"a": base + better, "b": base}, resamples=2000, seed=3)
    s = close.beats["max_error"][("a", "b")]
    assert s.value == pytest.approx(0.6) and s.low < 0.5 < s.high
    assert close.winner["max_error"] == "tie (a, b)"
    clear = R.verdict({"a": base + np.where(np.arange(20)[:, None] < 19, -0.1, 0.1), "b": base}, resamples=2000, seed=3)
    assert clear.winner["max_error"] == "a"


def test_a_latin_hypercube_puts_one_training_draw_in_every_stratum_of_every_range():
    u = R.UncertaintySet()
    n = 12
    ds = R.draws(u, n, seed=4, stream=R.TRAINING_STREAM, design="lhs")
    checks = {"mass": u.mass, "Ixx": u.inertia, "Izz": u.inertia, "thrust_coeff": u.thrust_coeff,
              "motor_time_constant": u.motor_time_constant, "noise": u.noise}
    for key, (lo, hi) in checks.items():
        strata = sorted(int((d.values[key] - lo) / (hi - lo) * n) for d in ds)
        assert strata == list(range(n)), key  # one draw per stratum: both ends of the range are covered
    for key, (lo, hi) in (("wind_x", u.wind), ("x0", u.initial_position)):
        strata = sorted(int(abs(d.values[key]) / hi * n) for d in ds)
        assert strata == list(range(n)), key  # magnitudes stratified, signs still drawn
    assert len({np.sign(d.values["wind_x"]) for d in ds}) == 2
    # independent draws do not have this property for a range this finely cut (the seed is fixed)
    rnd = R.draws(u, n, seed=4, stream=R.TRAINING_STREAM)
    assert sorted(int((d.values["mass"] - u.mass[0]) / (u.mass[1] - u.mass[0]) * n) for d in rnd) != list(range(n))
    # reproducible, and the training set is the nominal scenario plus these draws
    again = R.training(u, n, seed=4, design="lhs")
    assert [repr(d.scenario) for d in ds] == [repr(s) for s in again[1:]]
    with pytest.raises(ValueError, match="design must be one of random, lhs"):
        R.draws(u, 4, design="sobol")


@pytest.mark.slow
def test_the_robust_defaults_beat_the_nominal_set_on_draws_the_tuner_never_saw():
    """What the robust set is for: on held-out draws of the uncertainty set (the controllers keeping
    the nominal model, the limits as rotor saturation), every sliding-mode law's 90th percentile of
    the largest error after the wind falls to less than half of the nominal set's, and no robust
    default diverges."""
    rb = R.robust_scenario()
    draws = [d.scenario for d in R.held_out(R.UncertaintySet(), 48, 0, rb)]
    kinds = ("gftsmc", "ntsmc", "smc", "stsmc", "pid")
    ctls = {f"{k}_{p}": q.default_controller(k, p).replace(model=rb.vehicle) for k in kinds for p in ("robust", "nominal")}
    res = R.evaluate(ctls, draws, 2)
    j = list(R.METRICS).index("max_error")
    p90 = {k: np.quantile(v[:, j], 0.9, method="higher") for k, v in res.items()}
    for k in kinds:
        assert np.all(np.isfinite(res[f"{k}_robust"][:, j])), k
        if k != "pid":
            assert p90[f"{k}_robust"] < 0.5 * p90[f"{k}_nominal"], (k, p90)
    assert p90["pid_robust"] <= p90["pid_nominal"]
    with pytest.raises(ValueError, match=r"preset must be one of robust, nominal, crazyflie_robust, crazyflie_nominal, paper_flight_robust, crazyflie_flight_robust \(got 'tuned'\)"):
        q.default_controller("smc", "tuned")


def test_the_change_of_the_robust_cost_has_a_paired_interval():
    before = np.array([1.0] * 18 + [5.0, 9.0])  # J = 1.6 + (5 + 9) / 2 = 8.6
    same = R.cost_change(before, before)
    assert (same.value, same.low, same.high) == (0.0, 0.0, 0.0)
    doubled = R.cost_change(before, 2 * before)  # J scales with the costs: every resample doubles
    assert doubled.value == pytest.approx(1.0) and doubled.low == pytest.approx(1.0) and doubled.high == pytest.approx(1.0)
    # one draw better: J = 1.375 + (5 + 4.5) / 2 = 6.125. A resample without that draw (about
    # (19/20)^20 = 36 % of them) changes nothing, so the interval reaches zero: the draws alone
    # cannot tell this change from none
    one = R.cost_change(before, np.where(before == 9.0, 4.5, before))
    assert one.value == pytest.approx(6.125 / 8.6 - 1)
    assert one.low < one.value < 0.0 and one.high == 0.0
    with pytest.raises(ValueError, match="per-run costs on the same draws"):
        R.cost_change(before, before[:-1])
    with pytest.raises(ValueError, match="level must be in"):
        R.cost_change(before, before, level=1.0)


def test_the_judge_returns_the_per_run_costs_its_robust_cost_aggregates():
    base = R.robust_scenario(q.Scenario.paper().replace(duration=3.0))
    scen = [d.scenario for d in R.held_out(R.UncertaintySet(), 4, 0, base)]
    ctls = R.nominal_models({"smc": q.default_controller("smc")}, base)
    _, j, each = R.judge(ctls, scen, per_run=True)
    assert len(each["smc"]) == 4
    assert j["smc"] == pytest.approx(np.mean(each["smc"]) + np.max(each["smc"]))  # the worst tenth of 4 is one run


def test_the_verdict_text_keeps_its_columns_for_long_names():
    res = hand_results()
    long = {"smc_observer_tuned": res["a"], "b": res["b"]}
    text = R.verdict_text(R.verdict(long, resamples=200))
    rows = [ln for ln in text.splitlines() if ln.startswith("  ") and " median " in ln]
    assert rows and len({ln.index(" median ") for ln in rows}) == 1, rows  # every row's median in one column
    assert len({ln.index(" p90 ") for ln in rows if "inf" not in ln}) == 1
