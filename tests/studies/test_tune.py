"""The fair tuning procedure (docs/methods.md#tuning): the same search, budget per tuned parameter,
cost and limits for every controller, several tuner seeds, held-out scoring, resumable storage."""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quadsmc as q
from quadsmc import tune

pytest.importorskip("optuna")

ROOT = Path(__file__).resolve().parents[2]
HEADER = ROOT / "cpp" / "include" / "quadsmc" / "defaults.hpp"
SHORT = q.Scenario.paper().replace(duration=2.0, dt=5e-4, disturbance=q.Disturbance(t_on=1.0))


def short(seeds=(0, 1)):
    return tune.tuning_scenarios(SHORT, seeds)


def test_cost_is_itae_plus_chattering_plus_limit_penalty_by_hand():
    m = {"itae": {"x": 0.1, "y": 0.2, "z": 0.3, "yaw": 0.4},
         "control_variation": {"U1": 9.0, "U2": 5.0, "U3": 7.0, "U4": 9.0},
         "peak_abs_U": {"U1": 1.0, "U2": 6.0, "U3": 1.0, "U4": 0.6}}
    # U2 exceeds its 5 N limit by 20 %, U4 its 0.3 N m limit by 100 %
    expected = 1.0 + tune.TV_WEIGHT * 12.0 + 10.0 * (0.2 + 1.0)
    assert tune.cost_of([m, m], ["ok", "ok"]) == pytest.approx(expected)
    assert tune.cost_of([m], ["diverged"]) == tune.FAILED


def test_every_parameter_but_the_papers_exponents_is_tuned_for_every_law():
    count = {v: len(tune.search_space(v)) for v in tune.VARIANTS}
    assert count == {"gftsmc": 27, "ntsmc": 15, "smc": 12, "pid": 12, "stsmc": 9, "gftsmc_observer": 28, "ntsmc_observer": 16,
                     "smc_observer": 13,
                     "mellinger": 15, "se3": 6, "indi": 12, "indi_rotors": 9, "l1": 15, "gftsmc_eps_fixed": 24,
                     "gftsmc_saturated": 27}
    # Mellinger's clamp keeps the firmware's values (docs/theory.md#mellinger)
    assert {n.split(".", 1)[1] for n, *_ in tune.search_space("mellinger")} == {"kp", "kd", "ki", "i_max", "kdd"}
    names = {n.split(".", 1)[1] for n, *_ in tune.search_space("gftsmc")}
    assert names == {"alpha", "beta", "k1", "k2", "eta", "gamma2", "rho2", "eps", "phi"}  # not gamma1, rho1
    assert {n.split(".", 1)[1] for n, *_ in tune.search_space("smc")} == {"c", "k", "eta", "phi"}
    assert {n.split(".", 1)[1] for n, *_ in tune.search_space("pid")} == {"kp", "ki", "kd", "i_max"}
    assert "phi" in {n.split(".", 1)[1] for n, *_ in tune.search_space("ntsmc")}
    assert {n.split(".", 1)[1] for n, *_ in tune.search_space("stsmc")} == {"c", "k1", "k2"}


def test_odd_ratio_is_the_nearest_ratio_of_odd_integers():
    assert tune.odd_ratio(5 / 3) == (5, 3)
    assert tune.odd_ratio(1.41) == (7, 5)
    assert tune.odd_ratio(1.06) == (15, 13) and tune.odd_ratio(1.95) == (13, 7)
    for r, q_, p in tune.ODD_RATIOS:
        assert p % 2 == 1 and q_ % 2 == 1 and 1 < p / q_ < 2 and r == p / q_


