"""The robust fronts (docs/methods.md#robust-fronts) and the two ways the input limits enter (methods.md#input-limits):
their objectives by hand, the front and its hypervolume on hand-made points, the warm-started
sweep's monotonicity, and the command line."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import quadsmc as q
from quadsmc import pareto as pa
from quadsmc import robust as R
from quadsmc import tune as tn

pytest.importorskip("optuna")


def _run(itae, tv, status="ok"):
    m = {"itae": {"x": itae * 0.5, "y": itae * 0.25, "z": itae * 0.25, "yaw": 0.0},
         "control_variation": {"U2": tv * 0.75, "U3": tv * 0.25}}
    return {"status": status, "metrics": m}


def test_the_objectives_are_the_robust_aggregate_of_itae_and_the_mean_effort():
    runs = [_run(1.0, 10.0)] * 18 + [_run(5.0, 2.0), _run(9.0, 4.0)]
    t, e = pa.robust_objectives(runs)
    assert t == pytest.approx(np.mean([1.0] * 18 + [5.0, 9.0]) + 7.0)  # mean + the worst tenth (5 and 9)
    assert e == pytest.approx((18 * 10.0 + 2.0 + 4.0) / 20)
    assert pa.robust_objectives(runs + [_run(1.0, 1.0, "diverged")]) == (math.inf, math.inf)


def _front(points):
    return pa.RobustFront("smc", [pa.FrontPoint(s, v, {}) for s, v in points], {}, {})


def test_the_front_keeps_exactly_the_points_no_other_beats_on_both():
    f = _front([("sweep", (1.0, 8.0)), ("sweep", (2.0, 4.0)), ("nsga2", (2.5, 4.5)), ("cold", (4.0, 1.0)),
                ("sweep", (3.0, 3.0)), ("nsga2", (5.0, 2.0)), ("sweep", (math.inf, math.inf))])
    assert [p.values for p in f.front()] == [(1.0, 8.0), (2.0, 4.0), (3.0, 3.0), (4.0, 1.0)]
    assert [p.values for p in f.front(["sweep"])] == [(1.0, 8.0), (2.0, 4.0), (3.0, 3.0)]


def test_the_hypervolume_is_the_dominated_area_in_the_logarithms():
    f = _front([("sweep", (1.0, 4.0)), ("sweep", (2.0, 2.0)), ("sweep", (8.0, 8.0))])
    ref = (4.0, 8.0)
    l2 = math.log(2.0)
    # in (ln T, ln E): the points (0, 2 ln2) and (ln2, ln2) under the reference (2 ln2, 3 ln2)
    expect = (2 * l2 - 0.0) * (3 * l2 - 2 * l2) + (2 * l2 - l2) * (2 * l2 - l2)
    assert f.hypervolume(reference=ref) == pytest.approx(expect)
    assert f.hypervolume(["nsga2"], ref) == 0.0


def test_the_sweep_starts_nearest_the_tuners_weight_and_walks_outward():
    assert pa._sweep_order((0.001, 0.01, 0.1, 1.0)) == [(0.01, None), (0.1, 0.01), (1.0, 0.1), (0.001, 0.01)]
    assert pa._sweep_order((0.3, 3.0)) == [(0.3, None), (3.0, 0.3)]


def test_a_warm_start_begins_at_x0_and_keeps_the_objectives_figures():
    base = R.robust_scenario(q.Scenario.paper().replace(duration=6.0))
    x0 = tn.values_from("smc", q.default_controller("smc"))
    seen = []

    def f(runs):
        t, e = pa.robust_objectives(runs)
        seen.append(t)
        return t + 0.5 * e, {"T": t, "E": e}

    r = tn.tune("smc", budget_per_parameter=1, seed=0, workers=2, scenarios=[base], model=base.vehicle,
                objective=("T+0.5E", f), x0=x0, sigma0=0.05)
    first_params, first_cost, figures = r.trials[0]
    assert first_params == pytest.approx(x0)
    assert first_cost == pytest.approx(figures["T"] + 0.5 * figures["E"])
    assert len(seen) == len(r.trials) == r.evaluations
    with pytest.raises(ValueError, match="x0 must give every tuned parameter"):
        tn.tune("smc", budget_per_parameter=1, scenarios=[base], x0={"position.c": 1.0})
    with pytest.raises(ValueError, match=r"sigma0 must be in \(0, 1\]"):
        tn.tune("smc", budget_per_parameter=1, scenarios=[base], x0=x0, sigma0=0.0)


def test_each_warm_started_optimum_is_no_worse_than_its_neighbours_on_its_own_weight():
    """A weight's run starts at its neighbour's optimum, which is its first trial: its optimum's
    scalarised cost can only be lower; the front is scored on the held-out draws."""
    base = R.robust_scenario(q.Scenario.paper().replace(duration=6.0))
    train = R.training(R.UncertaintySet(), 2, 0, base, design="lhs")
    weights = (0.003, 0.03, 0.3)
    other = tn.values_from("smc", q.default_controller("smc", "nominal"))
    f = pa.robust_front("smc", train, base.vehicle, weights, budget_per_parameter=2, cold_weights=(0.03,),
                        nsga_generations=1, population=6, independent={"nominal set": other})
    cost = lambda p, w: p.values[0] + w * p.values[1]  # noqa: E731
    for w, neighbour in pa._sweep_order(weights):
        ref = f.default if neighbour is None else f.sweep[neighbour]
        assert cost(f.sweep[w], w) <= cost(ref, w) * (1 + 1e-12)
    assert set(f.cold) == {0.03} and f.cold[0.03].source == "cold w=0.03"
    assert f.evaluations == len(f.points) - 1 == sum(2 * 12 for _ in range(4)) + 6  # the independent point is extra
    mine = f.independent["nominal set"]
    assert mine.source == "independent nominal set" and mine in f.points
    assert mine.values == pytest.approx(pa.robust_objectives(
        tn.run_many([q.default_controller("smc", "nominal").replace(model=base.vehicle)], train, 2)[0]))
    held = [d.scenario for d in R.held_out(R.UncertaintySet(), 3, 0, base)]
    scored = pa.score_held_out(f, held, base.vehicle)
    assert all(p.held_out is not None and p.held_out[0] > 0 for p in scored)
    again = pa.robust_objectives(tn.run_many([q.default_controller("smc", "robust").replace(model=base.vehicle)], held, 2)[0])
    assert f.default.held_out == pytest.approx(again)


def test_a_sweep_from_each_independent_point_begins_there_and_is_scored_on_its_own():
    base = R.robust_scenario(q.Scenario.paper().replace(duration=4.0))
    train = R.training(R.UncertaintySet(), 2, 0, base, design="lhs")
    weights = (0.01, 0.1)
    other = tn.values_from("pid", q.default_controller("pid", "nominal"))
    f = pa.robust_front("pid", train, base.vehicle, weights, budget_per_parameter=1, nsga_generations=0,
                        independent={"nominal set": other}, sweep_from_independent=True)
    assert list(f.sweeps_from) == ["nominal set"] and set(f.sweeps_from["nominal set"]) == set(weights)
    mine = [p for p in f.points if p.source.startswith("sweep from nominal set w=0.01")]
    # its first trial is the independent point itself, evaluated like every other
    assert mine[0].params == pytest.approx(other) and mine[0].values == pytest.approx(f.independent["nominal set"].values)
    assert f.evaluations == 2 * (2 * 12)  # two sweeps of two weights at 12 evaluations, plus nothing else
    ref = f.reference()
    each = [f.hypervolume(["sweep w="], ref), f.hypervolume(["sweep from nominal set w="], ref)]
    assert all(0 <= h <= f.hypervolume(None, ref) + 1e-12 for h in each)
    cost = lambda p, w: p.values[0] + w * p.values[1]  # noqa: E731
    assert cost(f.sweeps_from["nominal set"][0.01], 0.01) <= cost(mine[0], 0.01) * (1 + 1e-12)
    # a point that is the robust set's start (the fronts begin at the ideal-loop robust sets) is not swept twice
    dflt = tn.values_from("pid", q.default_controller("pid", "robust"))
    g = pa.robust_front("pid", train, base.vehicle, weights, budget_per_parameter=1, nsga_generations=0,
                        independent={"the defaults": dflt}, sweep_from_independent=True)
    assert g.evaluations == 2 * 12 and g.sweeps_from["the defaults"] is g.sweep


@pytest.mark.slow
def test_the_robust_pareto_command_writes_the_fronts_and_refuses_bad_weights(tmp_path):
    out = tmp_path / "f"
    p = subprocess.run([sys.executable, "-m", "quadsmc", "pareto", "--robust", "--controllers", "pid", "--weights",
                        "0.01,0.1", "--cold-weights", "0.1", "--budget-per-parameter", "1", "--generations", "1",
                        "--population", "4", "--training-draws", "1", "--held-out-draws", "2", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "robust_fronts.json").read_text())["variants"]["pid"]
    assert summary["evaluations"] == 2 * 12 + 12 + 4
    assert summary["hypervolume_all_sweeps"] == summary["hypervolume_sweep"]  # one sweep: the union is itself
    assert sum(summary["front_sources"].values()) == summary["front_points"] > 0
    assert (out / "robust_fronts.png").stat().st_size > 10_000
    import pandas as pd

    rows = pd.read_csv(out / "robust_fronts.csv")
    on = rows[rows["front"] == 1]
    assert len(on) == summary["front_points"] and on["T_held_out"].notna().all()
    bad = subprocess.run([sys.executable, "-m", "quadsmc", "pareto", "--robust", "--weights", "0.01,0"],
                         capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode == 2 and "--weights takes comma-separated numbers > 0" in bad.stderr
    lone = subprocess.run([sys.executable, "-m", "quadsmc", "pareto", "--robust", "--sweep-from-independent"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert lone.returncode == 2 and "--sweep-from-independent needs --independent" in lone.stderr


def test_with_limits_as_a_penalty_the_rotors_do_not_saturate():
    sat, pen = R.robust_scenario(), R.robust_scenario(limits="penalty")
    assert sat.actuators.omega_max == 500.0 and pen.actuators.omega_max == R.UNSATURATED_OMEGA_MAX
    assert pen.actuators.model == sat.actuators.model  # the same rotors, lag and mixer
    c = q.default_controller("smc")  # five times its position gains: the start-up asks for far more than 500 rad/s
    c = c.replace(position=c.position.replace(k=[5 * x for x in c.position.k], eta=[5 * x for x in c.position.eta]))
    ctl = {"hot": c.replace(model=sat.vehicle)}
    rs, js = R.judge(ctl, [sat], limits="saturation")
    rp, jp = R.judge(ctl, [pen], limits="penalty")
    peak = list(R.METRICS).index("peak_roll_pitch")
    # U2 = b (ω2² − ω4²), a force (docs/theory.md#plant): one rotor at the limit, its opposite off
    assert rs["hot"][0, peak] == pytest.approx(sat.vehicle.thrust_coeff * 500.0 ** 2, rel=1e-9)
    assert rp["hot"][0, peak] > 10 * rs["hot"][0, peak]  # unclipped, the command's peak goes through
    run = tn.run_many([ctl["hot"]], [pen], 2)[0]
    assert jp["hot"] == pytest.approx(tn.cost_of([r["metrics"] for r in run], [r["status"] for r in run], "cvar", "penalty"))
    assert jp["hot"] > js["hot"] + 10.0 * (rp["hot"][0, peak] / tn.LIMITS["U2"] - 1.0) * 0.99  # the penalty is paid
    with pytest.raises(ValueError, match="limits must be saturation or penalty"):
        R.robust_scenario(limits="clip")
