"""Property-based tests: any vehicle, gains, scenario values or array shapes either
raise a ValueError naming the offending parameter, or simulate to finite arrays with status
'ok' or 'diverged' — never a crash, a hang, a silent NaN, or a warning.

Seeded and bounded by default (profile 'ci'); QUADSMC_HYPOTHESIS_PROFILE=long runs more."""

import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadsmc as q

settings.register_profile("ci", max_examples=60, derandomize=True, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("QUADSMC_HYPOTHESIS_PROFILE", "ci"))

wild = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e3, 1e3), st.floats(1e-6, 10.0),
                 st.integers(-5, 5))
gain = st.one_of(wild, st.lists(wild, min_size=0, max_size=4))
SHORT = q.Scenario.paper().replace(duration=0.3, dt=1e-3, disturbance=q.Disturbance(t_on=0.1))
ARRAYS = ("t", "state", "reference", "error", "U", "omega", "s_position", "s_attitude", "attitude_command", "virtual_control")


def check_run(scenario, controller):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = q.simulate(scenario, controller)
    assert r.status in ("ok", "diverged")
    for name in ARRAYS:
        assert np.all(np.isfinite(getattr(r, name))), name
    # a run whose very first command is not finite stops at t = 0 with no sample
    assert (len(r.t) >= 1 or r.status == "diverged") and np.isfinite(r.stop_time)
    return r


def names_the_parameter(err: ValueError, names) -> bool:
    msg = str(err)
    return any(n in msg for n in names)


@given(st.dictionaries(st.sampled_from(list(q.QuadParams().to_dict())), wild, max_size=4))
def test_any_vehicle_is_rejected_by_name_or_simulates(changes):
    try:
        p = q.QuadParams(**changes)
    except ValueError as e:
        assert names_the_parameter(e, [f"QuadParams.{k}" for k in changes]), str(e)
        return
    check_run(SHORT.replace(vehicle=p), q.default_controller("smc"))


LAWS = {"GFTSMC": q.GFTSMC, "NTSMC": q.NTSMC, "SMC": q.SMC, "PID": q.PID}


@given(st.sampled_from(sorted(LAWS)), st.data(), st.sampled_from(["position", "attitude"]))
def test_any_gains_are_rejected_by_name_or_simulate(name, data, loop):
    cls = LAWS[name]
    keys = list(cls().to_dict())
    changes = data.draw(st.dictionaries(st.sampled_from(keys), gain, max_size=3))
    try:
        law = cls(**changes)
    except ValueError as e:
        assert names_the_parameter(e, [f"{name}.{k}" for k in changes]), str(e)
        return
    check_run(SHORT, q.default_controller("gftsmc").replace(**{loop: law}))


@given(dt=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(1e-4, 5e-3)),
       duration=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(0.0, 0.5)),
       control_every=st.one_of(st.integers(-3, 20), st.floats(0, 5)),
       t_on=st.one_of(st.floats(allow_nan=True), st.floats(0, 1)),
       steady=gain, sigma=wild, seed=st.one_of(st.integers(-3, 2**64 + 5), st.floats(0, 3)))
def test_any_scenario_values_are_rejected_by_name_or_simulate(dt, duration, control_every, t_on, steady, sigma, seed):
    try:
        dist = q.Disturbance(t_on=t_on, steady_position=steady, sigma_position=sigma, seed=seed)
        s = SHORT.replace(dt=dt, duration=duration, control_every=control_every, disturbance=dist)
    except ValueError as e:
        assert names_the_parameter(e, ["dt", "duration", "control_every", "Disturbance.t_on", "Disturbance.steady_position",
                                       "Disturbance.sigma_position", "Disturbance.seed"]), str(e)
        return
    if s.steps > 20000:
        return  # a legal but long run; the bound here keeps the suite fast
    check_run(s, q.default_controller("pid"))


shapes = st.lists(st.integers(0, 13), min_size=0, max_size=3).map(tuple)


