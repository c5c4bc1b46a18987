"""Bad input: a ValueError that names the parameter and its allowed range; never a crash."""

import math

import numpy as np
import pytest

import quadsmc as q


@pytest.mark.parametrize("make,needle", [
    (lambda: q.QuadParams(mass=-1.0), "QuadParams.mass must be finite and > 0"),
    (lambda: q.QuadParams(Ixx=0.0), "QuadParams.Ixx must be finite and > 0"),
    (lambda: q.QuadParams(mass=float("nan")), "QuadParams.mass"),
    (lambda: q.QuadParams(mass="heavy"), "QuadParams.mass must be a number"),
    (lambda: q.GFTSMC(k1=float("nan")), "GFTSMC.k1 must be in (0, 1e6]"),
    (lambda: q.GFTSMC(gamma2=[0.5, 1.0, 0.5]), "GFTSMC.gamma2[1] must be in (0, 1)"),
    (lambda: q.GFTSMC(gamma2=0.0), "GFTSMC.gamma2 must be in (0, 1)"),
    (lambda: q.GFTSMC(gamma1=0.9), "GFTSMC.gamma1 must be in (1, 3]"),
    (lambda: q.GFTSMC(phi=0.0), "GFTSMC.phi must be in [1e-6, 1e6]"),
    (lambda: q.GFTSMC(eps=-1.0), "GFTSMC.eps must"),
    (lambda: q.GFTSMC(alpha=[1.0, 2.0]), "GFTSMC.alpha must be a number or a sequence of 3 numbers"),
    (lambda: q.GFTSMC(alhpa=1.0), "GFTSMC has no parameter 'alhpa'"),
    (lambda: q.NTSMC(p=4), "NTSMC.p must be an odd integer in [1, 999]"),
    (lambda: q.NTSMC(p=7, q=3), "NTSMC.p/q must be in (1, 2)"),
    (lambda: q.SMC(c=0.0), "SMC.c must be in (0, 1e6]"),
    (lambda: q.SMC(phi=-0.1), "SMC.phi must"),
    (lambda: q.PID(kp=float("inf")), "PID.kp must"),
    (lambda: q.Scenario.paper().replace(dt=0.0), "dt must be finite and > 0"),
    (lambda: q.Scenario.paper().replace(dt=-1e-4), "dt must be finite and > 0"),
    (lambda: q.Scenario.paper().replace(duration=1e-5), "duration must be finite and >= dt"),
    (lambda: q.Scenario.paper().replace(duration=1e6, dt=1e-5), "duration must be at most 2e9 * dt (s), 2e9 steps"),
    (lambda: q.Scenario.paper().replace(plant="rigid"), "Scenario.plant must be one of 'paper', 'rigid_body'"),
    (lambda: q.Scenario.paper().replace(initial_state=np.zeros(11)), "Scenario.initial_state must be an array of shape (12,)"),
    (lambda: q.Scenario.paper().replace(control_every=0), "Scenario.control_every"),
    (lambda: q.Scenario.paper().replace(vehicle=q.QuadParams(), dt=float("nan")), "dt"),
    (lambda: q.Disturbance(sample_time=0.0), "Disturbance.sample_time must be finite and > 0"),
    (lambda: q.Disturbance(seed=-1), "Disturbance.seed"),
    (lambda: q.Actuators(omega_max=-5.0), "Actuators.omega_max"),
    (lambda: q.Actuators(model="magic"), "Actuators.model must be one of 'ideal', 'rotors'"),
    (lambda: q.Reference(kind="sampled"), "reference.kind 'sampled' needs times and positions"),
    (lambda: q.Reference(kind="sampled", times=[0, 1, 1], positions=np.zeros((3, 3))), "strictly increasing"),
    (lambda: q.Reference(kind="sampled", times=[0, 1], positions=np.zeros((2, 2))), "Reference.positions must be an array of shape (N, 3)"),
    (lambda: q.Controller(max_tilt=2.0), "controller.max_tilt must be in (0, 1.5) rad"),
    (lambda: q.Controller(position="gftsmc"), "Controller.position must be a law: GFTSMC, NTSMC, SMC, PID, STSMC, Composite, Mellinger, SE3, INDI or L1"),
    (lambda: q.default_controller("lqr"), "kind must be one of 'gftsmc', 'ntsmc', 'smc', 'pid'"),
    (lambda: q.mix(np.zeros(3), q.QuadParams()), "U must be an array of shape (4,)"),
    (lambda: q.unmix([1.0, -1.0, 1.0, 1.0], q.QuadParams()), "omega must be >= 0"),
    (lambda: q.plant_derivative(np.zeros((12, 1)), np.zeros(4), 0.0, np.zeros(6), q.QuadParams()), "state must be an array of shape (12,)"),
    (lambda: q.plant_derivative(np.zeros(12), np.zeros(4), 0.0, np.zeros(5), q.QuadParams()), "disturbance must be an array of shape (6,)"),
    (lambda: q.plant_derivative(np.zeros(12), np.zeros(4), 0.0, np.zeros(6), q.QuadParams(), "full"), "model must be one of"),
    (lambda: q.GFTSMC().evaluate(np.zeros(2), np.zeros(3)), "e must be an array of shape (3,)"),
    (lambda: q.GFTSMC().evaluate(np.zeros(3), [np.nan, 0, 0]), "de must be finite"),
    (lambda: q.simulate(q.Scenario.paper(), q.default_controller(), log_every=0), "log_every must be an integer >= 1"),
    (lambda: q.simulate("paper"), "scenario must be a quadsmc.Scenario"),
    (lambda: q.simulate(q.Scenario.paper().replace(duration=1e4, dt=1e-5)), "raise log_every"),
])
def test_bad_input_is_a_value_error_naming_the_parameter(make, needle):
    with pytest.raises(ValueError) as info:
        make()
    assert needle in str(info.value)