@pytest.mark.parametrize("variant", list(tune.VARIANTS))
def test_values_round_trip_through_a_controller(variant):
    space = tune.search_space(variant)
    values = {n: (np.sqrt(lo * hi) if log else 0.3 * lo + 0.7 * hi) for n, lo, hi, log in space}
    ctl = tune.controller_from(variant, values)
    back = tune.values_from(variant, ctl)
    for n, v in values.items():
        if n.endswith("p/q"):
            p, q_ = tune.odd_ratio(v)
            assert back[n] == pytest.approx(p / q_)
        else:
            assert back[n] == pytest.approx(v, rel=1e-15), n
    for name, val in ctl.attitude.to_dict().items():  # roll and pitch share every value
        if name != "reaching":
            assert val[0] == val[1], name
    v = tune.VARIANTS[variant]
    if v.kind == "gftsmc":
        assert ctl.position.reaching == v.reaching and ctl.attitude.reaching == v.reaching
        if "eps" in v.fixed:
            assert np.all(ctl.position.eps == v.fixed["eps"]) and np.all(ctl.attitude.eps == v.fixed["eps"])


def test_search_is_deterministic_independent_of_workers_and_spends_the_same_budget_per_parameter():
    a = tune.tune("smc", budget_per_parameter=3, seed=3, workers=1, scenarios=short())
    b = tune.tune("smc", budget_per_parameter=3, seed=3, workers=2, scenarios=short())
    assert a.cost == b.cost and a.controller == b.controller
    assert a.evaluations == 3 * 12
    assert a.history == sorted(a.history, reverse=True)  # the best cost never gets worse
    assert a.cost == pytest.approx(tune.evaluate(a.controller, short()), rel=1e-15)
    g = tune.tune("gftsmc_eps_fixed", budget_per_parameter=1, seed=0, workers=2, scenarios=short())
    assert g.evaluations == 24


def test_first_evaluation_is_the_centre_of_the_box():
    import optuna

    st = optuna.storages.InMemoryStorage()
    tune.tune("pid", budget_per_parameter=1, seed=0, workers=2, scenarios=short(), storage=st, study_name="c")
    first = optuna.load_study(study_name="c", storage=st).trials[0].params
    for n, lo, hi, log in tune.search_space("pid"):
        assert first[n] == pytest.approx(np.sqrt(lo * hi) if log else (lo + hi) / 2, rel=1e-12)


def test_a_warm_start_from_a_preset_is_that_presets_gains_and_the_first_trial():
    import optuna

    start = tune.start_values("pid", "crazyflie_robust")
    assert tune.controller_from("pid", start).to_dict() == q.default_controller("pid", "crazyflie_robust").to_dict()
    st = optuna.storages.InMemoryStorage()
    reports = tune.fair_study(["pid"], tuner_seeds=(0,), budget_per_parameter=1, workers=2, scenarios=short(),
                              held_out=short((2,)), storage=st, start={"pid": start})
    first = optuna.load_study(study_name="pid-seed0", storage=st).trials[0].params
    assert first == pytest.approx({n: min(max(v, lo), hi) for (n, lo, hi, _), v in
                                   zip(tune.search_space("pid"), (start[n] for n, *_ in tune.search_space("pid")))})
    assert reports["pid"].runs[0].evaluations == 12
    # an option the preset does not hold (the observer's bandwidth) begins at the floor of its box
    observed = tune.start_values("smc_observer", "crazyflie_robust")
    assert observed["controller.position_observer_bandwidth"] == 2.0
    assert {k: v for k, v in observed.items() if not k.startswith("controller.")} == tune.start_values("smc", "crazyflie_robust")


def test_gftsmc_started_from_an_smc_carries_its_gains_with_the_terminal_terms_at_their_floors():
    smc = q.default_controller("smc", "crazyflie_flight_robust")
    start = tune.start_values("gftsmc", "smc/crazyflie_flight_robust")
    box = {n: (lo, hi) for n, lo, hi, _ in tune.search_space("gftsmc")}
    for group, law, axis in (("position", smc.position, 0), ("roll_pitch", smc.attitude, 0), ("yaw", smc.attitude, 2)):
        assert start[f"{group}.beta"] == law.c[axis] and start[f"{group}.k2"] == law.k[axis]
        assert start[f"{group}.eta"] == law.eta[axis] and start[f"{group}.phi"] == law.phi[axis]
        for n in ("alpha", "k1", "eps"):
            assert start[f"{group}.{n}"] == box[f"{group}.{n}"][0]
        assert start[f"{group}.gamma2"] == start[f"{group}.rho2"] == 0.95 == box[f"{group}.gamma2"][1]
    # the embedding's limit (docs/theory.md#gftsmc-smc-limit): with the exponents -> 1 and the terminal
    # terms -> 0 the GFTSMC's surface and virtual control become the SMC's
    e, de = np.array([0.05, -0.02, 0.01]), np.array([0.1, 0.05, -0.03])
    v_s, s_s = smc.position.evaluate(e, de)
    gaps = []
    for d in (1e-2, 1e-3, 1e-4):
        g = q.GFTSMC(alpha=d, beta=smc.position.c, k1=d, k2=smc.position.k, eta=smc.position.eta, phi=smc.position.phi,
                     gamma2=1 - d, rho2=1 - d, eps=d * 1e-2)
        v_g, s_g = g.evaluate(e, de)
        gaps.append(max(np.abs(v_g - v_s).max(), np.abs(s_g - s_s).max()))
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 2e-3