@given(shapes, shapes, st.floats(allow_nan=True, allow_infinity=True))
def test_any_array_shapes_are_rejected_by_name_or_computed(shape_a, shape_b, value):
    a, b = np.full(shape_a, value), np.full(shape_b, value)
    p = q.QuadParams()
    calls = [("U", lambda: q.mix(a, p)), ("omega", lambda: q.unmix(a, p)),
             ("state", lambda: q.plant_derivative(a, b if b.shape == (4,) else np.zeros(4), 0.0, np.zeros(6), p)),
             ("e", lambda: q.SMC().evaluate(a, b)), ("initial_state", lambda: SHORT.replace(initial_state=a))]
    for name, call in calls:
        try:
            out = call()
        except ValueError as e:
            assert name in str(e) or "de" in str(e) or "U" in str(e), str(e)
            continue
        if isinstance(out, np.ndarray):
            assert out.dtype == np.float64


@given(st.floats(-1e6, 1e6), st.floats(-1e3, 1e3))
def test_disturbance_samples_are_finite_and_zero_before_onset(t, t_on):
    d = q.Disturbance(t_on=abs(t_on), sigma_position=0.5, sigma_attitude=0.1)
    v = d.evaluate(t)
    assert np.all(np.isfinite(v))
    if t < abs(t_on):
        assert np.all(v == 0.0)


# ------------------------------------------------------------------------------------------------
# Symmetries and round trips (docs/theory.md#mixing, theory.md#laws), on random inputs

finite = st.floats(-50.0, 50.0, allow_nan=False)
positive = st.floats(0.01, 20.0)
triple = st.lists(finite, min_size=3, max_size=3)


@given(kp=st.lists(positive, min_size=3, max_size=3), ki=st.lists(positive, min_size=3, max_size=3),
       kd=st.lists(positive, min_size=3, max_size=3), i_max=st.lists(positive, min_size=3, max_size=3),
       e=triple, de=triple, integral=triple, dt=st.floats(1e-5, 1.0))
def test_pid_is_odd(kp, ki, kd, i_max, e, de, integral, dt):
    """PID(−e, −ė, −I) = −PID(e, ė, I): the law and its clamp are symmetric about zero."""
    pid = q.PID(kp=kp, ki=ki, kd=kd, i_max=i_max)
    v, i_next = pid.evaluate(e, de, dt=dt, integral=integral)
    w, j_next = pid.evaluate(-np.array(e), -np.array(de), dt=dt, integral=-np.array(integral))
    np.testing.assert_array_equal(j_next, -i_next)
    np.testing.assert_array_equal(w, -v)
    assert np.all(np.abs(i_next) <= np.array(i_max))


@given(e=triple, de=triple)
def test_sliding_mode_laws_are_odd(e, de):
    """Every sliding-mode law is odd in (e, ė): v(−e, −ė) = −v(e, ė) and s likewise."""
    e, de = np.array(e) / 10, np.array(de) / 10
    for law in (q.default_controller("gftsmc").position, q.default_controller("ntsmc").attitude,
                q.default_controller("smc").position):
        v, s = law.evaluate(e, de)
        w, r = law.evaluate(-e, -de)
        np.testing.assert_allclose(w, -v, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(r, -s, rtol=1e-13, atol=1e-13)


@given(U1=st.floats(1.0, 20.0), frac=st.lists(st.floats(-0.9, 0.9), min_size=3, max_size=3))
def test_mix_and_unmix_round_trip_on_feasible_inputs(U1, frac):
    """Inputs with every rotor's squared speed positive: unmix(mix(U)) = U (docs/theory.md#mixing)."""
    P = q.QuadParams()
    # the largest |U2|, |U3| and |U4| that keep every square positive, scaled by frac
    U = np.array([U1, frac[0] * U1 / 4, frac[1] * U1 / 4, frac[2] * U1 / 8 * P.drag_coeff / P.thrust_coeff])
    omega = q.mix(U, P)
    assert np.all(omega > 0)
    np.testing.assert_allclose(q.unmix(omega, P), U, rtol=1e-11, atol=1e-11 * U1)
