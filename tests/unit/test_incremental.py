"""INDI and the L1-adaptive SE(3) law (docs/theory.md#indi, theory.md#l1): the library's command equals the
theory's equations written out here with numpy and scipy's rotations, update by update over sequences
of states; both hold hover with the hover command; each one's disturbance estimate converges to a
constant force the model lacks; in closed loop both remove the steady offset a PD law keeps (d / kp,
derived by hand) under a constant wind."""

import numpy as np
import pytest

import quadsmc as q
from quadsmc import study
from scipy.spatial.transform import Rotation

E3 = np.array([0.0, 0.0, 1.0])


def _x12(pos, eta, vel, w):
    return np.r_[pos, eta, vel, q.euler_rates(eta, w)]


def _reference(p, v, a, yaw, yaw_rate=0.0):
    return {"position": np.asarray(p, float), "velocity": np.asarray(v, float), "acceleration": np.asarray(a, float),
            "yaw": float(yaw), "yaw_rate": float(yaw_rate), "yaw_acceleration": 0.0}


def _rotation(eta):
    return Rotation.from_euler("ZYX", np.asarray(eta)[::-1]).as_matrix()


def _desired_rotation(F, yaw):
    b3 = F / np.linalg.norm(F)
    b2 = np.cross(b3, [np.cos(yaw), np.sin(yaw), 0.0])
    b2 /= np.linalg.norm(b2)
    return np.column_stack([np.cross(b2, b3), b2, b3])


def _rotation_error(Rd, R):
    E = Rd.T @ R - R.T @ Rd
    return 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])


def _low_pass2(u, w, dt, y, dy):
    """One trapezoidal step of y'' = w^2 (u - y) - sqrt(2) w y' (docs/theory.md#indi)."""
    h, z2 = dt / 2, np.sqrt(2.0)
    a = w * w * (u - y) - z2 * w * dy
    dy_next = (dy + h * a + h * w * w * (u - y - h * dy)) / (1 + h * h * w * w + z2 * w * h)
    return y + h * (dy + dy_next), dy_next