def test_a_start_that_names_no_preset_or_another_law_is_refused_by_name():
    with pytest.raises(ValueError, match=r"start must be PRESET or smc/PRESET with PRESET one of .*robust"):
        tune.start_values("gftsmc", "smc/fast")
    with pytest.raises(ValueError, match=r"a ntsmc run starts from its own law's preset"):
        tune.start_values("ntsmc", "smc/robust")


def test_an_interrupted_study_resumes_from_sqlite_without_rerunning_finished_trials(tmp_path):
    import optuna

    db = tmp_path / "tune.db"
    part = tune.tune("smc", budget_per_parameter=2, seed=1, workers=2, scenarios=short(), storage=str(db))
    url = f"sqlite:///{db}"
    stored = optuna.load_study(study_name="smc-seed1", storage=url).trials
    assert len(stored) == part.evaluations == 24
    full = tune.tune("smc", budget_per_parameter=4, seed=1, workers=2, scenarios=short(), storage=str(db))
    after = optuna.load_study(study_name="smc-seed1", storage=url).trials
    assert full.evaluations == len(after) == 48
    assert [t.params for t in after[:24]] == [t.params for t in stored]  # kept, not re-run
    assert full.cost <= part.cost
    again = tune.tune("smc", budget_per_parameter=4, seed=1, workers=2, scenarios=short(), storage=str(db))
    assert again.evaluations == 48 and again.cost == full.cost  # nothing left to do
    with pytest.raises(ValueError, match="was made with a different scenarios"):
        tune.tune("smc", budget_per_parameter=4, seed=1, workers=2, scenarios=short((7, 8)), storage=str(db))


def test_fair_study_scores_every_tuner_seed_on_held_out_seeds_and_picks_the_best():
    reports = tune.fair_study(["smc"], tuner_seeds=(0, 1, 2), budget_per_parameter=1, workers=2,
                              scenarios=short(), held_out=short((2, 3)))
    rep = reports["smc"]
    assert [r.seed for r in rep.runs] == [0, 1, 2]
    for r in rep.runs:
        assert r.held_out_cost == pytest.approx(tune.evaluate(r.controller, short((2, 3))), rel=1e-15)
    assert rep.best.held_out_cost == min(r.held_out_cost for r in rep.runs) == rep.spread()["best"]
    assert rep.spread()["worst"] >= rep.spread()["median"] >= rep.spread()["best"]
    d = tune.report_dict(reports, 1.0)
    assert d["variants"]["smc"]["tuned_parameters"] == 12 and len(d["variants"]["smc"]["runs"]) == 3
    assert "smc" in tune.report_table(reports)


def table_of(text: str, preset: str, kind: str):
    """The named entries of one tuned table of defaults.hpp: (name, position, roll/pitch, yaw); an
    absent clamp (Mellinger's limit) is written as the type's infinity."""
    m = re.search(rf"^template <class T> constexpr Tuned<T> {preset}_{kind}\[\] = \{{.*?$(.*?)^\}};$", text, re.M | re.S)
    assert m, (preset, kind)
    value = r"(T\([-0-9.e+]+\)|std::numeric_limits<T>::infinity\(\))"

    def number(v: str) -> float:
        return float("inf") if v.startswith("std::") else float(v[2:-1])

    return [(n, number(a), number(b), number(c))
            for n, a, b, c in re.findall(r'\{"(\w+)", ' + value + ", " + value + ", " + value + r"\}", m.group(1))]


