"""The Crazyflie 2.x as a reference vehicle (docs/theory.md#crazyflie): the numbers the library carries
against drone-models' own data, our plant's derivatives against drone_models.first_principles at
random states and commands, the x layout's mixing and the identified rotor curves by hand, and hover."""

import inspect
import warnings

import numpy as np
import pytest

import quadsmc as q

drone_models = pytest.importorskip("drone_models")
from drone_models.core import load_params  # noqa: E402
from drone_models.first_principles import dynamics  # noqa: E402
from drone_models.utils.rotation import ang_vel2quat_dot  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

RAD_PER_RPM = np.pi / 30
VARIANTS = q.CRAZYFLIE_VARIANTS


def published(variant: str) -> dict:
    """The keyword arguments drone_models.first_principles.dynamics takes, as the package loads them."""
    names = set(inspect.signature(dynamics).parameters)
    return {k: v for k, v in load_params("first_principles", variant).items() if k in names}


def test_the_library_lists_every_variant_drone_models_publishes():
    import tomllib
    from pathlib import Path

    with open(Path(drone_models.__file__).parent / "data" / "params.toml", "rb") as f:
        data = tomllib.load(f)
    assert sorted(VARIANTS) == sorted(data)


@pytest.mark.parametrize("variant", VARIANTS)
def test_every_number_the_library_carries_is_drone_models_own(variant):
    raw = load_params("first_principles", variant)
    p, a = q.QuadParams.crazyflie(variant), q.Actuators.crazyflie(variant)
    assert p.mass == raw["mass"] and p.layout == "x"
    assert p.moment_arm == pytest.approx(raw["L"], rel=1e-15)
    np.testing.assert_array_equal([p.Ixx, p.Iyy, p.Izz], np.diag(raw["J"]))
    assert np.count_nonzero(raw["J"] - np.diag(np.diag(raw["J"]))) == 0  # the carried diagonal is the whole matrix
    assert p.gravity == -raw["gravity_vec"][2] and p.rotor_inertia == raw["prop_inertia"]
    # curves: f = a + b rpm + c rpm^2 with a = 0 (the library has no constant term); rpm = ω / (π/30)
    assert raw["rpm2thrust"][0] == 0 and raw["rpm2torque"][0] == 0
    assert p.thrust_coeff_linear == pytest.approx(raw["rpm2thrust"][1] / RAD_PER_RPM, rel=1e-14)
    assert p.thrust_coeff == pytest.approx(raw["rpm2thrust"][2] / RAD_PER_RPM**2, rel=1e-14)
    assert p.drag_coeff_linear == pytest.approx(raw["rpm2torque"][1] / RAD_PER_RPM, rel=1e-14)
    assert p.drag_coeff == pytest.approx(raw["rpm2torque"][2] / RAD_PER_RPM**2, rel=1e-14)
    drag = np.diag(raw["drag_matrix"])
    assert p.air_drag_linear == -drag[0] == -drag[1]
    assert p.air_drag_linear + p.air_drag_axial == pytest.approx(-drag[2], rel=1e-14)
    assert np.array_equal(raw["mixing_matrix"], [[-1, -1, 1, 1], [-1, 1, 1, -1], [-1, 1, -1, 1]])
    # motors: the published per-motor thrust range and the identified first-order rotor dynamics
    thrust = lambda w: p.thrust_coeff_linear * w + p.thrust_coeff * w * w  # noqa: E731
    assert a.model == "rotors"
    assert thrust(a.omega_min) == pytest.approx(raw["thrust_min"], rel=1e-12)
    assert thrust(a.omega_max) == pytest.approx(raw["thrust_max"], rel=1e-12)
    assert a.motor_time_constant == pytest.approx(1 / raw["rotor_dyn_coef_simple"], rel=1e-15)


def _random_case(rng):
    eta = rng.uniform([-0.8, -0.8, -3.0], [0.8, 0.8, 3.0])
    pos, vel, rates = rng.normal(size=3), 2 * rng.normal(size=3), 3 * rng.normal(size=3)
    rpm = rng.uniform(8000, 24000, 4)
    return pos, eta, vel, rates, rpm


def _ours(p, pos, eta, vel, rates, rpm):
    omega = rpm * RAD_PER_RPM
    x = np.r_[pos, eta, vel, rates]
    return q.plant_derivative(x, q.unmix(omega, p), q.omega_r(omega, "x"), np.zeros(6), p, "rigid_body")