class _Reference:
    """theory.md#indi and theory.md#l1 for one controller, in moments (N m) and thrust (N)."""

    def __init__(self, kind, pos_law, att_law, model):
        self.kind, self.p, self.a, self.m = kind, pos_law, att_law, model
        self.J = np.array([model.Ixx, model.Iyy, model.Izz])
        self.started = [False, False]
        self.s = [{}, {}]
        self.rotors = None  # the measured rotor speeds, when the vehicle has them

    def _measured(self):
        """Thrust and moments of the measured rotor speeds on the paper's curves and + layout
        (theory.md#mixing): U1 = b Σ ω², M = (l b (ω2² − ω4²), l b (ω3² − ω1²), d (ω1² − ω2² + ω3² − ω4²))."""
        w2, b, d, l = self.rotors ** 2, self.m.thrust_coeff, self.m.drag_coeff, self.m.arm_length
        return b * w2.sum(), np.array([l * b * (w2[1] - w2[3]), l * b * (w2[2] - w2[0]), d * (w2[0] - w2[1] + w2[2] - w2[3])])

    def _share(self, lag, dt):
        return 1.0 if lag == 0 else 1 - np.exp(-dt / lag)

    def _l1(self, loop, law, r, dt):
        s = self.s[loop]
        if not self.started[loop]:
            self.started[loop] = True
            s.update(pred=r.copy(), err=np.zeros(3), sigma=np.zeros(3), comp=np.zeros(3), model=np.zeros(3),
                     act=np.array([self.m.mass * self.m.gravity, 0, 0]) if loop == 0 else np.zeros(3))
            return s["comp"]
        s["pred"] = s["pred"] + dt * (s["model"] + s["sigma"] - law.predictor * s["err"])
        s["err"] = s["pred"] - r
        a, w = law.predictor, law.cutoff
        s["sigma"] = -a * np.exp(-a * dt) / (1 - np.exp(-a * dt)) * s["err"]
        s["comp"] = s["comp"] + (1 - np.exp(-w * dt)) * (s["sigma"] - s["comp"])
        return s["comp"]

    def update(self, pos, eta, vel, w, ref, dt):
        m, g = self.m.mass, self.m.gravity
        R = _rotation(eta)
        b3 = R[:, 2]
        e, de = pos - ref["position"], vel - ref["velocity"]
        a_ref = -self.p.kp * e - self.p.kd * de
        s = self.s[0]
        if self.kind == "indi":
            if not self.started[0]:
                self.started[0] = True
                s.update(U1a=m * g, cmd=m * g, vf=vel.copy(), af=np.zeros(3), Tf=g * b3, dTf=np.zeros(3))
            else:
                s["U1a"] += self._share(self.p.lag[2], dt) * (s["cmd"] - s["U1a"])
                if self.rotors is not None:  # motor-speed feedback: that share of the applied thrust measured
                    s["U1a"] += self.p.rotor_feedback[2] * (self._measured()[0] - s["U1a"])
                s["vf"], s["af"] = _low_pass2(vel, self.p.cutoff, dt, s["vf"], s["af"])
                s["Tf"], s["dTf"] = _low_pass2(s["U1a"] / m * b3, self.p.cutoff, dt, s["Tf"], s["dTf"])
            a = a_ref - (s["af"] - s["Tf"] + g * E3)  # the increment on what the thrust does not explain
        else:
            a = a_ref - self._l1(0, self.p, vel, dt)
        F = m * (ref["acceleration"] + a + g * E3)
        U1 = max(F @ b3, 0.0)
        if self.kind == "indi":
            s["cmd"] = U1
        else:  # the predictor's input: U1 through its actuator model (the lag's z entry)
            s["act"][0] += self._share(self.p.lag[2], dt) * (U1 - s["act"][0])
            s["model"] = s["act"][0] / m * b3 - g * E3
        Rd = _rotation(Rotation.from_matrix(_desired_rotation(F, ref["yaw"])).as_euler("ZYX")[::-1])
        e_R = _rotation_error(Rd, R)
        w_err = w - np.array([0.0, 0.0, ref["yaw_rate"]])
        alpha_ref = -self.a.kp * e_R - self.a.kd * w_err
        s = self.s[1]
        if self.kind == "indi":
            if not self.started[1]:
                self.started[1] = True
                s.update(wf=w.copy(), alf=np.zeros(3), Ma=np.zeros(3), Mf=np.zeros(3), dMf=np.zeros(3), cmd=np.zeros(3))
            else:
                s["Ma"] = s["Ma"] + np.array([self._share(t, dt) for t in self.a.lag]) * (s["cmd"] - s["Ma"])
                if self.rotors is not None:
                    s["Ma"] = s["Ma"] + self.a.rotor_feedback * (self._measured()[1] - s["Ma"])
                s["wf"], s["alf"] = _low_pass2(w, self.a.cutoff, dt, s["wf"], s["alf"])
                s["Mf"], s["dMf"] = _low_pass2(s["Ma"], self.a.cutoff, dt, s["Mf"], s["dMf"])
            M = s["Mf"] + self.J * (alpha_ref - s["alf"])
            s["cmd"] = M
        else:
            alpha = alpha_ref - self._l1(1, self.a, w, dt)
            s["act"] = s["act"] + np.array([self._share(t, dt) for t in self.a.lag]) * (alpha - s["act"])
            s["model"] = s["act"].copy()
            M = self.J * alpha + np.cross(w, self.J * w)
        return U1, M


def _laws(kind, rng):
    if kind == "indi":
        make = lambda kp, kd: q.INDI(kp=kp, kd=kd, cutoff=rng.uniform(20, 200, 3),
                                     lag=np.where(rng.random(3) < 0.3, 0.0, rng.uniform(0.005, 0.05, 3)))
    else:
        make = lambda kp, kd: q.L1(kp=kp, kd=kd, predictor=rng.uniform(0.5, 20, 3), cutoff=rng.uniform(5, 200, 3),
                                   lag=np.where(rng.random(3) < 0.3, 0.0, rng.uniform(0.005, 0.05, 3)))
    return make(rng.uniform(2, 20, 3), rng.uniform(1, 8, 3)), make(rng.uniform(50, 500, 3), rng.uniform(5, 40, 3))


