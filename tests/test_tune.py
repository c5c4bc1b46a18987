"""The fair tuning procedure: same optimiser, budget, cost and limits for every controller."""

import re
from pathlib import Path

import numpy as np
import pytest

import quadsmc as q
from quadsmc import tune

ROOT = Path(__file__).resolve().parents[1]
HEADER = ROOT / "cpp" / "include" / "quadsmc" / "defaults.hpp"


def test_cost_is_itae_plus_chattering_plus_limit_penalty_by_hand():
    m = {"itae": {"x": 0.1, "y": 0.2, "z": 0.3, "yaw": 0.4},
         "control_variation": {"U1": 9.0, "U2": 5.0, "U3": 7.0, "U4": 9.0},
         "peak_abs_U": {"U1": 1.0, "U2": 6.0, "U3": 1.0, "U4": 0.6}}
    # U2 exceeds its 5 N limit by 20 %, U4 its 0.3 N m limit by 100 %
    expected = 1.0 + tune.TV_WEIGHT * 12.0 + 10.0 * (0.2 + 1.0)
    assert tune.cost_of([m, m], ["ok", "ok"]) == pytest.approx(expected)
    assert tune.cost_of([m], ["diverged"]) == 1e6


def test_gain_vector_round_trip_for_every_kind():
    for kind in tune.TUNED:
        lo, hi = tune.bounds(kind)
        x = np.sqrt(lo * hi)
        ctl = tune.gains_from_vector(kind, x)
        np.testing.assert_allclose(tune.vector_from_gains(kind, ctl), x, rtol=1e-15)
        n = len(tune.TUNED[kind][0])
        assert len(x) == 3 * n  # position, roll/pitch, yaw


def test_search_is_deterministic_and_independent_of_the_worker_count():
    short = [q.Scenario.paper().replace(duration=2.0, dt=5e-4, disturbance=q.Disturbance(t_on=1.0, seed=s)) for s in (0, 1)]
    a = tune.tune("smc", generations=2, population=4, elite=2, seed=3, workers=1, scenarios=short)
    b = tune.tune("smc", generations=2, population=4, elite=2, seed=3, workers=2, scenarios=short)
    assert a.cost == b.cost and a.controller == b.controller and a.evaluations == 8
    assert a.history == sorted(a.history, reverse=True)  # the best cost never gets worse
    assert a.cost == pytest.approx(tune.evaluate(a.controller, short), rel=1e-15)


def test_same_budget_for_everyone_and_bad_arguments_are_errors():
    with pytest.raises(ValueError, match="kind must be one of"):
        tune.tune("lqr")
    with pytest.raises(ValueError, match="elite must be <= population"):
        tune.tune("smc", population=4, elite=5)
    with pytest.raises(ValueError, match="generations must be an integer >= 1"):
        tune.tune("smc", generations=0)


def test_defaults_header_holds_the_gains_default_controller_returns():
    text = HEADER.read_text()
    for kind in tune.TUNED:
        m = re.search(rf"constexpr T tuned_{kind}\[(\d+)\] = \{{(.*?)\}};", text)
        assert m, kind
        values = [float(v) for v in re.findall(r"T\(([-0-9.e+]+)\)", m.group(2))]
        assert len(values) == int(m.group(1))
        np.testing.assert_allclose(tune.vector_from_gains(kind, q.default_controller(kind)), values, rtol=1e-12)


def test_write_defaults_replaces_only_the_marked_block(tmp_path):
    copy = tmp_path / "defaults.hpp"
    copy.write_text(HEADER.read_text())
    ctl = tune.gains_from_vector("smc", np.arange(1.0, 10.0))
    tune.write_defaults(copy, {"smc": tune.TuneResult("smc", ctl, 1.5, 10, [1.5])}, "test budget")
    new = copy.read_text()
    assert "T(1), T(2), T(3), T(4), T(5), T(6), T(7), T(8), T(9)" in new and "// test budget" in new
    for kind in ("gftsmc", "ntsmc", "pid"):  # the others are kept as they were
        line = re.search(rf"^template <class T> constexpr T tuned_{kind}.*$", HEADER.read_text(), re.M).group(0)
        assert line in new
    outside_old = re.sub(r"// BEGIN TUNED GAINS.*// END TUNED GAINS", "", HEADER.read_text(), flags=re.S)
    outside_new = re.sub(r"// BEGIN TUNED GAINS.*// END TUNED GAINS", "", new, flags=re.S)
    assert outside_old == outside_new
