"""Plant models of docs/theory.md#plant: equilibria, free fall, small-angle agreement, hand-computed terms."""

import numpy as np
import pytest

import quadsmc as q

P = q.QuadParams()
ZERO_D = np.zeros(6)


@pytest.mark.parametrize("model", ["paper", "rigid_body"])
def test_hover_is_an_equilibrium(model):
    x = np.zeros(12)
    x[:3] = [1.0, -2.0, 3.0]  # anywhere, at rest, level
    dx = q.plant_derivative(x, [P.mass * P.gravity, 0, 0, 0], 0.0, ZERO_D, P, model)
    assert np.max(np.abs(dx)) < 1e-15


@pytest.mark.parametrize("model", ["paper", "rigid_body"])
def test_no_thrust_is_free_fall(model):
    dx = q.plant_derivative(np.zeros(12), np.zeros(4), 0.0, ZERO_D, P, model)
    expected = np.zeros(12)
    expected[8] = -9.81
    np.testing.assert_array_equal(dx, expected)


def test_thrust_direction_is_the_third_column_of_R():
    phi, theta, psi = 0.2, -0.3, 0.7
    x = np.zeros(12)
    x[3:6] = [phi, theta, psi]
    U1 = 8.0
    dx = q.plant_derivative(x, [U1, 0, 0, 0], 0.0, ZERO_D, P, "paper")
    c, s = np.cos, np.sin
    Rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    Ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    acc = (Rz @ Ry @ Rx)[:, 2] * U1 / P.mass - [0, 0, 9.81]
    np.testing.assert_allclose(dx[6:9], acc, rtol=1e-13, atol=1e-14)


def test_models_agree_to_first_order_for_small_angles_and_rates():
    rng = np.random.default_rng(1)
    U = [6.5, 0.02, -0.03, 0.001]
    for scale in (1e-2, 1e-3):
        x = np.zeros(12)
        x[3:6] = rng.uniform(-1, 1, 3) * scale
        x[9:12] = rng.uniform(-1, 1, 3) * scale
        diff = q.plant_derivative(x, U, 5.0, ZERO_D, P, "paper") - q.plant_derivative(x, U, 5.0, ZERO_D, P, "rigid_body")
        # Both share translation; rotation differs by terms of second order in angles and rates.
        assert np.max(np.abs(diff)) < 50 * scale**2


def test_models_differ_at_large_angles():
    x = np.zeros(12)
    x[3:6] = [0.8, 0.7, 0.0]
    x[9:12] = [0.5, 1.0, 2.0]
    a = q.plant_derivative(x, [6.5, 0, 0, 0], 0.0, ZERO_D, P, "paper")
    b = q.plant_derivative(x, [6.5, 0, 0, 0], 0.0, ZERO_D, P, "rigid_body")
    assert np.max(np.abs(a[3:6] - b[3:6])) > 0.5  # W(eta) is far from identity there


def test_rigid_body_gyroscopic_and_coriolis_terms_by_hand():
    # Level attitude: W = I, so Euler rates equal body rates and the equations read directly.
    p_, q_, r_ = 0.3, -0.4, 0.5
    Wr = 20.0
    x = np.zeros(12)
    x[9:12] = [p_, q_, r_]
    dx = q.plant_derivative(x, [6.0, 0, 0, 0], Wr, ZERO_D, P, "rigid_body")
    Ix, Iy, Iz, Jr = 7.5e-3, 7.5e-3, 1.3e-2, 6e-5
    # I w' = -w x (I w) - Jr Wr (w x e3), w x e3 = (q, -p, 0)
    expected = [((Iy - Iz) * q_ * r_ - Jr * Wr * q_) / Ix, ((Iz - Ix) * p_ * r_ + Jr * Wr * p_) / Iy, (Ix - Iy) * p_ * q_ / Iz]
    np.testing.assert_allclose(dx[9:12], expected, rtol=1e-13)
    # Signs: a positive net rotor speed and pitch rate q < 0 give a positive roll acceleration.
    assert dx[9] > (Iy - Iz) * q_ * r_ / Ix


def test_paper_model_torque_terms_by_hand():
    x = np.zeros(12)
    x[9:12] = [0.1, 0.2, 0.3]
    U = [6.0, 0.5, -0.4, 0.02]
    d = np.array([0, 0, 0, 0.1, 0.2, 0.3])
    dx = q.plant_derivative(x, U, 10.0, d, P, "paper")
    Ix, Iy, Iz, Jr, l = 7.5e-3, 7.5e-3, 1.3e-2, 6e-5, 0.23
    np.testing.assert_allclose(
        dx[9:12],
        [0.2 * 0.3 * (Iy - Iz) / Ix - Jr / Ix * 0.2 * 10 + l / Ix * 0.5 + 0.1,
         0.1 * 0.3 * (Iz - Ix) / Iy + Jr / Iy * 0.1 * 10 + l / Iy * -0.4 + 0.2,
         0.1 * 0.2 * (Ix - Iy) / Iz + 0.02 / Iz + 0.3],
        rtol=1e-13,
    )


def test_euler_rate_map_near_identity_and_singular_growth():
    np.testing.assert_allclose(q.euler_rates([0, 0, 0], [0.1, 0.2, 0.3]), [0.1, 0.2, 0.3])
    # psi_dot = (s_phi q + c_phi r) / c_theta grows without bound as theta -> pi/2
    near = q.euler_rates([0.0, 1.5707, 0.0], [0.0, 0.0, 1.0])
    assert near[2] > 1e3


def test_rigid_body_near_euler_singularity_stops_with_a_clear_status():
    s = q.Scenario.paper().replace(plant="rigid_body", duration=2.0,
                                   initial_state=[0, 0, 0, 0, 1.4, 0, 0, 0, 0, 0, 20.0, 0])
    r = q.simulate(s, q.default_controller("smc"))
    assert r.status == "diverged" and "tilt" in r.status_detail
    assert np.all(np.isfinite(r.state)) and r.stop_time < 2.0