@pytest.mark.parametrize("kind", ["indi", "l1"])
def test_the_command_is_the_theorys_equations_update_by_update(kind):
    """40 sequences of 30 updates at 500 Hz, random gains, filters and actuator lags (some 0): the
    velocity follows the commanded thrust plus a random force, the attitude and the body rates and
    the reference walk at random (tilts within 0.5 rad); thrust to 1e-12 and moments to 1e-9 of the
    equations, with the limits set out of the way and asserted inactive."""
    rng = np.random.default_rng(5)
    model = q.QuadParams()
    arm = model.moment_arm
    dt = 2e-3
    for _ in range(40):
        pos_law, att_law = _laws(kind, rng)
        ctl = q.Controller(position=pos_law, attitude=att_law, model=model, max_tilt=1.49, thrust_floor=1e-3)
        fc = q.FlightController(ctl)
        ours = _Reference(kind, pos_law, att_law, model)
        pos, vel = rng.normal(size=3), rng.normal(size=3)
        eta, w = rng.uniform(-0.3, 0.3, 3), rng.normal(size=3)
        p_d, v_d, a_d, yaw = pos + 0.05 * rng.normal(size=3), vel + 0.1 * rng.normal(size=3), 0.5 * rng.normal(size=3), eta[2]
        thrust = model.mass * model.gravity
        for _ in range(30):
            force = thrust / model.mass * _rotation(eta)[:, 2] - model.gravity * E3 + rng.normal(size=3)
            pos, vel = pos + dt * vel, vel + dt * force
            eta = np.clip(eta + 0.01 * rng.normal(size=3), -0.5, 0.5)
            w = w + 0.1 * rng.normal(size=3)
            p_d, v_d, a_d = p_d + dt * v_d, v_d + dt * a_d, a_d + 0.02 * rng.normal(size=3)
            ref = _reference(p_d, v_d, a_d, yaw, 0.2)
            out = fc.update(_x12(pos, eta, vel, w), ref, dt=dt)
            U1, M = ours.update(pos, eta, vel, w, ref, dt)
            thrust = out["U"][0]
            assert not out["tilt_limited"] and not out["thrust_floored"]
            assert out["U"][0] == pytest.approx(U1, rel=1e-12)
            np.testing.assert_allclose([arm * out["U"][1], arm * out["U"][2], out["U"][3]], M, rtol=1e-9,
                                       atol=1e-9 * np.abs(M).max())


def test_motor_speed_feedback_is_the_theorys_blend_of_model_and_measured_rotors_update_by_update():
    """INDI with measured rotor speeds (theory.md#indi): each update's applied thrust and moments are
    the actuator model's moved by rotor_feedback towards those of the measured speeds on the rotor
    curves. 40 sequences of 30 updates, random feedback shares (0 and 1 among them) and random
    measured speeds around hover; thrust to 1e-12 and moments to 1e-9 of the equations."""
    rng = np.random.default_rng(11)
    model = q.QuadParams()
    arm, dt = model.moment_arm, 2e-3
    hover = np.sqrt(model.mass * model.gravity / (4 * model.thrust_coeff))
    for _ in range(40):
        pos_law, att_law = _laws("indi", rng)
        share = lambda: np.where(rng.random(3) < 0.25, 0.0, np.where(rng.random(3) < 0.3, 1.0, rng.random(3)))
        pos_law, att_law = pos_law.replace(rotor_feedback=share()), att_law.replace(rotor_feedback=share())
        ctl = q.Controller(position=pos_law, attitude=att_law, model=model, max_tilt=1.49, thrust_floor=1e-3)
        fc = q.FlightController(ctl)
        ours = _Reference("indi", pos_law, att_law, model)
        pos, vel, eta, w = rng.normal(size=3), rng.normal(size=3), rng.uniform(-0.3, 0.3, 3), rng.normal(size=3)
        p_d, v_d, a_d = pos + 0.05 * rng.normal(size=3), vel + 0.1 * rng.normal(size=3), 0.5 * rng.normal(size=3)
        for _ in range(30):
            pos, vel = pos + dt * vel, vel + dt * rng.normal(size=3)
            eta, w = np.clip(eta + 0.01 * rng.normal(size=3), -0.5, 0.5), w + 0.1 * rng.normal(size=3)
            p_d, v_d = p_d + dt * v_d, v_d + dt * a_d
            ref = _reference(p_d, v_d, a_d, eta[2], 0.2)
            ours.rotors = hover + 30.0 * rng.normal(size=4)
            fc.measure_rotor_speeds(ours.rotors)
            out = fc.update(_x12(pos, eta, vel, w), ref, dt=dt)
            U1, M = ours.update(pos, eta, vel, w, ref, dt)
            assert out["U"][0] == pytest.approx(U1, rel=1e-12)
            np.testing.assert_allclose([arm * out["U"][1], arm * out["U"][2], out["U"][3]], M, rtol=1e-9,
                                       atol=1e-9 * np.abs(M).max())
    with pytest.raises(ValueError, match="omega must be 4 finite speeds >= 0 rad/s \\(got -1.0+ for rotor 2\\)"):
        fc.measure_rotor_speeds([200.0, -1.0, 200.0, 200.0])
    with pytest.raises(ValueError, match=r"INDI.rotor_feedback must be in \[0, 1\] \(got 1.5\)"):
        q.Controller(position=q.INDI(rotor_feedback=1.5), attitude=q.INDI())


