"""The geometric laws of docs/theory.md#geometric against the implementations they reproduce: SE(3) against
RotorPy's SE3Control and Mellinger against drone-controllers' port of the Crazyflie firmware, for the
same gains and states at random states; and against hand-derived values (hover, a pure roll error)."""

import numpy as np
import pytest

import quadsmc as q

rotorpy_control = pytest.importorskip("rotorpy.controllers.quadrotor_control")
from scipy.spatial.transform import Rotation  # noqa: E402


def _x12(pos, eta, vel, body_rates):
    """The controller's 12-state (Euler rates) of a state given with body rates."""
    return np.r_[pos, eta, vel, q.euler_rates(eta, body_rates)]


def _reference(p, v, a, yaw, yaw_rate=0.0):
    return {"position": np.asarray(p, float), "velocity": np.asarray(v, float), "acceleration": np.asarray(a, float),
            "yaw": float(yaw), "yaw_rate": float(yaw_rate), "yaw_acceleration": 0.0}


def _moments(U, model):
    a = model.moment_arm
    return np.array([a * U[1], a * U[2], U[3]])


def _random_case(rng, tilt=0.7, scale=1.0):
    pos, vel = rng.normal(size=3), rng.normal(size=3)
    eta = rng.uniform([-tilt, -tilt, -np.pi], [tilt, tilt, np.pi])
    w = 2 * scale * rng.normal(size=3)
    ref = (pos + 0.5 * scale * rng.normal(size=3), vel + 0.5 * scale * rng.normal(size=3), 2 * scale * rng.normal(size=3),
           eta[2] + scale * rng.uniform(-np.pi, np.pi), rng.normal())
    return pos, eta, vel, w, ref


def test_se3_gives_rotorpys_thrust_and_moments_at_random_states_and_gains():
    from rotorpy.vehicles.crazyflie_params import quad_params

    rng = np.random.default_rng(3)
    model = q.QuadParams.crazyflie().replace(mass=quad_params["mass"], Ixx=quad_params["Ixx"], Iyy=quad_params["Iyy"],
                                             Izz=quad_params["Izz"])
    compared = 0
    for trial in range(40):  # 40 gain sets, 5 states each
        rp = rotorpy_control.SE3Control(quad_params)
        kp, kd = rng.uniform(1, 20, 3), rng.uniform(1, 10, 3)
        kR, kw = rng.uniform(50, 600), rng.uniform(5, 80)
        rp.kp_pos, rp.kd_pos, rp.kp_att, rp.kd_att = kp, kd, kR, kw
        # RotorPy has no tilt limit or thrust floor: the library's are set out of the way, and a
        # state that still meets them is skipped (docs/theory.md#geometric)
        ctl = q.Controller(position=q.SE3(kp=kp, kd=kd), attitude=q.SE3(kp=kR, kd=kw), model=model, max_tilt=1.49,
                           thrust_floor=1e-3)
        for _ in range(5):
            pos, eta, vel, w, (p_d, v_d, a_d, yaw, yaw_rate) = _random_case(rng)
            fc = q.FlightController(ctl)
            out = fc.update(_x12(pos, eta, vel, w), _reference(p_d, v_d, a_d, yaw, yaw_rate), dt=1e-3)
            state = {"x": pos, "v": vel, "q": Rotation.from_euler("ZYX", eta[::-1]).as_quat(), "w": w}
            flat = {"x": p_d, "x_dot": v_d, "x_ddot": a_d, "x_dddot": np.zeros(3), "x_ddddot": np.zeros(3), "yaw": yaw,
                    "yaw_dot": yaw_rate}
            theirs = rp.update(0.0, state, flat)
            if theirs["cmd_thrust"] <= 0 or out["tilt_limited"] or out["thrust_floored"]:
                continue  # ours keeps the thrust >= 0 and within the limits; RotorPy's does not
            compared += 1
            assert out["U"][0] == pytest.approx(theirs["cmd_thrust"], rel=1e-12, abs=1e-15)
            np.testing.assert_allclose(_moments(out["U"], model), theirs["cmd_moment"], rtol=1e-9,
                                       atol=1e-12 * max(1.0, np.abs(theirs["cmd_moment"]).max()))
            # the desired attitude it passes on is RotorPy's commanded quaternion
            R_d = Rotation.from_euler("ZYX", out["attitude_command"][::-1]).as_matrix()
            np.testing.assert_allclose(R_d, Rotation.from_quat(theirs["cmd_q"]).as_matrix(), atol=1e-12)
    assert compared >= 150


drone_controllers = pytest.importorskip("drone_controllers")


def _firmware(variant):
    from drone_controllers.mellinger.params import AttitudeParams, StateParams

    return StateParams.load(variant)._asdict(), AttitudeParams.load(variant)._asdict()


