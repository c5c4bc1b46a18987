"""Every metric the project reports (docs/methods.md#metrics), recomputed here from the logged samples of
real runs with every step logged, and the study summary on a hand-made table. The C++ side of
the same check is tests/cpp/test_metrics.cpp."""

import math

import numpy as np
import pandas as pd
import pytest

import quadsmc as q
from quadsmc import objectives, report, study

CH = ("x", "y", "z", "yaw")
U = ("U1", "U2", "U3", "U4")


def settling_by_hand(t, e, t_on, tol):
    """Smallest sample time t_k such that |e(t_j)| <= tol for every sample t_k <= t_j < t_on."""
    before = t < t_on
    bad = np.nonzero(np.abs(e[before]) > tol)[0]
    if len(bad) == 0:
        return 0.0
    if bad[-1] == np.count_nonzero(before) - 1:
        return math.inf
    return t[bad[-1] + 1]


def run(kind, scenario):
    return q.simulate(scenario, q.default_controller(kind), log_every=1, engine="scalar")


SCENARIOS = {
    "paper": q.Scenario.paper(),
    # windows moved off their defaults, a shorter run, the rigid body and rotors that clip
    "windows": q.Scenario.paper().replace(
        duration=7.0, plant="rigid_body",
        metrics=q.MetricSettings(tol_position=0.02, tol_yaw=0.005, error_window_start=0.5, error_window_end=6.0,
                                 variation_window_start=0.25, variation_window_end=6.5),
        disturbance=q.Scenario.paper().disturbance.replace(t_on=4.0),
        actuators=q.Actuators(model="rotors", omega_max=350.0)),  # the defaults reach it at the start
}


@pytest.mark.parametrize("kind", ["gftsmc", "smc"])
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_every_metric_recomputed_from_the_logged_samples(kind, name):
    sc = SCENARIOS[name]
    r = run(kind, sc)
    m, ms = r.metrics, sc.metrics
    t, e, dt = r.t, r.error, sc.dt
    assert r.ok and len(t) == sc.steps + 1
    t_on = sc.disturbance.t_on
    for i, ch in enumerate(CH):
        tol = ms.tol_position if i < 3 else ms.tol_yaw
        assert m["settling_time"][ch] == pytest.approx(settling_by_hand(t, e[:, i], t_on, tol), abs=1e-12), ch
        after = t >= t_on
        assert m["max_disturbance_error"][ch] == np.max(np.abs(e[after, i])), ch
        # signed mean after the onset: the steady offset (sums of 5e4 doubles: rounding ~1e-11 of the peak)
        assert m["mean_disturbance_error"][ch] == pytest.approx(np.mean(e[after, i]), abs=1e-10 * np.max(np.abs(e[after, i]))), ch
        w = (t >= ms.error_window_start) & (t <= ms.error_window_end)
        ae = np.abs(e[w, i])
        # the library sums 1e5 doubles in order: rounding up to n eps = 2e-11 relative
        assert m["rmse"][ch] == pytest.approx(np.sqrt(np.mean(ae ** 2)), rel=1e-10), ch
        assert m["iae"][ch] == pytest.approx(np.sum(ae) * dt, rel=1e-10), ch
        # ITAE weighs each sample by its time: the tuner's objective
        assert m["itae"][ch] == pytest.approx(np.sum(ae * t[w]) * dt, rel=1e-10), ch
    v = (t >= ms.variation_window_start) & (t <= ms.variation_window_end)
    tv = np.abs(np.diff(r.U[v], axis=0)).sum(axis=0)
    for i, u in enumerate(U):
        assert m["control_variation"][u] == pytest.approx(tv[i], rel=1e-10, abs=1e-15), u
        assert m["peak_abs_U"][u] == np.max(np.abs(r.U[:, i])), u
    assert m["peak_rotor_speed"] == np.max(r.omega)
    if sc.actuators.model == "rotors":  # clipped at omega_max: the samples at the limit
        at_limit = np.any(r.omega >= sc.actuators.omega_max, axis=1) | np.any(r.omega <= sc.actuators.omega_min, axis=1)
        assert m["saturated_steps"] == np.count_nonzero(at_limit) > 0
    else:  # ideal: a negative square of the inverse mixing is clipped to a zero speed
        assert m["saturated_steps"] == np.count_nonzero(np.any(r.omega == 0.0, axis=1))


