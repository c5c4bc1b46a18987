"""The dual-loop controller's inversion (docs/theory.md#position-loop and theory.md#attitude-loop) on an asymmetric vehicle
(Ixx != Iyy != Izz, a non-default arm and rotor inertia), written out here, through the stepping
controller quadsmc.FlightController; and the stepping controller against simulate()."""

import math

import numpy as np
import pytest

import quadsmc as q

VEHICLE = q.QuadParams(mass=0.81, arm_length=0.19, Ixx=6.1e-3, Iyy=9.3e-3, Izz=1.52e-2, rotor_inertia=8.5e-5)
SMC_P = dict(c=[1.3, 0.9, 2.1], k=[2.0, 1.5, 3.0], eta=[0.4, 0.7, 0.2], phi=[0.3, 0.25, 0.4])
SMC_A = dict(c=[9.0, 11.0, 6.0], k=[14.0, 12.0, 8.0], eta=[2.0, 3.0, 1.0], phi=[0.8, 0.6, 1.1])
# a state away from every symmetry: tilted, turning, moving, off the reference
X = np.array([0.12, -0.31, 0.45, 0.07, -0.11, 0.38, 0.4, -0.2, 0.15, 0.9, -1.3, 0.6])
REF = {"position": [0.2, -0.1, 0.5], "velocity": [0.3, 0.1, 0.05], "acceleration": [-0.2, 0.4, 0.1],
       "yaw": 0.45, "yaw_rate": 0.2, "yaw_acceleration": -0.3}


def smc_by_hand(g, e, de):
    c, k, eta, phi = (np.array(g[n], dtype=float) for n in ("c", "k", "eta", "phi"))
    s = de + c * e
    return -c * de - k * s - eta * np.clip(s / phi, -1, 1)


def inversion_by_hand(x, ref, Omega_r, p=VEHICLE, kappa=0.2):
    """docs/theory.md#position-loop (paper eq. 9) and theory.md#attitude-loop, the command filter at its first update (the
    command itself, zero rates and accelerations), tilt limit not reached."""
    g, m = p.gravity, p.mass
    pos, vel = x[0:3], x[6:9]
    u = np.array(ref["acceleration"]) + smc_by_hand(SMC_P, pos - ref["position"], vel - np.array(ref["velocity"]))
    a_z = max(u[2] + g, kappa * g)
    U1 = m * math.sqrt(u[0] ** 2 + u[1] ** 2 + a_z ** 2)
    psi_d = ref["yaw"]
    phi_d = math.asin(m * (u[0] * math.sin(psi_d) - u[1] * math.cos(psi_d)) / U1)
    theta_d = math.atan2(u[0] * math.cos(psi_d) + u[1] * math.sin(psi_d), a_z)
    eta, rates = x[3:6], x[9:12]
    e_eta = eta - np.array([phi_d, theta_d, psi_d])
    de_eta = rates - np.array([0.0, 0.0, ref["yaw_rate"]])
    v = smc_by_hand(SMC_A, e_eta, de_eta)
    Ix, Iy, Iz, Jr, l = p.Ixx, p.Iyy, p.Izz, p.rotor_inertia, p.arm_length
    dphi, dtheta, dpsi = rates
    f_phi = dtheta * dpsi * (Iy - Iz) / Ix - (Jr / Ix) * dtheta * Omega_r
    f_theta = dphi * dpsi * (Iz - Ix) / Iy + (Jr / Iy) * dphi * Omega_r
    f_psi = dphi * dtheta * (Ix - Iy) / Iz
    U2 = Ix / l * (v[0] - f_phi)
    U3 = Iy / l * (v[1] - f_theta)
    U4 = Iz * (ref["yaw_acceleration"] + v[2] - f_psi)
    return np.array([U1, U2, U3, U4]), (phi_d, theta_d)


def controller(command_filter=True):
    return q.Controller(position=q.SMC(**SMC_P), attitude=q.SMC(**SMC_A), command_filter=command_filter, model=VEHICLE)


@pytest.mark.parametrize("command_filter", [True, False])
@pytest.mark.parametrize("Omega_r", [0.0, 37.5, -52.0])
def test_first_update_is_the_inversion_written_out(command_filter, Omega_r):
    fc = q.FlightController(controller(command_filter))
    out = fc.update(X, REF, dt=1e-3, omega_r=Omega_r)
    expected, (phi_d, theta_d) = inversion_by_hand(X, REF, Omega_r)
    assert not out["tilt_limited"]
    np.testing.assert_allclose(out["attitude_command"][:2], [phi_d, theta_d], rtol=1e-13)
    np.testing.assert_allclose(out["U"], expected, rtol=1e-12, atol=1e-14)
    assert np.all(np.abs(expected[1:]) > 1e-3)  # no input vanishes, so no term can hide


def test_the_gyroscopic_and_coupling_terms_are_there():
    """Each rotational term of theory.md#attitude-loop moves its input: with Ixx != Iyy the pitch and roll inputs
    differ from what the swapped inertias give, and Omega_r changes U2 and U3 only."""
    a = q.FlightController(controller()).update(X, REF, dt=1e-3, omega_r=0.0)["U"]
    b = q.FlightController(controller()).update(X, REF, dt=1e-3, omega_r=40.0)["U"]
    assert a[0] == b[0] and a[3] == b[3]
    Jr, l = VEHICLE.rotor_inertia, VEHICLE.arm_length
    assert b[1] - a[1] == pytest.approx(Jr / l * X[10] * 40.0, rel=1e-9)  # -(Ix/l)(-(Jr/Ix) θ̇ Ω_r)
    assert b[2] - a[2] == pytest.approx(-Jr / l * X[9] * 40.0, rel=1e-9)
    swapped = VEHICLE.replace(Ixx=VEHICLE.Iyy, Iyy=VEHICLE.Ixx)
    c = q.FlightController(controller().replace(model=swapped)).update(X, REF, dt=1e-3, omega_r=0.0)["U"]
    assert abs(c[1] - a[1]) > 1e-4 and abs(c[2] - a[2]) > 1e-4