def test_controller_model_is_validated_when_simulating():
    ctl = q.default_controller("smc").replace(model=q.QuadParams(mass=1.0))
    assert ctl.model.mass == 1.0  # a valid nominal model, different from the plant
    r = q.simulate(q.Scenario.paper().replace(duration=1.0), ctl)
    assert r.status == "ok"


def test_values_are_immutable_and_replace_validates():
    p = q.QuadParams()
    with pytest.raises(AttributeError):
        p.mass = 2.0
    assert p.replace(mass=2.0).mass == 2.0 and p.mass == 0.65
    with pytest.raises(ValueError, match="QuadParams.mass"):
        p.replace(mass=0.0)


def test_a_diverging_run_returns_a_status_and_finite_arrays():
    # Tiny controller gains against a strong wind: the vehicle is blown away.
    weak = q.Controller(position=q.SMC(c=0.01, k=0.0, eta=0.0), attitude=q.SMC(c=20.0, k=40.0))
    s = q.Scenario.paper().replace(disturbance=q.Disturbance(t_on=0.0, steady_position=[400.0, 0.0, 0.0]),
                                   duration=10.0)
    r = q.simulate(s, weak)
    assert r.status == "diverged" and r.status_detail and r.stop_time < 10.0
    assert len(r.t) == len(r.state) and np.all(np.isfinite(r.state)) and np.all(np.isfinite(r.U))
    assert not math.isnan(r.stop_time)


def test_a_gain_given_as_one_number_is_named_without_an_axis():
    with pytest.raises(ValueError, match=r"^SMC\.k must be in \[0, 1e6\] \(got -1\)$"):
        q.SMC(k=-1.0)
    with pytest.raises(ValueError, match=r"^PID\.kp must be"):
        q.PID().replace(kp=-2)
    with pytest.raises(ValueError, match=r"^SMC\.k\[1\] must be in \[0, 1e6\]"):
        q.SMC(k=[1.0, -1.0, 1.0])  # given per axis: the axis is named


def test_str_is_readable_and_repr_stays_the_definition():
    ctl = q.default_controller("gftsmc")
    text = str(ctl)
    lines = text.splitlines()
    assert len(lines) > 20 and max(map(len, lines)) < 80  # one parameter per line
    assert "    gamma1=1.4," in lines  # equal axes as one number, nested values indented
    assert any(l.startswith("    alpha=[") for l in lines)  # axes that differ as a list (the attitude loop)
    assert "\n" not in repr(ctl) and repr(ctl).startswith("Controller(position=GFTSMC(alpha=array(")
    assert "\n  dt=0.0001," in str(q.Scenario.paper())
