"""docs/tuning_study.py, the evidence behind the robust defaults, on a few draws: the tuning
reports it reads rebuild the shipped robust defaults, and what it prints is what the verdict's
own functions give."""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import quadsmc as q
from quadsmc import robust as R
from quadsmc import tune as tn

DOCS = Path(__file__).resolve().parents[2] / "docs"
sys.path.insert(0, str(DOCS))
import tuning_study as ts  # noqa: E402


def test_the_60_budget_report_is_the_shipped_robust_defaults():
    """The defaults were written from this report (quadsmc tune --robust --write): the chosen seed
    of every law rebuilds them to the six digits the header keeps."""
    chosen = ts.chosen(ts.load("b60"))
    for kind in tn.KINDS:
        got = tn.header_values(kind, chosen[kind])
        shipped = tn.header_values(kind, q.default_controller(kind, "robust"))
        assert got == pytest.approx(shipped, rel=1e-5), kind


def test_the_history_axis_counts_whole_generations_and_the_cut_last_one():
    assert tn.population(27) == 13 and tn.population(12) == 11
    assert tn.history_evaluations(27, 1620, 125) == [13 * (i + 1) for i in range(124)] + [1620]
    rec = ts.load("b120")["variants"]["smc"]
    for r in rec["runs"]:
        x = tn.history_evaluations(rec["tuned_parameters"], r["evaluations"], len(r["history"]))
        assert x[-1] == r["evaluations"] and np.all(np.diff(r["history"]) <= 0)  # best-so-far never rises


def test_the_convergence_table_is_the_judges_robust_cost(capsys):
    vb, va, jb, ja = ts.convergence(draws=3)
    out = capsys.readouterr().out
    before = {k: c for k, c in ts.chosen(ts.load("b60")).items() if k in jb}
    base = R.robust_scenario()
    scen = [d.scenario for d in R.held_out(R.UncertaintySet(), 3, 0, base)]
    _, j = R.judge(R.nominal_models(before, base), scen)
    assert j == pytest.approx(jb)
    assert set(jb) == set(ja) and "winners" in out
    for k in jb:
        assert f"{(ja[k] - jb[k]) / jb[k]:+.1%}" in out


def test_the_limits_study_judges_each_tuning_in_its_world(capsys):
    cases = ts.limits(draws=3)
    out = capsys.readouterr().out
    assert list(cases) == ["chosen: saturation-tuned, rotors saturate", "rejected: penalty-tuned, no rotor limit",
                           "penalty-tuned, rotors saturate"]
    assert all(set(v.controllers) == set(q.PAPER_KINDS) for v in cases.values())
    # without a rotor limit a peak can exceed what 500 rad/s allows; with one it cannot
    cap = R.robust_scenario().vehicle.thrust_coeff * 500.0 ** 2
    sat = cases["penalty-tuned, rotors saturate"]
    assert all(sat.median["peak_roll_pitch"][k].value <= cap * (1 + 1e-9) for k in sat.controllers)
    assert "median/p90 mm" in out and not math.isnan(cases["rejected: penalty-tuned, no rotor limit"].median["tv"]["pid"].value)


def test_early_selection_takes_the_checkpoint_the_validation_draws_rank_first():
    picks = ts.early_selection()
    checks = ts.load("checkpoints")
    assert set(picks) == set(checks)
    for v, (seed, m, jv, ctl) in picks.items():
        rows = [row for rs in checks[v].values() for row in rs]
        assert jv == min(row[2] for row in rows)
        assert any(r[0] == m and r[2] == jv for r in checks[v][str(seed)])
    # capped at 60 evaluations per parameter: the argmin over the first half of each run only
    half = ts.early_selection(60)
    for v, (seed, m, jv, _) in half.items():
        cap = 60 * len(tn.search_space(v))
        rows = [row for rs in checks[v].values() for row in rs if row[0] <= cap]
        assert m <= cap and jv == min(row[2] for row in rows) >= picks[v][2]
    # the checkpoint's candidate, re-scored on the validation draws, has the cost recorded for it
    v = "stsmc"
    seed, m, jv, ctl = picks[v]
    base = R.robust_scenario()
    val = [d.scenario for d in R.draws(R.UncertaintySet(), 64, 0, base, R.VALIDATION_STREAM)]
    runs = tn.run_many([ctl.replace(model=base.vehicle)], val, 2)[0]
    assert tn.cost_of([r["metrics"] for r in runs], [r["status"] for r in runs], "cvar", "saturation") == pytest.approx(jv)


def test_the_retuning_report_holds_both_selections_and_its_validation_costs_rebuild():
    """The re-tuning with 48 training draws was run with selection along each run: its report
    keeps, per run, every checkpoint with its parameters (the last the final candidate) and the
    candidate chosen, whose cost on the validation draws rebuilds to the recorded value."""
    report = ts.load("lhs48")
    sets = ts.retuned(report)
    for v, rec in report["variants"].items():
        names = [n for n, *_ in tn.search_space(v)]
        for r in rec["runs"]:
            ck = r["checkpoints"]
            assert [c[0] for c in ck] == sorted(c[0] for c in ck) and ck[-1][0] <= r["evaluations"]
            assert r["held_out_cost"] == min(c[2] for c in ck)  # the chosen checkpoint is the validation argmin
            assert any(c[0] == r["selected_at"] and c[2] == r["held_out_cost"] for c in ck)
            assert ck[-1][1] == pytest.approx(r["history"][-1])  # the last checkpoint is the run's best training cost
        best = min(rec["runs"], key=lambda r: (r["held_out_cost"], r["seed"]))
        assert rec["best_seed"] == best["seed"]
        last = min(rec["runs"], key=lambda r: (r["checkpoints"][-1][2], r["seed"]))["checkpoints"][-1][3]
        assert tn.header_values(tn.VARIANTS[v].kind, sets["final"][v]) == pytest.approx(
            tn.header_values(tn.VARIANTS[v].kind, tn.controller_from(v, last)))
        assert [n for n in names if n not in best["values"]] == []
    v = "stsmc"
    rec = report["variants"][v]
    best = next(r for r in rec["runs"] if r["seed"] == rec["best_seed"])
    base = R.robust_scenario()
    val = [d.scenario for d in R.draws(R.UncertaintySet(), report["validation_draws"], 0, base, R.VALIDATION_STREAM)]
    runs = tn.run_many([sets["early"][v].replace(model=base.vehicle)], val, 2)[0]
    assert tn.cost_of([r["metrics"] for r in runs], [r["status"] for r in runs], "cvar", "saturation") == \
        pytest.approx(best["held_out_cost"], rel=1e-9)


def test_the_retuning_table_is_the_judges_robust_cost(capsys):
    js, jf, je = ts.retune(draws=3)
    out = capsys.readouterr().out
    base = R.robust_scenario()
    scen = [d.scenario for d in R.held_out(R.UncertaintySet(), 3, 0, base)]
    _, j = R.judge(R.nominal_models(ts.retuned(ts.load("lhs48"))["early"], base), scen)
    assert j == pytest.approx(je)
    for k in je:
        assert f"{(je[k] - js[k]) / js[k]:+.1%}" in out


def test_the_restarted_run_is_recorded_with_its_restarts():
    rec = json.loads((ts.DATA / "tune_robust_lhs48_ipop_gftsmc_seed1.json").read_text())["variants"]["gftsmc"]
    run = rec["runs"][0]
    assert run["seed"] == 1 and run["restarts"] == 2 and run["evaluations"] == 60 * rec["tuned_parameters"]
    assert run["cost"] == pytest.approx(run["history"][-1])
