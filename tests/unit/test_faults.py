"""Numerical faults: each ends in a documented outcome — saturated but stable, or a
clear 'diverged' status with its time — and never a NaN in the outputs."""

import numpy as np
import pytest

import quadsmc as q

P = q.QuadParams()


def finite(r):
    for name in ("t", "state", "reference", "error", "U", "omega", "s_position", "s_attitude", "attitude_command",
                 "virtual_control"):
        assert np.all(np.isfinite(getattr(r, name))), name


def test_far_set_point_drives_the_tilt_limit_and_stays_stable():
    """Outcome: saturated but stable. The desired attitude is clamped to max_tilt; the filtered
    command may pass it by no more than the second-order filter's gain on bounded inputs, the L1
    norm of its impulse response (1 + r)/(1 − r) with r = exp(-pi zeta / sqrt(1 - zeta^2)) its
    step overshoot (0.15 % for zeta = 0.9, so a 0.31 % bound: the step overshoot alone bounds only
    monotone inputs); the vehicle arrives."""
    s = q.Scenario.paper().replace(reference=q.Reference(kind="hover", center=[30.0, -20.0, 2.0], yaw=0.0),
                                   disturbance=q.Disturbance(enabled=False), duration=20.0)
    ctl = q.default_controller("smc")
    r = q.simulate(s, ctl, log_every=10)
    finite(r)
    assert r.status == "ok" and r.metrics["tilt_limited_steps"] > 1000
    z = ctl.filter_damping
    ratio = np.exp(-np.pi * z / np.sqrt(1 - z * z)) if z < 1 else 0.0
    assert np.max(np.abs(r.attitude_command[:, :2])) <= ctl.max_tilt * (1 + ratio) / (1 - ratio) + 1e-12
    assert np.max(np.abs(r.state[:, 3:5])) < ctl.max_tilt + 0.1
    assert np.linalg.norm(r.error[-1, :3]) < 0.05


def test_diving_reference_holds_the_thrust_floor():
    """Outcome: saturated but stable. U1 never drops below m kappa g: thrust never points down."""
    s = q.Scenario.paper().replace(reference=q.Reference(kind="hover", center=[0.0, 0.0, -15.0]),
                                   disturbance=q.Disturbance(enabled=False), duration=15.0)
    ctl = q.default_controller("gftsmc")
    r = q.simulate(s, ctl, log_every=10)
    finite(r)
    assert r.status == "ok"
    assert np.min(r.U[:, 0]) >= P.mass * ctl.thrust_floor * P.gravity * (1 - 1e-12)
    assert np.min(r.U[:, 0]) < 0.5 * P.mass * P.gravity  # the floor was actually reached
    assert abs(r.error[-1, 2]) < 0.05


def test_rotor_saturation_is_counted_and_respected():
    """Outcome: saturated; with omega_max only 20 % above hover the default SMC still tracks
    the spiral, with the rotor limit active and every rotor speed within [omega_min, omega_max]."""
    limit = 1.2 * P.hover_rotor_speed
    s = q.Scenario.paper().replace(actuators=q.Actuators(model="rotors", omega_max=limit), duration=5.0)
    r = q.simulate(s, q.default_controller("smc"), log_every=10)
    finite(r)
    assert r.status == "ok"
    assert r.metrics["saturated_steps"] > 0
    assert r.omega.max() <= limit * (1 + 1e-12) and r.omega.min() >= 0.0
    assert np.linalg.norm(r.error[-1, :3]) < 0.1


def test_near_singular_euler_angles_on_the_rigid_body_stop_with_a_status():
    """Outcome: 'diverged' (tilt) before the Euler map's singularity at pi/2, with the time."""
    x0 = np.zeros(12)
    x0[4] = 1.3   # pitch
    x0[10] = 30.0  # body pitch rate, pushing through pi/2
    s = q.Scenario.paper().replace(plant="rigid_body", initial_state=x0, duration=1.0)
    r = q.simulate(s, q.default_controller("pid"))
    finite(r)
    assert r.status == "diverged" and "max_tilt" in r.status_detail
    assert 0.0 < r.stop_time < 0.05 and r.t[-1] == pytest.approx(r.stop_time)
    assert np.all(np.abs(r.state[:, 4]) <= s.bounds.max_tilt)


def test_wind_beyond_the_vehicle_stops_as_diverged_with_its_time():
    """Outcome: 'diverged'. A 60 m/s² wind against rotors limited to 1.5x hover cannot be
    rejected: the run stops when the position or speed leaves its bound."""
    s = q.Scenario.paper().replace(actuators=q.Actuators(model="rotors", omega_max=1.5 * P.hover_rotor_speed),
                                   disturbance=q.Disturbance(t_on=1.0, steady_position=[60.0, 0.0, 0.0]),
                                   bounds=q.DivergenceBounds(max_position=50.0), duration=30.0)
    r = q.simulate(s, q.default_controller("gftsmc"), log_every=10)
    finite(r)
    assert r.status == "diverged" and ("position" in r.status_detail or "speed" in r.status_detail)
    assert 1.0 < r.stop_time < 30.0


@pytest.mark.parametrize("kind", ["gftsmc", "ntsmc", "smc", "pid"])
def test_overflowing_vehicle_parameters_never_leak_nan(kind):
    """Outcome: 'diverged' (non-finite command) for a vehicle whose numbers overflow."""
    s = q.Scenario.paper().replace(vehicle=q.QuadParams(mass=1e300, Ixx=1e-300), duration=0.5)
    r = q.simulate(s, q.default_controller(kind))
    finite(r)
    assert r.status in ("ok", "diverged")