def _theirs(params, pos, eta, vel, rates, rpm):
    quat = Rotation.from_euler("ZYX", eta[::-1]).as_quat()  # R = Rz(ψ) Ry(θ) Rx(φ), scalar last
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "Rotor velocity not provided": the commanded speeds act
        return quat, dynamics(pos, quat, vel, rates, rpm, **params)


@pytest.mark.parametrize("variant", VARIANTS)
def test_the_plant_equals_drone_models_first_principles_at_random_states(variant):
    """Without the propellers' gyroscopic term the two models are the same equations: agreement to
    rounding at 200 random states (attitudes to ±0.8 rad, rates to ±9 rad/s, 8,000–24,000 rpm)."""
    params = dict(published(variant), prop_inertia=0.0)
    p = q.QuadParams.crazyflie(variant).replace(rotor_inertia=0.0)
    rng = np.random.default_rng(7)
    for _ in range(200):
        pos, eta, vel, rates, rpm = case = _random_case(rng)
        dx = _ours(p, *case)
        quat, (pos_dot, quat_dot, vel_dot, rate_dot, _) = _theirs(params, *case)
        np.testing.assert_allclose(dx[:3], pos_dot, rtol=0, atol=1e-15)
        np.testing.assert_allclose(dx[6:9], vel_dot, rtol=1e-13, atol=1e-13 * np.abs(vel_dot).max())
        np.testing.assert_allclose(dx[9:], rate_dot, rtol=1e-12, atol=1e-12 * np.abs(rate_dot).max())
        # our Euler rates move the attitude quaternion as drone-models' quaternion rate formula does.
        # Its dynamics() applies that formula (written for (w, x, y, z)) to its scalar-last quaternion,
        # so its returned quat_dot is not the derivative (its docstring warns against integrating it);
        # the formula is compared here in the order it is written for.
        h = 1e-6
        ahead = Rotation.from_euler("ZYX", (eta + h * dx[3:6])[::-1]).as_quat()
        behind = Rotation.from_euler("ZYX", (eta - h * dx[3:6])[::-1]).as_quat()
        rate = ang_vel2quat_dot(np.r_[quat[3], quat[:3]], rates)
        np.testing.assert_allclose((ahead - behind) / (2 * h), np.r_[rate[1:], rate[0]], atol=1e-8)


@pytest.mark.parametrize("variant", VARIANTS)
def test_the_gyroscopic_term_is_minus_omega_cross_the_rotors_momentum(variant):
    """With the published propeller inertia, pitch and yaw still agree with drone-models; roll differs
    by exactly twice drone-models' roll term: its −Jp q S (S = Σ σ_i ω_i over the mixing matrix's yaw
    row) has the opposite sign of −(ω × h)_x = +Jp q S for h = −Jp S e3, the rotors spinning against
    their drag torque on the body (docs/theory.md#crazyflie). Ours follows the cross product."""
    params = published(variant)
    jp = float(params["prop_inertia"])
    p = q.QuadParams.crazyflie(variant)
    sigma = np.array([-1.0, 1.0, -1.0, 1.0])
    rng = np.random.default_rng(8)
    for _ in range(100):
        pos, eta, vel, rates, rpm = case = _random_case(rng)
        dx = _ours(p, *case)
        _, (_, _, vel_dot, rate_dot, _) = _theirs(params, *case)
        S = sigma @ (rpm * RAD_PER_RPM)
        scale = np.abs(rate_dot).max()
        np.testing.assert_allclose(dx[10:], rate_dot[1:], rtol=1e-12, atol=1e-12 * scale)
        gyro_ours, gyro_theirs = jp * rates[1] * S / p.Ixx, -jp * rates[1] * S / p.Ixx
        assert dx[9] - gyro_ours == pytest.approx(rate_dot[0] - gyro_theirs, rel=1e-12, abs=1e-12 * scale)
        np.testing.assert_allclose(dx[6:9], vel_dot, rtol=1e-13, atol=1e-13 * np.abs(vel_dot).max())


