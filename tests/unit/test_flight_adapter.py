"""The flight-code adapter (docs/design.md#flight-adapter): quaternion and body rates to the controller's
Euler angles and Euler rates, against the rigid-body plant's own kinematics."""

import numpy as np
import pytest

import quadsmc as q


def test_euler_angles_round_trip_through_the_quaternion_and_its_sign():
    rng = np.random.default_rng(3)
    for _ in range(200):
        phi, psi = rng.uniform(-3.1, 3.1, 2)
        theta = rng.uniform(-1.45, 1.45)
        quat = q.quaternion_from_euler(phi, theta, psi)
        assert np.linalg.norm(quat) == pytest.approx(1.0, abs=1e-15)
        for sign in (1, -1):  # q and -q are the same attitude
            x = q.controller_state([1, 2, 3], [4, 5, 6], sign * quat, [0, 0, 0])
            np.testing.assert_allclose(x[3:6], [phi, theta, psi], atol=1e-9)
            np.testing.assert_array_equal(x[0:3], [1, 2, 3])
            np.testing.assert_array_equal(x[6:9], [4, 5, 6])


def test_quaternion_matches_the_rotation_the_plant_uses():
    """The third column of R(q) is the thrust direction of docs/theory.md#frames, hand-written here."""
    phi, theta, psi = 0.3, -0.2, 1.1
    w, a, b, c = q.quaternion_from_euler(phi, theta, psi)
    col3 = [2 * (a * c + w * b), 2 * (b * c - w * a), 1 - 2 * (a * a + b * b)]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    np.testing.assert_allclose(col3, [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct], atol=1e-15)


def test_euler_rates_are_the_rigid_body_plants_own_kinematics():
    rng = np.random.default_rng(4)
    params = q.QuadParams()
    for _ in range(100):
        eta = np.array([rng.uniform(-1, 1), rng.uniform(-1.3, 1.3), rng.uniform(-3, 3)])
        omega = rng.normal(0, 2, 3)
        x = q.controller_state(np.zeros(3), np.zeros(3), q.quaternion_from_euler(*eta), omega)
        state = np.concatenate([np.zeros(3), eta, np.zeros(3), omega])
        dx = q.plant_derivative(state, [6.4, 0, 0, 0], 0.0, np.zeros(6), params, model="rigid_body")
        np.testing.assert_allclose(x[9:12], dx[3:6], rtol=1e-12, atol=1e-12)


def test_euler_rates_match_the_derivative_of_a_simulated_rigid_body_attitude():
    """Along a simulated rigid-body run the adapter's Euler rates are the time derivative of the
    logged Euler angles (central differences, second order in the 1e-4 s step)."""
    sc = q.Scenario.paper().replace(plant="rigid_body", duration=1.0)
    r = q.simulate(sc, q.default_controller("gftsmc"))
    dt = sc.dt
    worst = 0.0
    for i in range(100, len(r.t) - 1, 97):
        x = q.controller_state(r.state[i, 0:3], r.state[i, 6:9], q.quaternion_from_euler(*r.state[i, 3:6]),
                               r.state[i, 9:12])
        fd = (r.state[i + 1, 3:6] - r.state[i - 1, 3:6]) / (2 * dt)
        worst = max(worst, np.max(np.abs(x[9:12] - fd)))
    assert worst < 1e-3, worst  # rates of order 1 rad/s; differences O(dt^2 * third derivative)


def test_bad_attitudes_are_reported_not_divided_by_zero():
    with pytest.raises(ValueError, match="quaternion is not of unit norm"):
        q.controller_state([0, 0, 0], [0, 0, 0], [2, 0, 0, 0], [0, 0, 0])
    near = q.quaternion_from_euler(0.0, 1.55, 0.0)
    with pytest.raises(ValueError, match="Euler-rate singularity"):
        q.controller_state([0, 0, 0], [0, 0, 0], near, [0, 0, 0])
    x = q.controller_state([0, 0, 0], [0, 0, 0], near, [0, 0, 0], max_pitch=1.56)
    assert x[4] == pytest.approx(1.55)
    with pytest.raises(ValueError, match="position must be finite"):
        q.controller_state([0, np.nan, 0], [0, 0, 0], [1, 0, 0, 0], [0, 0, 0])
    # a small drift of the norm (integration error of a flight stack) is renormalised
    x = q.controller_state([0, 0, 0], [0, 0, 0], 1.0005 * q.quaternion_from_euler(0.1, 0.2, 0.3), [0, 0, 0])
    np.testing.assert_allclose(x[3:6], [0.1, 0.2, 0.3], atol=1e-12)
