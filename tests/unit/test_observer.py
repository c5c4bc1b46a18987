"""The disturbance observer any law can take (docs/theory.md#observer): the estimate of a constant
disturbance converges with the stated rate and does not depend on the control period; fed
forward, it removes the steady offset a mass mismatch leaves under the boundary-layer laws; it
does not take a limited command for a disturbance; and switched off it changes nothing."""

import numpy as np
import pytest

import quadsmc as q

HOVER = {"position": [0.0, 0.0, 1.0], "velocity": [0.0] * 3, "acceleration": [0.0] * 3,
         "yaw": 0.0, "yaw_rate": 0.0, "yaw_acceleration": 0.0}
D = np.array([0.6, -0.4, 0.3, 0.0, 0.0, 0.0])  # m/s², constant from t = 0


def hover_run(ctl, seconds, dt, disturbance=D, start=(0.0, 0.0, 1.0), ref=HOVER):
    """A Python loop of FlightController and plant_step (the exact model, so the only disturbance
    is D); returns times, the estimates d̂ and the outputs."""
    vehicle = q.QuadParams()
    fc = q.FlightController(ctl.replace(model=vehicle))
    x = np.zeros(12)
    x[0:3] = start
    ts, est, outs = [], [], []
    for k in range(int(round(seconds / dt)) + 1):
        out = fc.update(x, ref, dt=dt)
        ts.append(k * dt)
        est.append(out["disturbance_position"])
        outs.append(out)
        x = q.plant_step(x, out["U"], q.omega_r(out["omega"]), disturbance, vehicle, "paper", dt)
    return np.array(ts), np.array(est), outs, x


def test_a_constant_disturbance_is_estimated_within_the_stated_bounds():
    """ω_o = 20 rad/s: within 2e-3 m/s² on every axis after 1 s, within 1e-6 after 3 s (the double
    pole at −ω_o leaves (1 + ω_o t) e^(−ω_o t) of the initial error; the closed loop's own
    transient, through the attitude lag, is slower and sets these bounds)."""
    ctl = q.default_controller("smc", "nominal").replace(position_observer_bandwidth=20.0)
    t, est, _, x = hover_run(ctl, 3.0, 1e-3)
    err = np.abs(est - D[:3])
    assert err[0].max() == pytest.approx(np.abs(D[:3]).max())  # d̂ starts at 0
    assert err[t >= 1.0].max() < 2e-3
    assert err[-1].max() < 1e-6
    assert np.abs(x[0:3] - [0, 0, 1]).max() < 1e-6  # and the vehicle holds its point


def test_the_estimate_converges_under_step_refinement():
    """The gains come from β = exp(−ω_o h), so the observer's own poles do not move with h; what
    remains is the first-order error of holding the delivered acceleration over a step while the
    attitude still turns: halving h halves the change (ratio of successive differences near 2),
    and by 0.6 s the estimates of h = 1, 0.5 and 0.25 ms agree within 1 % of |d|."""
    ctl = q.default_controller("smc", "nominal").replace(position_observer_bandwidth=20.0)
    runs = [hover_run(ctl, 0.6, h) for h in (1e-3, 5e-4, 2.5e-4)]
    at = lambda run, tt: run[1][np.argmin(abs(run[0] - tt))]  # noqa: E731
    d1 = np.abs(at(runs[0], 0.1) - at(runs[1], 0.1)).max()
    d2 = np.abs(at(runs[1], 0.1) - at(runs[2], 0.1)).max()
    assert 1.5 < d1 / d2 < 3.0
    for run in runs[1:]:
        np.testing.assert_allclose(at(run, 0.6), at(runs[0], 0.6), atol=0.01 * np.abs(D[:3]).max())


@pytest.mark.parametrize("kind", ["gftsmc", "ntsmc", "smc"])
def test_with_the_observer_a_plant_ten_percent_lighter_than_the_model_leaves_no_steady_offset(kind):
    """The paper scenario with the plant 10 % lighter than the controller's model: the
    boundary-layer laws keep a steady offset of tens of millimetres in z after the wind; with the
    observer (ω_o = 20 rad/s) the mean error over the last 3 s is below 0.2 mm on every axis."""
    sc = q.Scenario.paper()
    model = sc.vehicle
    light = sc.replace(vehicle=model.replace(mass=0.9 * model.mass))
    base = q.default_controller(kind, "nominal").replace(model=model)  # the set whose offsets the bounds were read on
    window = slice(None)
    off = {}
    for w in (0.0, 20.0):
        r = q.simulate(light, base.replace(position_observer_bandwidth=w))
        assert r.status == "ok"
        window = r.t > sc.duration - 3.0
        off[w] = np.abs(r.error[window, :3].mean(axis=0))
    assert off[0.0][2] > 0.02  # metres: the offset without the observer
    assert off[20.0].max() < 2e-4


def test_a_limited_command_is_not_taken_for_a_disturbance():
    """A 6 m step with a 0.2 rad tilt limit and no disturbance: the observer learns from the
    acceleration the limited command delivers, so d̂ stays near the true 0 while the limit holds
    (learning from the unlimited command would read the whole deficit as a disturbance)."""
    ctl = q.default_controller("smc", "nominal").replace(position_observer_bandwidth=20.0, max_tilt=0.2)
    t, est, outs, _ = hover_run(ctl, 1.5, 1e-3, disturbance=np.zeros(6), start=(-6.0, 0.0, 1.0))
    limited = np.array([bool(o["tilt_limited"]) for o in outs])
    deficit = np.array([np.linalg.norm(o["virtual_control"][:2]) for o in outs])  # m/s² asked, ~2 delivered
    late = limited & (t > 0.8)
    assert late.sum() > 400 and deficit[late].min() > 20.0  # the limit holds, far from what is asked
    # while the tilt turns to its limit d̂ sees the attitude lag (a real, passing disturbance);
    # then it settles to the true 0 although the command stays limited
    assert np.abs(est[limited]).max() < 0.05 * deficit[limited].max()
    assert np.abs(est[late]).max() < 0.1


def test_observers_off_in_some_lanes_of_a_pack_leave_those_lanes_bit_for_bit():
    """The batch engine packs runs with and without the observer together; the lanes without
    it give what they give alone."""
    sc = q.Scenario.paper().replace(duration=6.0)
    base = q.default_controller("gftsmc")
    mixed = q.montecarlo(sc, {"plain": base, "observed": base.replace(position_observer_bandwidth=20.0,
                                                                        attitude_observer_bandwidth=50.0)},
                         n=6, seed=2, progress=False)
    alone = q.montecarlo(sc, {"plain": base}, n=6, seed=2, progress=False)
    cols = [c for c in alone.columns if c.startswith(("settling_time", "max_disturbance_error", "itae", "tv"))]
    np.testing.assert_array_equal(mixed[mixed.controller == "plain"][cols].to_numpy(), alone[cols].to_numpy())
    assert not np.array_equal(mixed[mixed.controller == "observed"][cols].to_numpy(), alone[cols].to_numpy())


@pytest.mark.parametrize("key,value", [("position_observer_bandwidth", -1.0), ("attitude_observer_bandwidth", 2e4),
                                       ("position_observer_bandwidth", float("nan"))])
def test_a_bad_bandwidth_is_a_value_error_naming_it_and_its_range(key, value):
    with pytest.raises(ValueError, match=rf"controller\.{key} must be in \[0, 1e4\] rad/s"):
        q.default_controller("smc").replace(**{key: value})
