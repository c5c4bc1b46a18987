"""Pareto fronts of tracking against control effort (docs/methods.md#pareto-ablation)."""

import csv
import math

import pytest

import quadsmc as q
from quadsmc import pareto as pa
from quadsmc import tune

pytest.importorskip("optuna")

SHORT = tune.tuning_scenarios(q.Scenario.paper().replace(duration=2.0, dt=5e-4, disturbance=q.Disturbance(t_on=1.0)))


def run(settling, wind, tv2, tv3, peaks, status="ok"):
    return {"status": status, "metrics": {
        "settling_time": dict(zip(("x", "y", "z", "yaw"), settling)),
        "max_disturbance_error": dict(zip(("x", "y", "z", "yaw"), wind)),
        "control_variation": {"U1": 100.0, "U2": tv2, "U3": tv3, "U4": 100.0},
        "peak_abs_U": dict(zip(("U1", "U2", "U3", "U4"), peaks))}}


def test_objectives_and_constraints_by_hand():
    a = run((0.5, math.inf, 0.1, 0.2), (0.01, 0.03, 0.02, 9.0), 2.0, 4.0, (10.0, 6.0, 1.0, 0.15))
    b = run((0.3, 1.0, 0.1, 0.2), (0.02, 0.01, 0.01, 9.0), 4.0, 2.0, (12.0, 1.0, 1.0, 0.3))
    values, cons = pa.objectives_of([a, b], t_on=5.0)
    # settling: never counts as t_on = 5; wind: max over x, y, z (yaw ignored); effort TV(U2)+TV(U3)
    assert values == pytest.approx(((0.5 + 5 + 0.1 + 0.2 + 0.3 + 1 + 0.1 + 0.2) / 2, (0.03 + 0.02) / 2, 6.0))
    assert cons[:4] == pytest.approx([12.0 / tune.LIMITS["U1"] - 1, 6.0 / 5.0 - 1, 1.0 / 5.0 - 1, 0.0])
    assert cons[1] > 0 and cons[4] == 0.0  # U2 over its limit: infeasible
    values, cons = pa.objectives_of([a, run((0,) * 4, (0,) * 4, 0, 0, (0,) * 4, status="diverged")], 5.0)
    assert all(math.isinf(v) for v in values) and all(c > 0 for c in cons)


def test_front_keeps_exactly_the_points_no_other_beats_on_both_objectives():
    pts = [pa.Point("v", i, vals, True, {}) for i, vals in enumerate(
        [(1, 5, 0), (2, 3, 0), (3, 4, 0), (4, 1, 0), (2, 3.5, 0), (5, 1, 0), (1, 6, 0)])]
    front = pa.front_2d(pts, 0, 1)
    assert [p.trial for p in front] == [0, 1, 3]
    for p in pts:  # brute force: on the front iff nobody dominates it
        dominated = any(o.values[0] <= p.values[0] and o.values[1] <= p.values[1] and o.values[:2] != p.values[:2]
                        for o in pts)
        assert (p in front) == (not dominated)


def test_pareto_is_deterministic_and_writes_fronts_and_figures(tmp_path):
    a = pa.pareto("smc", generations=2, population=6, seed=1, workers=1, scenarios=SHORT)
    b = pa.pareto("smc", generations=2, population=6, seed=1, workers=2, scenarios=SHORT)
    assert [p.values for p in a.points] == [p.values for p in b.points] and len(a.points) == 12
    assert a.default is not None and a.default.trial == -1
    ctl = tune.controller_from("smc", a.points[3].params)
    runs = tune.run_many([ctl], SHORT, 1)[0]
    assert a.points[3].values == pytest.approx(pa.objectives_of(runs, 1.0)[0], rel=1e-12)
    g = pa.pareto("gftsmc_saturated", generations=1, population=4, seed=0, workers=2, scenarios=SHORT)
    results = {"smc": a, "gftsmc_saturated": g}
    pa.write_csv(tmp_path / "p.csv", results)
    rows = list(csv.DictReader(open(tmp_path / "p.csv")))
    assert len(rows) == 12 + 1 + 4 + 1 and {r["variant"] for r in rows} == {"smc", "gftsmc_saturated"}
    on_front = {int(r["trial"]) for r in rows if r["variant"] == "smc" and r["trial"] != "default"
                and r["front_settling_effort"] == "1"}
    assert on_front == {p.trial for p in a.front(0, 2)}
    paths = pa.figures(results, tmp_path)
    assert [p.name for p in paths] == ["pareto_settling_effort.png", "pareto_wind_error_effort.png",
                                       "pareto_settling_wind_error.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="population must be an integer >= 4"):
        pa.pareto("smc", population=2)
    with pytest.raises(ValueError, match="controller must be one of"):
        pa.pareto("lqr")


def test_an_interrupted_front_study_resumes_from_sqlite(tmp_path):
    import optuna

    db = tmp_path / "pareto.db"
    first = pa.pareto("smc", generations=1, population=6, seed=2, workers=2, scenarios=SHORT, storage=str(db))
    stored = optuna.load_study(study_name="pareto-smc-seed2", storage=f"sqlite:///{db}").trials
    assert len(stored) == len(first.points) == 6
    more = pa.pareto("smc", generations=2, population=6, seed=2, workers=2, scenarios=SHORT, storage=str(db))
    after = optuna.load_study(study_name="pareto-smc-seed2", storage=f"sqlite:///{db}").trials
    assert len(after) == len(more.points) == 12
    assert [t.params for t in after[:6]] == [t.params for t in stored]  # kept, not re-run
    with pytest.raises(ValueError, match="was made with a different population"):
        pa.pareto("smc", generations=2, population=8, seed=2, workers=2, scenarios=SHORT, storage=str(db))


def test_the_first_generation_starts_at_the_nominal_defaults():
    pts = pa.start_points("gftsmc_eps_fixed", 4, seed=0)
    d = q.default_controller("gftsmc", "nominal")  # the Pareto study is the paper's setting
    assert pts[0]["position.alpha"] == pytest.approx(d.position.alpha[0]) and "position.eps" not in pts[0]
    assert pts[0]["yaw.k1"] == pytest.approx(d.attitude.k1[2])
    assert len(pts) == 4 and pts[1] != pts[0]
    for p in pts:
        for n, lo, hi, _ in tune.search_space("gftsmc_eps_fixed"):
            assert lo <= p[n] <= hi
    r = pa.pareto("smc", generations=1, population=4, seed=0, workers=2, scenarios=SHORT, warm_start=2)
    assert r.points[0].params == pytest.approx(pa.start_points("smc", 2, 0)[0])
