"""The studies as library calls: ``quadsmc.robust(...)``, ``quadsmc.tune(...)`` and
``quadsmc.pareto(...)`` return result objects with ``summary()`` and ``to_frame()``, agree with
the pieces they are made of and with the CLI, and the modules' own functions are still where
existing code imports them from."""

import inspect
import json

import numpy as np
import pytest

import quadsmc as q
from quadsmc import robust as R
from quadsmc import tune as tn

SHORT = tn.tuning_scenarios(q.Scenario.paper().replace(duration=2.0, dt=5e-4, disturbance=q.Disturbance(t_on=1.0)))


def test_the_study_modules_are_their_entry_points_and_keep_their_functions():
    assert q.robust is R and q.tune is tn
    assert callable(q.robust) and callable(q.tune) and callable(q.pareto)
    from quadsmc.robust import UncertaintySet, verdict  # what studies already import
    assert verdict is R.verdict and UncertaintySet is R.UncertaintySet
    assert list(inspect.signature(q.robust).parameters)[:3] == ["controllers", "scenario", "uncertainty"]
    assert list(inspect.signature(q.tune).parameters)[0] == "variant"
    with pytest.raises(AttributeError, match="no attribute 'robustness'"):
        q.robustness  # noqa: B018 - a misspelt study is an ordinary AttributeError


def test_robust_returns_the_verdict_of_its_own_draws(tmp_path, run_quadsmc):
    ctls = {k: q.default_controller(k) for k in ("gftsmc", "smc")}
    study = q.robust(ctls, draws=6, resamples=200)
    # the verdict's medians are the draws' order-statistic medians (computed here independently)
    col = list(R.METRICS).index("max_error")
    for k in ctls:
        x = np.sort(study.results[k][:, col])
        assert study.summary()[f"{k}.max_error"] == pytest.approx(x[(len(x) + 1) // 2 - 1], rel=0, abs=0)
    frame = study.to_frame()
    assert len(frame) == 6 * 2 and set(frame["controller"]) == set(ctls)
    draws = R.held_out(R.UncertaintySet(), 6, 0, R.robust_scenario())
    assert list(frame[frame.controller == "smc"]["mass"]) == [d.values["mass"] for d in draws]
    assert study.summary()["winner.max_error"] == study.verdict.winner["max_error"]
    # the CLI is a caller of the same function: its verdict.json says the same
    out = tmp_path / "r"
    p = run_quadsmc("robust", "--draws", "6", "--controllers", "gftsmc,smc", "--resamples", "200", "--no-curves",
                    "--out", out)
    assert p.returncode == 0, p.stderr
    payload = json.loads((out / "verdict.json").read_text())
    assert payload["robust_cost"] == pytest.approx(study.robust_cost, rel=1e-12)
    assert study.text() in p.stdout


def test_robust_names_a_bad_argument():
    with pytest.raises(ValueError, match=r"draws must be an integer >= 2 \(got 1\)"):
        q.robust(draws=1)
    with pytest.raises(ValueError, match="controllers: give at least one"):
        q.robust({}, draws=4)


def test_tune_returns_a_result_whose_table_holds_every_trial():
    pytest.importorskip("optuna")
    r = q.tune("smc", budget_per_parameter=1, seed=0, workers=2, scenarios=SHORT)
    frame = r.to_frame()
    assert len(frame) == r.evaluations and list(frame.columns[:2]) == ["trial", "cost"]
    assert frame["cost"].min() == pytest.approx(r.cost, rel=1e-12)
    s = r.summary()
    assert s["variant"] == "smc" and s["cost"] == r.cost
    best = frame.loc[frame["cost"].idxmin()]
    for key, _, _, _ in tn.search_space("smc"):
        assert s[key] == pytest.approx(best[key], rel=1e-12)


def test_pareto_returns_a_result_whose_table_marks_its_fronts():
    pytest.importorskip("optuna")
    from quadsmc import pareto as pa

    r = q.pareto("smc", generations=1, population=6, seed=0, workers=2, scenarios=SHORT)
    frame = r.to_frame()
    assert len(frame) == len(r.points) + (r.default is not None)
    for i, j in pa.PAIRS:
        col = f"front_{pa.OBJECTIVES[i]}_{pa.OBJECTIVES[j]}"
        assert int(frame[col].sum()) == len(r.front(i, j)) == r.summary()[col]
        # nothing feasible dominates a point marked on the front (checked from the table alone)
        feas = frame[frame.feasible]
        for _, p in feas[feas[col]].iterrows():
            a, b = pa.OBJECTIVES[i], pa.OBJECTIVES[j]
            assert not ((feas[a] <= p[a]) & (feas[b] <= p[b]) & ((feas[a] < p[a]) | (feas[b] < p[b]))).any()
    feasible = frame[frame.feasible & (frame.trial >= 0)]
    assert r.summary()["best_effort"] == pytest.approx(feasible["effort"].min(), rel=1e-12)