def test_defaults_header_holds_the_parameters_default_controller_returns():
    text = HEADER.read_text()
    for preset in tune.PRESETS:
        for kind in tune.SHIPPED:
            entries = table_of(text, preset, kind)
            # by name, every parameter of the law's description once, in its order, then the options
            # of the variant chosen (the observer's bandwidth where the variant with it won)
            names = list(tune.parameter_names(kind))
            variant = kind if [n for n, *_ in entries] == names else f"{kind}_observer"
            assert [n for n, *_ in entries] == [n for n, *_ in tune.header_entries(kind, q.default_controller(kind), variant)]
            shipped = tune.header_entries(kind, q.default_controller(kind, preset), variant)
            assert [n for n, *_ in shipped] == [n for n, *_ in entries]
            np.testing.assert_allclose([v for _, *v in shipped], [v for _, *v in entries], rtol=1e-12)
            assert (q.default_controller(kind, preset).position_observer_bandwidth > 0) == (variant != kind)
    # the default is the set tuned in the paper vehicle's flight loop
    assert q.DEFAULT_PRESET == "paper_flight_robust"
    assert (q.default_controller("gftsmc") == q.default_controller("gftsmc", "paper_flight_robust")
            != q.default_controller("gftsmc", "robust"))
    # the baselines' sets are those their stored studies chose (docs/data, docs/theory.md#geometric)
    sys.path.insert(0, str(HEADER.parents[3] / "tools"))
    import write_defaults

    for name, preset in (("tune_robust_baselines_b60.json", "robust"), ("tune_nominal_baselines_b120.json", "nominal"),
                         ("tune_robust_incremental_b60.json", "robust"), ("tune_nominal_incremental_b120.json", "nominal")):
        report = json.loads((HEADER.parents[3] / "docs" / "data" / name).read_text())
        for kind, (ctl, _, _) in write_defaults.chosen(report).items():
            assert kind in tune.BASELINE_KINDS
            assert tune.header_values(kind, ctl) == pytest.approx(tune.header_values(kind, q.default_controller(kind, preset)),
                                                                 rel=1e-5), (name, kind)
    assert np.all(q.default_controller("gftsmc").position.gamma1 == 1.4)  # the paper's value, not tuned
    assert np.all(q.default_controller("gftsmc").attitude.rho1 == 1.4)


