"""The paper comparison with the fairly tuned defaults (issue 3): the orderings that hold, on both
plant models, computed from simulation results, and the tables' stability under step refinement.

What the paper claims and the fair tuning does *not* reproduce is documented in README.md
("What the comparison shows"): conventional SMC settles the position faster than GFTSMC and
rejects the wind better. Those comparisons are not asserted either way here.
"""

import math

import pytest

import quadsmc as q

PLANTS = ["paper", "rigid_body"]


@pytest.fixture(scope="module", params=PLANTS)
def table(request):
    return q.compare(q.Scenario.paper().replace(plant=request.param))


def test_all_runs_complete(table):
    assert all(m["status"] == "ok" for m in table.values())


@pytest.mark.parametrize("channel", ["x", "y", "z", "yaw"])
def test_pid_is_the_slowest_to_settle(table, channel):
    ts = {k: m["settling_time"][channel] for k, m in table.items()}
    assert all(ts["pid"] > ts[k] for k in ("gftsmc", "ntsmc", "smc")), ts


@pytest.mark.parametrize("channel", ["x", "y", "z", "yaw"])
def test_gftsmc_settles_faster_than_ntsmc_and_pid(table, channel):
    ts = {k: m["settling_time"][channel] for k, m in table.items()}
    assert ts["gftsmc"] < ts["ntsmc"] and ts["gftsmc"] < ts["pid"], ts


def test_gftsmc_settles_yaw_fastest_of_all(table):
    ts = {k: m["settling_time"]["yaw"] for k, m in table.items()}
    assert min(ts, key=ts.get) == "gftsmc", ts


@pytest.mark.parametrize("channel", ["x", "y", "z"])
def test_gftsmc_rejects_the_wind_better_than_ntsmc_and_pid(table, channel):
    e = {k: m["max_disturbance_error"][channel] for k, m in table.items()}
    assert e["gftsmc"] < e["ntsmc"] and e["gftsmc"] < e["pid"], e


def test_tables_are_stable_when_dt_is_halved():
    coarse = q.compare(q.Scenario.paper())
    fine = q.compare(q.Scenario.paper().replace(dt=5e-5))
    for kind in q.CONTROLLER_KINDS:
        for key, channels in (("settling_time", ("x", "y", "z", "yaw")), ("max_disturbance_error", ("x", "y", "z"))):
            for ch in channels:
                a, b = coarse[kind][key][ch], fine[kind][key][ch]
                if math.isinf(a) or math.isinf(b):
                    assert a == b, (kind, key, ch, a, b)
                    continue
                # within 2 %, plus one step (1e-4 s) of time resolution for settling times
                slack = 1e-4 if key == "settling_time" else 0.0
                assert abs(a - b) <= 0.02 * abs(a) + slack, (kind, key, ch, a, b)