def test_an_error_exactly_at_the_tolerance_counts_as_settled():
    """docs/methods.md#metrics: |e| <= tol is settled. The tolerance is set to the largest |e_x| after
    2 s, so one sample sits exactly on it: that sample must not count as a violation."""
    sc = q.Scenario.paper()
    r = run("smc", sc)
    t, ex = r.t, np.abs(r.error[:, 0])
    tail = (t >= 2.0) & (t < sc.disturbance.t_on)
    tol = float(np.max(ex[tail]))
    k = np.nonzero(tail & (ex == tol))[0][0]  # the sample exactly on the tolerance
    tight = q.simulate(sc.replace(metrics=sc.metrics.replace(tol_position=tol)), q.default_controller("smc"),
                       log_every=1, engine="scalar")
    got = tight.metrics["settling_time"]["x"]
    assert got == pytest.approx(settling_by_hand(t, r.error[:, 0], sc.disturbance.t_on, tol), abs=1e-12)
    assert got <= t[k]  # counting |e| = tol as a violation would put it after that sample


def test_a_run_that_never_settles_reports_inf_and_a_run_without_wind_nan():
    sc = q.Scenario.paper().replace(metrics=q.MetricSettings(tol_position=1e-9))
    r = run("gftsmc", sc)
    assert all(math.isinf(r.metrics["settling_time"][c]) for c in ("x", "y", "z"))
    calm = run("gftsmc", q.Scenario.paper().replace(disturbance=q.Disturbance(enabled=False), duration=3.0))
    assert all(math.isnan(calm.metrics["max_disturbance_error"][c]) for c in CH)
    assert all(math.isnan(calm.metrics["mean_disturbance_error"][c]) for c in CH)
    # without wind every sample is "before the wind": settling is judged over the whole run
    assert calm.metrics["settling_time"]["z"] == pytest.approx(settling_by_hand(calm.t, calm.error[:, 2], math.inf, 0.01),
                                                               abs=1e-12)


def test_share_inside_eps_recomputed_from_the_logged_errors():
    ctl = q.default_controller("gftsmc")
    r = q.simulate(q.Scenario.paper(), ctl, log_every=1, engine="scalar")
    share = report.epsilon_share(ctl, r)
    for i, ch in enumerate(CH):
        eps = ctl.position.eps[i] if i < 3 else ctl.attitude.eps[2]
        inside = sum(1 for v in r.error[:, i] if abs(v) <= eps)
        assert share[ch]["eps"] == eps
        assert share[ch]["share"] == pytest.approx(inside / len(r.t), rel=1e-15)
    assert report.epsilon_share(q.default_controller("smc"), r) == {}


def percentile_by_hand(values, p):
    """Linear interpolation between order statistics at rank p/100 (n - 1)."""
    v = sorted(values)
    rank = p / 100 * (len(v) - 1)
    lo = int(math.floor(rank))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (rank - lo) * (v[hi] - v[lo])