def _writer():
    """tools/write_defaults.py, the source checkout's defaults writer (not part of the package)."""
    import importlib.util

    path = Path(__file__).resolve().parents[2] / "tools" / "write_defaults.py"
    spec = importlib.util.spec_from_file_location("write_defaults", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_write_defaults_replaces_only_the_marked_block(tmp_path):
    writer = _writer()
    copy = tmp_path / "defaults.hpp"
    copy.write_text(HEADER.read_text())
    values = {n: float(i + 1) for i, (n, *_) in enumerate(tune.search_space("smc"))}
    ctl = tune.controller_from("smc", values)
    for preset, other in (("nominal", "robust"), ("robust", "nominal")):
        copy.write_text(HEADER.read_text())
        writer.write_defaults(copy, {"smc": (ctl, 1.5)}, "test budget", preset)
        new = copy.read_text()
        assert [n for n, *_ in table_of(new, preset, "smc")] == ["c", "k", "eta", "phi"]
        assert [v for _, *v in table_of(new, preset, "smc")] == [[1.0, 5.0, 9.0], [2.0, 6.0, 10.0], [3.0, 7.0, 11.0], [4.0, 8.0, 12.0]]
        assert "// test budget" in new and "held-out cost 1.5" in new
        for kind in ("gftsmc", "ntsmc", "pid"):  # the others are kept as they were
            assert table_of(new, preset, kind) == table_of(HEADER.read_text(), preset, kind)
        block = rf"// BEGIN {preset.upper()} GAINS.*// END {preset.upper()} GAINS"
        outside_old = re.sub(block, "", HEADER.read_text(), flags=re.S)
        outside_new = re.sub(block, "", new, flags=re.S)
        assert outside_old == outside_new  # the other preset's block among what is left as it was
        assert table_of(new, other, "smc") == table_of(HEADER.read_text(), other, "smc")
    with pytest.raises(ValueError, match="preset must be one of robust, nominal"):
        writer.write_defaults(copy, {"smc": (ctl, 1.5)}, "x", "tuned")
    with pytest.raises(AttributeError, match="use tools/write_defaults.py"):
        tune.write_defaults  # noqa: B018 - the old spelling says where it went


def _report(variants):
    """A tune.json-like report: {variant: [(seed, held-out cost, draws lost, kept cost, values)]}."""
    return {"variants": {v: {"best_seed": tune.VariantReport(v, [
        tune.TuneResult(v, sd, None, 0.0, 1, [0.0], held_out_cost=h, validation_divergences=n, held_out_kept_cost=k)
        for sd, h, n, k, _ in runs]).best.seed,
        "runs": [{"seed": sd, "held_out_cost": h, "validation_divergences": n, "held_out_kept_cost": k, "values": vals}
                 for sd, h, n, k, vals in runs]} for v, runs in variants.items()}}


def test_the_shipped_table_of_a_kind_is_its_best_variant_and_an_observer_is_written_as_an_option_row(tmp_path):
    writer = _writer()
    plain = tune.values_from("smc", q.default_controller("smc", "robust"))
    observed = dict(plain, **{"controller.position_observer_bandwidth": 7.5})
    # seeds that all lose a draw: the fewest lost, then the lowest cost on the draws kept
    failed = tune.FAILED
    rep = _report({"smc": [(0, failed, 2, 1.0, plain), (1, failed, 1, 9.0, plain), (2, failed, 1, 3.0, plain)]})
    assert rep["variants"]["smc"]["best_seed"] == 2
    # the observer variant wins where its held-out cost is lower, in the same report or another part of the study
    for reports in ([_report({"smc": [(0, 4.0, 0, 4.0, plain)], "smc_observer": [(0, 3.0, 0, 3.0, observed)]})],
                    [_report({"smc": [(0, 4.0, 0, 4.0, plain)]}), _report({"smc_observer": [(0, 3.0, 0, 3.0, observed)]})]):
        chosen = writer.chosen(*reports)
        ctl, cost, variant = chosen["smc"]
        assert variant == "smc_observer" and cost == 3.0 and ctl.position_observer_bandwidth == 7.5
    ctl, _, variant = writer.chosen(_report({"smc": [(0, 2.0, 0, 2.0, plain)],
                                             "smc_observer": [(0, 3.0, 0, 3.0, observed)]}))["smc"]
    assert variant == "smc" and ctl.position_observer_bandwidth == 0.0
    # an ablation variant of the kind is never shipped
    assert writer.chosen(_report({"gftsmc_saturated": [(0, 1.0, 0, 1.0, tune.values_from(
        "gftsmc_saturated", q.default_controller("gftsmc")))]})) == {}
    # the table carries the bandwidth as an option row, which default_controller_config applies
    copy = tmp_path / "defaults.hpp"
    copy.write_text(HEADER.read_text())
    writer.write_defaults(copy, {"smc": (tune.controller_from("smc_observer", observed), 3.0, "smc_observer")}, "test", "robust")
    rows = table_of(copy.read_text(), "robust", "smc")
    assert rows[-1] == ("position_observer_bandwidth", 7.5, 0.0, 0.0)
    assert [n for n, *_ in rows[:-1]] == list(tune.parameter_names("smc"))
    assert "held-out cost 3 (smc_observer)" in copy.read_text()


def test_checkpoints_are_the_best_so_far_candidates_at_log_spaced_marks():
    # costs 5, 3, 4, 2, 2.5, 1: the best so far falls at evaluations 1, 2, 4 and 6
    trials = [({"x": float(i)}, c, {}) for i, c in enumerate((5.0, 3.0, 4.0, 2.0, 2.5, 1.0))]
    # three marks: geomspace(1, 6, 3) = 1, 2.45, 6 -> 1, 2, 6 (evaluation 4's candidate is never a mark's best)
    assert tune.checkpoints(trials, 3) == [(1, 5.0, {"x": 0.0}), (2, 3.0, {"x": 1.0}), (6, 1.0, {"x": 5.0})]
    assert tune.checkpoints(trials, 1) == [(6, 1.0, {"x": 5.0})]
    # more marks than evaluations: every improvement once, at the evaluation it was made
    assert [m for m, _, _ in tune.checkpoints(trials, 50)] == [1, 2, 4, 6]
    assert tune.checkpoints([], 5) == []
    with pytest.raises(ValueError, match="per_run must be an integer >= 1"):
        tune.checkpoints(trials, 0)


def test_selection_along_a_run_takes_the_checkpoint_the_validation_scenarios_score_best():
    """Early stopping: a run whose last improvement on its training scenarios scores worse on the
    validation scenarios keeps the earlier candidate, with its validation cost."""
    aggressive = tune.values_from("smc", q.default_controller("smc"))  # its start-up peaks exceed the 5 N limit
    gentle = dict(aggressive, **{"position.eta": 0.1, "position.k": 0.1, "position.c": 0.1})
    val = short((2, 3))
    run = tune.TuneResult("smc", 0, tune.controller_from("smc", aggressive), 1.0, 2, [1.0],
                          trials=[(gentle, 2.0, {}), (aggressive, 1.0, {})])
    expect_gentle = tune.evaluate(tune.controller_from("smc", gentle), val)
    expect_aggressive = tune.evaluate(tune.controller_from("smc", aggressive), val)
    assert expect_gentle < expect_aggressive  # the premise: the training order is wrong for these scenarios
    tune.select_along_run("smc", run, val, workers=2)
    assert run.selected_at == 1 and run.cost == 2.0
    assert run.held_out_cost == pytest.approx(expect_gentle, rel=1e-15)
    assert tune.values_from("smc", run.controller) == pytest.approx(gentle, rel=1e-12)
    assert run.checkpoints == [[1.0, 2.0, pytest.approx(expect_gentle, rel=1e-15), gentle],
                               [2.0, 1.0, pytest.approx(expect_aggressive, rel=1e-15), aggressive]]


def test_fair_study_with_validation_selection_reports_where_each_run_was_stopped():
    reports = tune.fair_study(["smc"], tuner_seeds=(0, 1, 2), budget_per_parameter=2, workers=2,
                              scenarios=short(), held_out=short((2, 3)), select="validation")
    final = tune.fair_study(["smc"], tuner_seeds=(0, 1, 2), budget_per_parameter=2, workers=2,
                            scenarios=short(), held_out=short((2, 3)))
    for r, f in zip(reports["smc"].runs, final["smc"].runs):
        assert 1 <= r.selected_at <= r.evaluations
        assert r.held_out_cost == min(c[2] for c in r.checkpoints)
        assert r.held_out_cost <= f.held_out_cost  # the final candidate is one of the checkpoints
        assert r.checkpoints[-1][2] == pytest.approx(f.held_out_cost, rel=1e-12)
        assert tune.values_from("smc", tune.controller_from("smc", r.checkpoints[-1][3])) == \
            pytest.approx(tune.values_from("smc", f.controller), rel=1e-12)  # the last checkpoint is the final candidate
    run = tune.report_dict(reports, 1.0)["variants"]["smc"]["runs"][0]
    assert run["selected_at"] == reports["smc"].runs[0].selected_at and run["checkpoints"]
    assert "@" in tune.report_table(reports)
    with pytest.raises(ValueError, match="select must be one of final, validation"):
        tune.fair_study(["smc"], select="best")


def _flat(runs):
    return 1.0  # every candidate costs the same: every leg stalls as soon as its window is full


def test_ipop_restarts_when_a_leg_stalls_with_a_doubled_population_at_the_hand_counted_evaluations():
    """STSMC (9 parameters, population 10), 40 evaluations per parameter (360), a flat cost. Leg 0
    stalls once it holds more than max(10 x 10, 36) = 100 costs: at 110 (whole generations). Leg 1
    (population 20) stalls beyond max(200, 36): at 110 + 220 = 330. Leg 2 (40) gets the last 30."""
    tiny = [SHORT.replace(duration=0.05)]
    r = tune.tune("stsmc", budget_per_parameter=40, seed=0, workers=2, scenarios=tiny, objective=("flat", _flat),
                  restarts="ipop", storage=None)
    assert r.restarts == 2 and r.evaluations == 360
    import optuna

    st = optuna.storages.InMemoryStorage()
    r2 = tune.tune("stsmc", budget_per_parameter=40, seed=0, workers=2, scenarios=tiny, objective=("flat", _flat),
                   restarts="ipop", storage=st, study_name="ipop")
    legs = [t.user_attrs["leg"] for t in sorted(optuna.load_study(study_name="ipop", storage=st).trials,
                                                key=lambda t: t.number)]
    assert legs == [0] * 110 + [1] * 220 + [2] * 30
    assert [p for p, *_ in r2.trials] == [p for p, *_ in r.trials]  # storage changes nothing
    centre = r.trials[0][0]
    # a restart's mean is a random point of the box, not where the last leg was
    assert r.trials[110][0] != pytest.approx(r.trials[109][0], rel=0.05)
    assert centre == pytest.approx({n: (math.sqrt(lo * hi) if log else (lo + hi) / 2)
                                    for n, lo, hi, log in tune.search_space("stsmc")})
    # the rule itself: a 1 % fall over the window is not a stall, a 0.5 % fall is
    assert not tune._stalled([2.0] * 5 + [1.98] * 100, 10, 360)
    assert tune._stalled([2.0] * 5 + [1.99] * 100, 10, 360)
    assert not tune._stalled([2.0] * 100, 10, 360)  # a leg no longer than its window is not judged


def test_a_cost_that_is_not_a_number_counts_as_failed_and_the_run_ends():
    # a 0.05 s run has no sample after the wind: its cost is NaN, which Optuna would not accept
    tiny = [SHORT.replace(duration=0.05)]
    r = tune.tune("smc", budget_per_parameter=1, seed=0, workers=2, scenarios=tiny, objective=("nan", lambda runs: math.nan))
    assert r.evaluations == 12 and r.cost == tune.FAILED


@pytest.mark.slow
def test_an_interrupted_run_with_restarts_resumes_to_the_same_trials(tmp_path):
    tiny = [SHORT.replace(duration=0.05)]
    whole = tune.tune("stsmc", budget_per_parameter=40, seed=1, workers=2, scenarios=tiny, objective=("flat", _flat),
                      restarts="ipop")

    class Stop(Exception):
        pass

    def stop_at(n):
        def progress(name, done, total, best):
            if done >= n:
                raise Stop
        return progress

    db = str(tmp_path / "ipop.db")
    for n in (110, 200):  # at the first restart's boundary, then inside the second leg
        with pytest.raises(Stop):
            tune.tune("stsmc", budget_per_parameter=40, seed=1, workers=2, scenarios=tiny, objective=("flat", _flat),
                      restarts="ipop", storage=db, progress=stop_at(n))
    resumed = tune.tune("stsmc", budget_per_parameter=40, seed=1, workers=2, scenarios=tiny,
                        objective=("flat", _flat), restarts="ipop", storage=db)
    assert resumed.restarts == whole.restarts == 2
    import optuna

    stored = sorted(optuna.load_study(study_name="stsmc-seed1", storage=f"sqlite:///{db}").trials, key=lambda t: t.number)
    assert [t.user_attrs["leg"] for t in stored] == [0] * 110 + [1] * 220 + [2] * 30
    names = [n for n, *_ in tune.search_space("stsmc")]
    rows = lambda trials: np.array([[p[n] for n in names] for p, *_ in trials])  # noqa: E731
    # up to the second stop the runs are the same: a leg begun after a resume is the leg begun
    # without one (its sampler is new either way). Inside a leg, Optuna's sampler does not keep its
    # random state in the storage, so the rest of the interrupted leg is drawn afresh.
    np.testing.assert_array_equal(rows(resumed.trials)[:210], rows(whole.trials)[:210])
    np.testing.assert_array_equal(rows(resumed.trials)[330:], rows(whole.trials)[330:])
    with pytest.raises(ValueError, match="different restarts"):
        tune.tune("stsmc", budget_per_parameter=40, seed=1, workers=2, scenarios=tiny,
                  objective=("flat", _flat), storage=db)
    with pytest.raises(ValueError, match="restarts must be None or one of ipop"):
        tune.tune("stsmc", restarts="bipop")


def test_bad_arguments_are_errors_that_name_them():
    with pytest.raises(ValueError, match="controller must be one of"):
        tune.tune("lqr")
    with pytest.raises(ValueError, match="budget_per_parameter must be an integer >= 1"):
        tune.tune("smc", budget_per_parameter=0)
    with pytest.raises(ValueError, match="workers must be an integer >= 1"):
        tune.tune("smc", workers=0)


def test_reduced_study_end_to_end_from_the_command_line(tmp_path):
    """The procedure behind defaults.hpp, shrunk: two kinds, three tuner seeds, a short scenario;
    the header it writes builds the controllers it reports."""
    scen = tmp_path / "short.toml"
    from quadsmc import scenario_file as sf
    scen.write_text(sf.dumps(sf.Study(SHORT, {"smc": q.default_controller("smc")}, "short")))
    header = tmp_path / "defaults.hpp"
    header.write_text(HEADER.read_text())
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "quadsmc", "tune", "--controllers", "smc,pid", "--budget-per-parameter", "1",
                        "--tuner-seeds", "0,1,2", "--scenario", str(scen), "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "tools/write_defaults.py" in r.stdout
    w = subprocess.run([sys.executable, str(Path(__file__).resolve().parents[2] / "tools" / "write_defaults.py"),
                        str(out / "tune.json"), str(header)], capture_output=True, text=True)
    assert w.returncode == 0 and "wrote the nominal parameters of smc, pid" in w.stdout, w.stderr
    report = json.loads((out / "tune.json").read_text())
    for kind in ("smc", "pid"):
        v = report["variants"][kind]
        assert [run["seed"] for run in v["runs"]] == [0, 1, 2]
        best = min(v["runs"], key=lambda run: (run["held_out_cost"], run["seed"]))
        assert v["best_seed"] == best["seed"]
        ctl = tune.controller_from(kind, best["values"])
        written = [v for _, *values in table_of(header.read_text(), "nominal", kind) for v in values]
        np.testing.assert_allclose(written, tune.header_values(kind, ctl), rtol=1e-5)
    # the storage holds every tuner seed's study with its finished evaluations
    import optuna

    stored = optuna.load_study(study_name="smc-seed0", storage=f"sqlite:///{out / 'tune.db'}")
    assert len(stored.trials) == report["variants"]["smc"]["runs"][0]["evaluations"]
    assert stored.best_value == pytest.approx(report["variants"]["smc"]["runs"][0]["cost"], rel=1e-12)


def test_a_generation_spread_over_a_dask_cluster_tunes_as_the_local_run():
    distributed = pytest.importorskip("distributed")
    local = tune.tune("smc", budget_per_parameter=1, seed=3, workers=1, scenarios=short())
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            spread = tune.tune("smc", budget_per_parameter=1, seed=3, workers=1, scenarios=short(),
                               executor=client.get_executor())
    assert spread.history == local.history and spread.cost == local.cost
    assert tune.values_from("smc", spread.controller) == tune.values_from("smc", local.controller)


def test_the_search_space_names_only_parameters_the_laws_describe():
    # the tuner's boxes are its own (a search range, not the law's validity range); the names are the law's
    for kind, params in tune.LAWS.items():
        described = set(tune.parameter_names(kind))
        for p in params:
            names = {"p", "q"} if p.name == "p/q" else {p.name}
            assert names <= described, (kind, p.name)


def test_the_old_write_option_names_its_new_spelling_before_anything_runs(tmp_path, run_quadsmc):
    p = run_quadsmc("tune", "--controllers", "smc", "--write", "defaults.hpp", "--out", tmp_path / "t", cwd=tmp_path)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "--write moved out of the installed package" in p.stderr and "tools/write_defaults.py" in p.stderr
    assert not (tmp_path / "t").exists()  # refused before the study made its folder