def test_with_ideal_actuators_the_measured_rotors_are_the_last_command():
    """In the closed loop the simulations hand INDI the rotors' present speeds before each update.
    With ideal actuators those realise the previous command exactly while it is feasible (no rotor
    speed squared below 0, asserted), so full feedback flies the run of the actuator model without lag
    (to round-off), whatever lag the model was given: a hover under the paper's wind from 1 s."""
    base = q.default_controller("indi")
    pos, att = base.position, base.attitude
    instant = base.replace(position=pos.replace(lag=0.0), attitude=att.replace(lag=0.0))
    measured = base.replace(position=pos.replace(lag=0.05, rotor_feedback=1.0), attitude=att.replace(lag=0.05, rotor_feedback=1.0))
    lagged = base.replace(position=pos.replace(lag=0.05), attitude=att.replace(lag=0.05))
    paper = q.Scenario.paper()
    sc = paper.replace(duration=6.0, reference=paper.reference.replace(kind="hover", yaw=0.0),
                       disturbance=paper.disturbance.replace(t_on=1.0))
    a, b, c = (q.simulate(sc, k, log_every=10) for k in (instant, measured, lagged))
    assert a.status == b.status == "ok" and a.metrics["saturated_steps"] == b.metrics["saturated_steps"] == 0
    np.testing.assert_allclose(b.state, a.state, atol=1e-9)
    assert np.abs(c.state - a.state).max() > 1e-4  # the lag the feedback replaced does change the run
    for engine in ("scalar", "auto"):  # the batch engine hands over the same speeds
        runs = study._run_chunk([sc, sc], [instant, measured], 1, engine)
        assert runs[0]["metrics"]["itae"]["x"] == pytest.approx(runs[1]["metrics"]["itae"]["x"], rel=1e-9)


@pytest.mark.parametrize("kind", ["indi", "l1"])
def test_hover_is_held_with_the_hover_command(kind):
    model = q.QuadParams()
    fc = q.FlightController(q.default_controller(kind))
    x = np.r_[0, 0, 1.0, np.zeros(9)]
    for _ in range(200):
        out = fc.update(x, _reference([0, 0, 1.0], np.zeros(3), np.zeros(3), 0.0), dt=1e-3)
    np.testing.assert_allclose(out["U"], [model.mass * model.gravity, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(out["disturbance_position"], 0.0, atol=1e-12)


@pytest.mark.parametrize("kind", ["indi", "l1"])
def test_the_disturbance_estimate_converges_to_a_force_the_model_lacks(kind):
    """A vehicle held level whose velocity obeys the commanded thrust plus a constant acceleration d
    the model does not know (forward Euler at the loop's period T): after 2 s, many filter time
    constants, INDI's estimate is d; L1's is c d / (c + a), c = a e^(-aT) / (1 - e^(-aT)), the
    fixed point of its predictor error under the adaptation law (derived by hand; 0.995 d here)."""
    model = q.QuadParams()
    d = np.array([0.8, -0.5, 0.3])
    dt, a = 1e-3, 5.0
    law = q.INDI(cutoff=30.0) if kind == "indi" else q.L1(cutoff=30.0, predictor=a)
    fc = q.FlightController(q.Controller(position=law, attitude=law, model=model))
    vel, pos = np.zeros(3), np.array([0.0, 0.0, 1.0])
    for _ in range(2000):
        out = fc.update(np.r_[pos, np.zeros(3), vel, np.zeros(3)], _reference([0, 0, 1.0], np.zeros(3), np.zeros(3), 0.0), dt)
        accel = out["U"][0] / model.mass * E3 - model.gravity * E3 + d
        pos, vel = pos + dt * vel, vel + dt * accel
    c = a * np.exp(-a * dt) / (1 - np.exp(-a * dt))
    expected = d if kind == "indi" else c * d / (c + a)
    np.testing.assert_allclose(out["disturbance_position"], expected, rtol=1e-6)


def test_indi_and_l1_remove_the_steady_offset_a_pd_law_keeps_under_wind():
    """On the paper scenario (a 1 m/s^2 mean wind from 5 s) SE(3) with the same position gains holds
    the offset d / kp per axis (hand-derived for a PD law); INDI and L1 hold less than a tenth of it.
    The ideal-loop sets: tuned for this loop (the flight-loop sets' slower filters hold the offset for
    longer than the wind window's mean forgives)."""
    se3 = q.default_controller("se3", "robust")
    offset = lambda c: np.array([q.simulate(None, c).metrics["mean_disturbance_error"][k] for k in "xyz"])
    kp = se3.position.kp
    np.testing.assert_allclose(offset(se3), 1.0 / kp, rtol=0.1)  # the mean over the wind window includes its rise
    for kind in ("indi", "l1"):
        c = q.default_controller(kind, "robust")
        pd = offset(q.Controller(position=q.SE3(kp=c.position.kp, kd=c.position.kd),
                                 attitude=q.SE3(kp=c.attitude.kp, kd=c.attitude.kd)))
        assert np.all(np.abs(offset(c)) < 0.1 * np.abs(pd)), kind