def test_summary_on_a_hand_made_table_with_nan_inf_and_never_settled_rows():
    inf, nan = math.inf, math.nan
    table = pd.DataFrame({
        "controller": ["a"] * 6 + ["b"] * 4,
        "status": ["ok", "ok", "ok", "ok", "ok", "diverged", "ok", "ok", "ok", "ok"],
        "settling_time_x": [1.0, 2.0, inf, 4.0, 3.0, nan, 0.5, inf, inf, 0.7],
        "max_disturbance_error_x": [0.01, 0.02, 0.2, 0.04, 0.03, nan, 0.001, 0.06, 0.05, 0.002],
        "rmse_x": [0.1, 0.2, 0.3, 0.4, 0.5, nan, 0.01, 0.02, 0.03, 0.04],
        "other": list(range(10)),
    })
    s = study.summary(table, bound=0.05).set_index(["controller", "metric"])
    assert set(s.index.get_level_values("metric")) == {"settling_time_x", "max_disturbance_error_x", "rmse_x"}
    a_set = s.loc[("a", "settling_time_x")]
    settled = [1.0, 2.0, 4.0, 3.0]  # finite ones: inf (never) and NaN (diverged) left out
    assert a_set["median"] == 2.5
    assert a_set["p5"] == pytest.approx(percentile_by_hand(settled, 5), rel=1e-15)
    assert a_set["p95"] == pytest.approx(percentile_by_hand(settled, 95), rel=1e-15) == pytest.approx(3.85)
    assert a_set["settled"] == "4/6" and a_set["share_ok"] == pytest.approx(4 / 6) and a_set["diverged"] == 1
    a_err = s.loc[("a", "max_disturbance_error_x")]
    assert a_err["median"] == 0.03 and a_err["p95"] == pytest.approx(percentile_by_hand([0.01, 0.02, 0.2, 0.04, 0.03], 95))
    assert a_err["share_ok"] == pytest.approx(4 / 6)  # 0.2 over the bound and the NaN count as not within it
    assert a_err["settled"] == ""
    b_set = s.loc[("b", "settling_time_x")]
    assert b_set["median"] == pytest.approx(0.6) and b_set["settled"] == "2/4" and b_set["diverged"] == 0
    b_rmse = s.loc[("b", "rmse_x")]
    assert b_rmse["p5"] == pytest.approx(percentile_by_hand([0.01, 0.02, 0.03, 0.04], 5))
    assert b_rmse["share_ok"] == 1.0


def test_summary_of_a_never_settled_controller_is_nan_not_an_error():
    table = pd.DataFrame({"controller": ["c", "c"], "status": ["ok", "ok"], "settling_time_y": [inf := math.inf, inf]})
    s = study.summary(table).iloc[0]
    assert math.isnan(s["median"]) and math.isnan(s["p95"]) and s["settled"] == "0/2" and s["share_ok"] == 0.0


def test_the_series_metrics_of_other_simulators_agree_with_the_cpp_metrics():
    """objectives.series_metrics (RotorPy and the firmware in the loop) on a quadsmc run's logged
    samples gives what the C++ accumulator gave from every step."""
    sc = q.Scenario.paper()
    r = run("gftsmc", sc)
    m = objectives.series_metrics(r.t, r.error, sc.disturbance.t_on, sc.metrics.tol_position)
    for ch in ("x", "y", "z"):
        assert m[f"settling_{ch}"] == pytest.approx(r.metrics["settling_time"][ch], abs=1e-12)
    assert m["max_error"] == max(r.metrics["max_disturbance_error"][c] for c in ("x", "y", "z"))


def test_a_settling_time_is_the_decimal_sample_instant():
    """k·dt in binary is 0.5186000000000001 for k = 5186, dt = 1e-4; the metric is the sample
    instant itself, the double nearest 0.5186, so that it prints as the instant it is."""
    r = q.simulate(q.Scenario.paper(), q.default_controller("gftsmc"))
    dt = q.Scenario.paper().dt
    for ch, t in r.metrics["settling_time"].items():
        k = round(t / dt)
        assert t == float(f"{k * dt:.10f}"), (ch, t)  # exactly the decimal instant
        assert abs(t - k * dt) <= 2e-16 * max(1.0, t)  # and within an ulp of k·dt
        assert len(repr(t)) <= 8, (ch, repr(t))
