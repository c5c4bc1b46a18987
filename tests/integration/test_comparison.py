"""The paper comparison with the fairly tuned defaults (docs/methods.md#tuning): the orderings that
hold, on both plant models, computed from simulation results, and the tables' stability under
step refinement. What the comparison shows, including where GFTSMC does not win (NTSMC rejects
the wind better and settles the yaw faster), is written in docs/paper.md; both sides are
asserted here, so a change of the defaults that changes the verdict fails until the text does.
"""

import math

import pytest

import quadsmc as q

PLANTS = ["paper", "rigid_body"]


@pytest.fixture(scope="module", params=PLANTS)
def table(request):
    # the paper's setting: the set tuned on this exact scenario (the robust defaults are judged
    # under uncertainty, tests/studies/test_robust.py and test_robust_defaults_beat_the_nominal_set below)
    return q.compare(q.Scenario.paper().replace(plant=request.param),
                     controllers={k: q.default_controller(k, "nominal") for k in q.PAPER_KINDS})


def test_all_runs_complete(table):
    assert all(m["status"] == "ok" for m in table.values())


@pytest.mark.parametrize("channel", ["x", "y", "z", "yaw"])
def test_pid_is_the_slowest_to_settle(table, channel):
    ts = {k: m["settling_time"][channel] for k, m in table.items()}
    assert all(ts["pid"] > ts[k] for k in ("gftsmc", "ntsmc", "smc")), ts


@pytest.mark.parametrize("channel", ["x", "y", "z"])
def test_gftsmc_settles_the_position_fastest_of_all(table, channel):
    ts = {k: m["settling_time"][channel] for k, m in table.items()}
    assert min(ts, key=ts.get) == "gftsmc", ts


def test_ntsmc_settles_the_yaw_fastest(table):
    ts = {k: m["settling_time"]["yaw"] for k, m in table.items()}
    assert min(ts, key=ts.get) == "ntsmc", ts


@pytest.mark.parametrize("channel", ["x", "y", "z"])
def test_under_wind_ntsmc_beats_gftsmc_which_beats_smc_and_pid(table, channel):
    e = {k: m["max_disturbance_error"][channel] for k, m in table.items()}
    assert e["ntsmc"] < e["gftsmc"] < e["smc"] < e["pid"], e


def test_sliding_mode_laws_stay_within_the_input_limits_the_tuner_imposed(table):
    for k in ("gftsmc", "ntsmc", "smc"):
        peak = table[k]["peak_abs_U"]
        assert peak["U2"] <= 5.0 * 1.01 and peak["U3"] <= 5.0 * 1.01 and peak["U1"] <= 2 * 0.65 * 9.81 * 1.01, (k, peak)


def test_default_gftsmc_is_not_terminal_near_its_operating_point():
    """The nominal set's tuned position-loop eps is large: the error stays inside |e| <= eps, where the surface
    is the linear continuation of docs/theory.md#gftsmc, for nearly the whole run."""
    from quadsmc import report

    ctl = q.default_controller("gftsmc", "nominal")
    share = report.epsilon_share(ctl, q.simulate(q.Scenario.paper(), ctl, log_every=10))
    assert all(share[c]["share"] > 0.9 for c in ("x", "y", "z")), share


def test_tables_are_stable_when_dt_is_halved():
    coarse = q.compare(q.Scenario.paper())  # the robust defaults
    fine = q.compare(q.Scenario.paper().replace(dt=5e-5))
    for kind in q.PAPER_KINDS:
        for key, channels in (("settling_time", ("x", "y", "z", "yaw")), ("max_disturbance_error", ("x", "y", "z"))):
            for ch in channels:
                a, b = coarse[kind][key][ch], fine[kind][key][ch]
                if math.isinf(a) or math.isinf(b):
                    assert a == b, (kind, key, ch, a, b)
                    continue
                # within 2 %, plus one step (1e-4 s) of time resolution for settling times
                slack = 1e-4 if key == "settling_time" else 0.0
                assert abs(a - b) <= 0.02 * abs(a) + slack, (kind, key, ch, a, b)