@pytest.mark.parametrize("variant", q.CRAZYFLIE_VARIANTS)
def test_mellinger_gives_the_firmware_ports_command_at_random_states(variant):
    """Sequences of 20 updates (the integrals and the rate difference carried on both sides) from
    random states (errors of centimetres to decimetres, tilts to 0.3 rad, rates to about 0.5 rad/s:
    a Crazyflie's motors saturate beyond), at 500 Hz: the thrust and the three moments
    equal drone_controllers.mellinger's to 1e-9 wherever no motor's PWM is clipped (the firmware's
    per-motor clip is the library's rotor-speed clip, which the actuators apply, theory.md#mellinger)."""
    from drone_controllers.mellinger import attitude2force_torque, state2attitude

    state_params, attitude_params = _firmware(variant)
    freq, dt = 500.0, 1 / 500.0
    ctl = q.mellinger_firmware(variant).replace(max_tilt=1.49, thrust_floor=1e-3)  # the firmware has neither limit
    model = ctl.model
    c = attitude_params["thrust_max"] / attitude_params["pwm_max"]
    f_min, f_max = attitude_params["pwm_min"] * c, attitude_params["thrust_max"]
    kappa = attitude_params["thrust2torque"]
    rows = np.asarray(attitude_params["mixing_matrix"])
    rng = np.random.default_rng(11)
    compared = 0
    for _ in range(80):
        fc = q.FlightController(ctl)
        int_pos, int_att, prev = np.zeros(3), np.zeros(3), None
        for k in range(20):
            pos, eta, vel, w, (p_d, v_d, a_d, yaw, _) = _random_case(rng, tilt=0.3, scale=0.1)
            out = fc.update(_x12(pos, eta, vel, w), _reference(p_d, v_d, a_d, yaw), dt=dt)
            quat = Rotation.from_euler("ZYX", eta[::-1]).as_quat()
            cmd = np.r_[p_d, v_d, a_d, yaw, 0.0, 0.0, 0.0]
            rpyt, int_pos = state2attitude(pos, quat, vel, w, cmd, ctrl_errors=(int_pos,), ctrl_freq=freq, **state_params)
            # the first update has no previous rate: both sides take a zero difference
            force, torque, int_att = attitude2force_torque(pos, quat, vel, w, rpyt, prev_ang_vel=w if prev is None else prev,
                                                           ctrl_errors=(int_att,), ctrl_freq=freq, **attitude_params)
            prev = w
            U = out["U"]
            motors = U[0] / 4 + (rows[0] * U[1] + rows[1] * U[2] + rows[2] * U[3] / kappa) / 4
            if U[0] <= 0 or out["tilt_limited"] or out["thrust_floored"] or motors.min() < f_min or motors.max() > f_max:
                continue  # a clipped motor: the firmware's clip is the actuators' job here
            compared += 1
            assert U[0] == pytest.approx(float(np.asarray(force).ravel()[0]), rel=1e-9)
            np.testing.assert_allclose(_moments(U, model), torque, rtol=1e-9, atol=1e-9 * np.abs(torque).max())
    assert compared >= 100


@pytest.mark.parametrize("variant", q.CRAZYFLIE_VARIANTS)
def test_the_firmware_gains_the_library_carries_are_drone_controllers_own(variant):
    import tomllib
    from pathlib import Path

    with open(Path(drone_controllers.__file__).parent / "mellinger" / "params.toml", "rb") as f:
        published = tomllib.load(f)[variant]
    state_params, attitude_params = _firmware(variant)
    ctl = q.mellinger_firmware(variant)
    pos, att = ctl.position, ctl.attitude
    m = published["core"]["mass"]
    np.testing.assert_allclose(pos.kp * m, published["state2attitude"]["kp"], rtol=1e-15)
    np.testing.assert_allclose(pos.kd * m, published["state2attitude"]["kd"], rtol=1e-15)
    np.testing.assert_allclose(pos.ki * m, published["state2attitude"]["ki"], rtol=1e-15)
    np.testing.assert_array_equal(pos.i_max, published["state2attitude"]["int_err_max"])
    # attitude: G = (2 L c / Ixx, 2 L c / Iyy, 4 kappa c / Izz) converts PWM counts to rad/s^2
    core, gains = published["core"], published["attitude2force_torque"]
    c = core["thrust_max"] / core["pwm_max"]
    v = q.QuadParams.crazyflie(variant)
    G = np.array([2 * core["L"] * c / v.Ixx, 2 * core["L"] * c / v.Iyy, 4 * core["thrust2torque"] * c / v.Izz])
    np.testing.assert_allclose(att.kp, 2 * G * gains["kR"], rtol=1e-14)
    np.testing.assert_allclose(att.kd, G * gains["kw"], rtol=1e-14)
    np.testing.assert_allclose(att.ki, 2 * G * gains["ki_m"], rtol=1e-14)
    np.testing.assert_allclose(att.kdd, G * gains["kd_omega"], rtol=1e-14)
    np.testing.assert_allclose(att.i_max, np.asarray(gains["int_err_max"]) / 2, rtol=1e-15)
    np.testing.assert_allclose(att.limit, G * np.asarray(core["torque_pwm_max"]), rtol=1e-14)
    assert ctl.model.mass == pytest.approx(core["mass_thrust"] * 4 * c * m, rel=1e-15)