def test_the_omega_r_of_the_previous_command_is_used_by_default():
    fc = q.FlightController(controller())
    first = fc.update(X, REF, dt=1e-3)  # no previous command: Omega_r = 0
    w = q.mix(first["U"], VEHICLE)
    np.testing.assert_allclose(first["omega"], w, rtol=1e-15)
    second = fc.update(X, REF, dt=1e-3)
    explicit = q.FlightController(controller())
    explicit.update(X, REF, dt=1e-3, omega_r=0.0)
    np.testing.assert_array_equal(explicit.update(X, REF, dt=1e-3, omega_r=q.omega_r(w))["U"], second["U"])
    assert fc.updates == 2
    fc.reset()
    np.testing.assert_array_equal(fc.update(X, REF, dt=1e-3)["U"], first["U"])


@pytest.mark.parametrize("kind", ["gftsmc", "ntsmc", "smc", "pid"])
def test_stepping_against_the_closed_loop_reproduces_simulate(kind):
    """The stepping controller, fed the states simulate() logged, returns the commands it
    logged, update for update: the same controller with its state kept between calls."""
    sc = q.Scenario.paper().replace(duration=1.0)
    ctl = q.default_controller(kind)
    r = q.simulate(sc, ctl, log_every=1, engine="scalar")
    fc = q.FlightController(ctl, model=sc.vehicle)
    for k in range(0, len(r.t), 1):
        x = r.state[k]  # the paper plant integrates Euler rates: the controller's state as it is
        ref = sc.reference.evaluate(r.t[k])
        out = fc.update(x, ref, dt=sc.dt)
        np.testing.assert_array_equal(out["U"], r.U[k], err_msg=f"{kind} at sample {k}")


def test_the_flight_stack_view_gives_the_state_view():
    x = X.copy()
    x[9:12] = q.euler_rates(x[3:6], [0.4, -0.2, 0.3])
    quat = q.quaternion_from_euler(*x[3:6])
    a = q.FlightController(controller()).update_flight(x[0:3], x[6:9], quat, [0.4, -0.2, 0.3], REF, dt=1e-3)
    b = q.FlightController(controller()).update(q.controller_state(x[0:3], x[6:9], quat, [0.4, -0.2, 0.3]), REF, dt=1e-3)
    np.testing.assert_array_equal(a["U"], b["U"])


@pytest.mark.parametrize("call,needle", [
    (lambda fc: fc.update([np.nan] + [0.0] * 11, REF, dt=1e-3), "x must be finite"),
    (lambda fc: fc.update(X, REF, dt=0.0), "dt must be finite and > 0"),
    (lambda fc: fc.update(X, dict(REF, yaw=math.inf), dt=1e-3), "yaw"),
    (lambda fc: fc.update(X, {"position": [0, 0, 0]}, dt=1e-3), "reference has no 'velocity'"),
    (lambda fc: fc.update(X[:6], REF, dt=1e-3), "x"),
    (lambda fc: fc.update_flight([0, 0, 0], [0, 0, 0], [2, 0, 0, 0], [0, 0, 0], REF, dt=1e-3), "quaternion"),
])
def test_bad_input_is_a_value_error_naming_it(call, needle):
    fc = q.FlightController(controller())
    with pytest.raises(ValueError, match=needle):
        call(fc)
    assert fc.updates == 0


@pytest.mark.parametrize("kind,plant", [("gftsmc", "paper"), ("pid", "paper"), ("ntsmc", "rigid_body")])
def test_a_python_loop_of_flight_controller_and_plant_step_is_simulate_bit_for_bit(kind, plant):
    """The loop a user writes around the stepping API — controller update from the state with
    Euler rates, then one plant_step with the wind of that sample — is quadsmc.simulate on the
    scalar engine, bit for bit (docs/design.md#simulation)."""
    sc = q.Scenario.paper().replace(duration=1.2, plant=plant, disturbance=q.Scenario.paper().disturbance.replace(t_on=0.5))
    ctl = q.default_controller(kind)
    ref = q.simulate(sc, ctl, log_every=1, engine="scalar")
    fc = q.FlightController(ctl, model=sc.vehicle)
    x = np.asarray(sc.initial_state, dtype=float)
    for k in range(sc.steps + 1):
        t = k * sc.dt
        np.testing.assert_array_equal(x, ref.state[k], err_msg=f"state at sample {k}")
        xe = x.copy()
        if plant == "rigid_body":
            xe[9:12] = q.euler_rates(x[3:6], x[9:12])
        out = fc.update(xe, sc.reference.evaluate(t), dt=sc.dt)
        np.testing.assert_array_equal(out["U"], ref.U[k], err_msg=f"command at sample {k}")
        x = q.plant_step(x, out["U"], q.omega_r(out["omega"]), sc.disturbance.evaluate(t), sc.vehicle, plant, sc.dt)