@pytest.mark.parametrize("variant", VARIANTS)
def test_hover_at_the_identified_hover_speed_is_an_equilibrium(variant):
    p = q.QuadParams.crazyflie(variant)
    w = p.hover_rotor_speed
    # hand: the rising root of k1 w + b w^2 = m g / 4
    k1, b = p.thrust_coeff_linear, p.thrust_coeff
    assert k1 * w + b * w * w == pytest.approx(p.mass * p.gravity / 4, rel=1e-14)
    assert w > -k1 / (2 * b)  # on the rising branch
    omega = np.full(4, w)
    U = q.unmix(omega, p)
    np.testing.assert_allclose(U, [p.mass * p.gravity, 0, 0, 0], rtol=1e-14, atol=1e-18)
    for model in ("rigid_body", "paper"):
        dx = q.plant_derivative(np.zeros(12), U, q.omega_r(omega, "x"), np.zeros(6), p, model)
        np.testing.assert_allclose(dx, 0, atol=1e-13)
    np.testing.assert_allclose(q.mix([p.mass * p.gravity, 0, 0, 0], p), w, rtol=1e-14)


@pytest.mark.parametrize("U", [[0.31, 0.0, 0.0, 0.0], [0.35, 0.004, -0.003, 1e-5], [0.28, -0.01, 0.012, -2e-5]])
def test_mix_inverts_unmix_on_the_identified_curves_up_to_the_yaw_torque_ratio(U):
    """The inverse solves each rotor's thrust curve exactly (U1–U3 round trip to rounding); the yaw
    torque it aims for uses the quadratic ratio d/b, so U4 comes back off by the curves' linear terms,
    as computed here by hand."""
    p = q.QuadParams.crazyflie()
    omega = q.mix(U, p)
    back = q.unmix(omega, p)
    np.testing.assert_allclose(back[:3], U[:3], rtol=1e-12, atol=1e-15)
    f = p.thrust_coeff_linear * omega + p.thrust_coeff * omega**2
    tau = p.drag_coeff_linear * omega + p.drag_coeff * omega**2
    sigma = np.array([-1.0, 1.0, -1.0, 1.0])
    assert back[3] == pytest.approx(sigma @ tau, rel=1e-12)
    assert sigma @ f * p.drag_coeff / p.thrust_coeff == pytest.approx(U[3], rel=1e-9, abs=1e-15)


def test_the_x_layout_has_the_signs_of_drone_models_mixing_matrix():
    p = q.QuadParams.crazyflie()
    w = np.full(4, 1900.0)
    base = q.unmix(w, p)
    rows = np.array([[-1, -1, 1, 1], [-1, 1, 1, -1], [-1, 1, -1, 1]])
    for i in range(4):
        dU = q.unmix(w + 10 * np.eye(4)[i], p) - base
        assert dU[0] > 0 and np.array_equal(np.sign(dU[1:]), rows[:, i])
    # hand: Ω_r = ω1 + ω3 − ω2 − ω4 (1 and 3 spin counter-clockwise) and the moment arm L = l/√2
    assert q.omega_r([1.0, 2.0, 3.0, 4.0], "x") == 1 + 3 - 2 - 4
    assert p.moment_arm == pytest.approx(p.arm_length / np.sqrt(2), rel=1e-15)


def test_a_variant_drone_models_does_not_publish_is_refused_with_the_list():
    for make in (q.QuadParams.crazyflie, q.Actuators.crazyflie):
        with pytest.raises(ValueError, match=r"variant must be one of .*cf2x_L250, cf2x_P250, cf2x_T350, cf21B_500 \(got 'cf2'\)"):
            make("cf2")


def test_the_new_vehicle_parameters_are_checked_with_their_ranges():
    with pytest.raises(ValueError, match=r"QuadParams.layout must be one of 'plus', 'x' \(got 'h'\)"):
        q.QuadParams(layout="h")
    with pytest.raises(ValueError, match=r"QuadParams.air_drag_axial must be in \[-air_drag_linear, 100\]"):
        q.QuadParams(air_drag_linear=0.01, air_drag_axial=-0.02)
    with pytest.raises(ValueError, match=r"QuadParams.thrust_coeff_linear must be finite, in \[-1, 1\]"):
        q.QuadParams(thrust_coeff_linear=float("nan"))


def test_the_paper_vehicle_keeps_its_plus_layout_and_quadratic_curves():
    p = q.QuadParams()
    assert p.layout == "plus" and p.moment_arm == p.arm_length
    assert p.thrust_coeff_linear == p.drag_coeff_linear == p.air_drag_axial == 0
    assert "layout" not in repr(p)  # stored studies' definitions are unchanged