def test_the_law_classes_defaults_are_their_sources_position_gains():
    """Mellinger() and SE3() default to the firmware's (cf2x_L250) and RotorPy's position gains, as
    their docstrings say: the numbers written in geometric.hpp are the sources' own."""
    firmware = q.mellinger_firmware("cf2x_L250").position
    for name in ("kp", "kd", "ki", "i_max", "kdd", "limit"):
        np.testing.assert_allclose(getattr(q.Mellinger(), name), getattr(firmware, name), rtol=1e-15, err_msg=name)
    from rotorpy.vehicles.crazyflie_params import quad_params

    rp = rotorpy_control.SE3Control(quad_params)
    np.testing.assert_array_equal(q.SE3().kp, rp.kp_pos)
    np.testing.assert_array_equal(q.SE3().kd, rp.kd_pos)
    assert (rp.kp_att, rp.kd_att) == (310, 57.0)  # the attitude gains the SE3 docstring names


@pytest.mark.parametrize("kind", ["se3", "mellinger"])
def test_hover_on_the_reference_commands_the_weight_and_no_moment(kind):
    """At rest on the reference, level and yawed as it asks: U = (m g, 0, 0, 0) by hand."""
    model = q.QuadParams()
    fc = q.FlightController(q.default_controller(kind), model=model)
    x = np.zeros(12)
    x[5] = 0.4
    out = fc.update(x, _reference([0, 0, 0], [0, 0, 0], [0, 0, 0], 0.4), dt=1e-3)
    np.testing.assert_allclose(out["U"], [model.mass * model.gravity, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(out["attitude_command"], [0, 0, 0.4], atol=1e-15)


def test_a_pure_roll_error_gives_the_hand_derived_moment():
    """R = Rx(δ), R_d = I: e_R = ½ vee(R − Rᵀ) = (sin δ, 0, 0); SE(3) with zero rates commands
    M_x = −Ixx kR sin δ and, for the thrust, F·b3 = m g cos δ."""
    model = q.QuadParams()
    kR, delta = 200.0, 0.3
    ctl = q.Controller(position=q.SE3(kp=5.0, kd=3.0), attitude=q.SE3(kp=kR, kd=20.0))
    fc = q.FlightController(ctl, model=model)
    x = np.zeros(12)
    x[3] = delta
    out = fc.update(x, _reference([0, 0, 0], [0, 0, 0], [0, 0, 0], 0.0), dt=1e-3)
    assert out["U"][0] == pytest.approx(model.mass * model.gravity * np.cos(delta), rel=1e-14)
    assert model.arm_length * out["U"][1] == pytest.approx(-model.Ixx * kR * np.sin(delta), rel=1e-13)
    assert abs(out["U"][2]) < 1e-15 and abs(out["U"][3]) < 1e-15


def test_the_tilt_limit_and_the_thrust_floor_hold_as_for_every_law():
    """A 10 m position error asks for a near-horizontal force: the desired tilt is held at max_tilt
    with the vertical acceleration kept (F_z = m g), so the thrust along the desired axis is
    m g / cos(max_tilt); a reference falling at 2 g asks for negative thrust: F_z = κ m g."""
    model = q.QuadParams()
    for kind in ("se3", "mellinger"):
        fc = q.FlightController(q.default_controller(kind).replace(max_tilt=0.5, thrust_floor=0.25), model=model)
        out = fc.update(np.zeros(12), _reference([10.0, 0, 0], [0, 0, 0], [0, 0, 0], 0.0), dt=1e-3)
        assert out["tilt_limited"] and not out["thrust_floored"]
        R_d = Rotation.from_euler("ZYX", out["attitude_command"][::-1]).as_matrix()
        assert np.arccos(R_d[2, 2]) == pytest.approx(0.5, rel=1e-12)
        fc = q.FlightController(q.default_controller(kind).replace(max_tilt=0.5, thrust_floor=0.25), model=model)
        out = fc.update(np.zeros(12), _reference([0, 0, 0], [0, 0, 0], [0, 0, -2 * model.gravity], 0.0), dt=1e-3)
        assert out["thrust_floored"] and out["U"][0] == pytest.approx(0.25 * model.mass * model.gravity, rel=1e-12)


def test_geometric_laws_run_both_loops_and_name_the_mix_they_refuse():
    with pytest.raises(ValueError, match=r"a geometric law \(mellinger, se3, indi, l1\) runs both loops.*\(got position gftsmc, attitude se3\)"):
        q.Controller(position=q.GFTSMC(), attitude=q.SE3())
    with pytest.raises(ValueError, match=r"controller.attitude_observer_bandwidth must be 0 with a geometric law"):
        q.default_controller("se3").replace(attitude_observer_bandwidth=5.0)
    with pytest.raises(ValueError, match=r"Mellinger.limit\[1\] must be in \(0, 1e6\] or inf \(got 0\)"):
        q.Mellinger(limit=[1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match=r"SE3.kd must be in \[0, 1e6\] \(got -1\)"):
        q.SE3(kd=-1.0)
    with pytest.raises(ValueError, match=r"variant must be one of .*\(got 'cf9'\)"):
        q.mellinger_firmware("cf9")
