"""Mixing of docs/theory.md#mixing: round trip and the sign of each input against single-rotor changes."""

import numpy as np
import pytest

import quadsmc as q

P = q.QuadParams()


@pytest.mark.parametrize("U", [[P.mass * P.gravity, 0, 0, 0], [7.0, 0.3, -0.2, 0.01], [5.0, -1.0, 1.0, -0.05]])
def test_unmix_inverts_mix_for_feasible_inputs(U):
    U = np.array(U, dtype=float)
    omega = q.mix(U, P)
    assert np.all(omega > 0)  # feasible: no clipping happened
    np.testing.assert_allclose(q.unmix(omega, P), U, rtol=1e-12, atol=1e-12)


def test_hover_rotor_speed_is_sqrt_mg_over_4b():
    omega = q.mix([P.mass * P.gravity, 0, 0, 0], P)
    # sqrt(0.65 * 9.81 / (4 * 3.13e-5)) to 30 digits in decimal arithmetic (docs/theory.md#default-vehicle: ≈ 225.7)
    expected = 225.677892541800882083156978590
    np.testing.assert_allclose(omega, expected, rtol=1e-14)
    assert P.hover_rotor_speed == pytest.approx(expected, rel=1e-14)
    assert 4 * P.thrust_coeff * omega[0] ** 2 == pytest.approx(P.mass * P.gravity, rel=1e-14)
    assert q.omega_r(omega) == 0.0


def test_single_rotor_changes_have_the_signs_of_the_rotor_layout():
    w = np.full(4, 200.0)
    base = q.unmix(w, P)
    up2 = q.unmix(w + [0, 10, 0, 0], P) - base  # rotor 2 on +y_B, counter-clockwise
    assert up2[1] > 0 and up2[3] < 0 and up2[2] == 0
    up1 = q.unmix(w + [10, 0, 0, 0], P) - base  # rotor 1 on +x_B, clockwise
    assert up1[2] < 0 and up1[3] > 0 and up1[1] == 0
    # hand value: U2 = b (w2^2 - w4^2) = 3.13e-5 * (210^2 - 200^2)
    assert up2[1] == pytest.approx(3.13e-5 * (210**2 - 200**2), rel=1e-12)
    assert q.omega_r([1.0, 2.0, 3.0, 4.0]) == 2 + 4 - 1 - 3


def test_infeasible_input_is_clipped_to_zero_speed():
    omega = q.mix([1.0, 5.0, 0, 0], P)  # roll demand beyond what 1 N of thrust allows
    assert omega[3] == 0.0 and np.all(np.isfinite(omega))


# ------------------------------------------------------------------------------------------------
# Rotor efficiency (docs/theory.md#rotor-efficiency)

def test_a_weak_rotor_gives_its_share_of_thrust_and_torque_by_hand():
    weak = P.replace(rotor_efficiency=[1.0, 0.7, 1.0, 1.0])
    w = np.array([200.0, 210.0, 220.0, 230.0])
    b, d = P.thrust_coeff, P.drag_coeff
    f = b * w**2 * [1.0, 0.7, 1.0, 1.0]
    tau = d * w**2 * [1.0, 0.7, 1.0, 1.0]
    # plus layout: U1 = sum f, U2 = f2 - f4, U3 = f3 - f1, U4 = tau1 + tau3 - tau2 - tau4
    expected = [f.sum(), f[1] - f[3], f[2] - f[0], tau[0] + tau[2] - tau[1] - tau[3]]
    np.testing.assert_allclose(q.unmix(w, weak), expected, rtol=1e-13)
    # all ones: the paper's arithmetic, bit for bit
    assert np.array_equal(q.unmix(w, P.replace(rotor_efficiency=[1, 1, 1, 1])), q.unmix(w, P))


@pytest.mark.parametrize("layout", ["plus", "x"])
def test_a_mixer_that_knows_the_efficiencies_realises_U_and_one_that_does_not_falls_short(layout):
    vehicle = (P if layout == "plus" else q.QuadParams.crazyflie("cf2x_L250"))
    uneven = vehicle.replace(rotor_efficiency=[0.8, 1.0, 1.15, 0.9])
    U = np.array([vehicle.mass * vehicle.gravity, 0.01 * vehicle.mass, -0.02 * vehicle.mass, 0.0])
    knows = q.mix(U, uneven)
    np.testing.assert_allclose(q.unmix(knows, uneven)[:3], U[:3], rtol=1e-10, atol=1e-12)
    blind = q.unmix(q.mix(U, vehicle), uneven)  # the nominal mixer on the uneven vehicle
    # U1 falls short by the mean efficiency loss; rotor 1 (the weakest) leaves a moment the loops must reject
    assert blind[0] == pytest.approx(U[0] * np.mean([0.8, 1.0, 1.15, 0.9]), rel=0.02)
    assert abs(blind[2] - U[2]) > 0.01 * vehicle.mass * 0.5


def test_an_efficiency_out_of_range_is_an_error_naming_the_rotor():
    with pytest.raises(ValueError, match=r"QuadParams.rotor_efficiency\[2\] must be in \(0, 2\]"):
        P.replace(rotor_efficiency=[1.0, 1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="rotor_efficiency"):
        P.replace(rotor_efficiency=[1.0, 1.0])


def test_the_engines_agree_on_an_uneven_vehicle_and_the_weak_rotor_turns_faster():
    from quadsmc import _core

    sc = q.Scenario.paper().replace(duration=6.0)
    sc = sc.replace(actuators=sc.actuators.replace(model="rotors", omega_max=400.0, motor_time_constant=0.01))
    uneven = sc.replace(vehicle=sc.vehicle.replace(rotor_efficiency=[0.75, 1.0, 1.0, 1.0]))
    ctl = q.default_controller("gftsmc").replace(model=sc.vehicle)
    scalar = _core._run_batch([sc, uneven], [ctl, ctl], 1, None, "scalar")
    assert scalar[0]["status"] == scalar[1]["status"] == "ok"
    assert scalar[1]["metrics"]["itae"]["x"] != scalar[0]["metrics"]["itae"]["x"]
    for e in (e["name"] for e in q.engines() if e["available"] and e["name"] != "scalar"):
        for a, b in zip(scalar, _core._run_batch([sc, uneven], [ctl, ctl], 1, None, e)):
            assert b["status"] == a["status"]
            for ch in ("x", "y", "z"):
                np.testing.assert_allclose(b["metrics"]["max_disturbance_error"][ch], a["metrics"]["max_disturbance_error"][ch],
                                           rtol=1e-6)
                np.testing.assert_allclose(b["metrics"]["itae"][ch], a["metrics"]["itae"][ch], rtol=1e-6)
    r = q.simulate(uneven, ctl)
    late = np.asarray(r.t) > 3.0
    omega = np.asarray(r.omega)
    # the weak rotor 1 turns faster than its opposite rotor 3 to give the pitch balance
    assert omega[late, 0].mean() > 1.05 * omega[late, 2].mean()


# ------------------------------------------------------------------------------------------------
# The mixer's priorities at the speed limits (docs/theory.md#mixer-priorities)

CLIP = q.Actuators(model="rotors", omega_max=500.0)
PRIORITIZED = CLIP.replace(mixer="prioritized")


@pytest.mark.parametrize("U", [[P.mass * P.gravity, 0, 0, 0], [7.0, 0.3, -0.2, 0.01], [5.0, -1.0, 1.0, -0.05]])
def test_within_the_limits_both_mixers_are_the_plain_inverse_mixing(U):
    for a in (CLIP, PRIORITIZED):
        omega, saturated = q.rotor_speeds(U, P, a)
        assert not saturated
        np.testing.assert_allclose(omega, q.mix(U, P), rtol=1e-12)


def test_a_roll_beyond_the_floor_keeps_the_thrust_and_gets_the_share_that_fits_by_hand():
    # plus layout: rotors 2 and 4 carry U1/(4b) +- U2/(2b) in omega^2; with U1 = 1 N and U2 = 5 N rotor 4
    # would need a negative square. The roll share that fits is lambda = (U1/4b) / (U2/2b) = U1 / (2 U2) = 0.1.
    U = [1.0, 5.0, 0.0, 0.0]
    omega, saturated = q.rotor_speeds(U, P, PRIORITIZED)
    assert saturated and omega[3] == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(q.unmix(omega, P), [1.0, 0.5, 0.0, 0.0], atol=1e-9)
    # clipping rotor 4 alone: U1 = b (3 U1/4b + U2/2b) = 3 U1/4 + U2/2 = 3.25 N, U2 = U1/4 + U2/2 = 2.75 N
    clipped, _ = q.rotor_speeds(U, P, CLIP)
    np.testing.assert_allclose(q.unmix(clipped, P)[:3], [3.25, 2.75, 0.0], atol=1e-9)


def test_a_thrust_beyond_the_ceiling_is_scaled_to_it_and_the_moments_get_no_room():
    full = 4 * P.thrust_coeff * 500.0**2  # 31.3 N
    omega, saturated = q.rotor_speeds([40.0, 0.3, 0.0, 0.01], P, PRIORITIZED)
    assert saturated
    np.testing.assert_allclose(omega, 500.0, rtol=1e-12)
    np.testing.assert_allclose(q.unmix(omega, P), [full, 0.0, 0.0, 0.0], atol=1e-9)


def test_a_thrust_a_weak_rotor_cannot_give_is_lowered_for_all_four_and_adds_no_moment():
    # rotor 1 at 70 % efficiency is asked 1/0.7 of its share: at 80 % of the even vehicle's full thrust it
    # would need more than 500 rad/s. Scaling the thrust share keeps the four in balance (U2 = U3 = U4 = 0)
    # at the largest thrust rotor 1 can carry, 4 b (0.7 * 500^2) = 21.9 N; clipping rotor 1 alone pitches.
    weak = P.replace(rotor_efficiency=[0.7, 1.0, 1.0, 1.0])
    U = [0.8 * 4 * P.thrust_coeff * 500.0**2, 0.0, 0.0, 0.0]
    omega, saturated = q.rotor_speeds(U, weak, PRIORITIZED)
    assert saturated
    np.testing.assert_allclose(q.unmix(omega, weak), [4 * P.thrust_coeff * 0.7 * 500.0**2, 0, 0, 0], atol=1e-9)
    clipped, _ = q.rotor_speeds(U, weak, CLIP)
    # rotor 1 (on +x) falls short by (0.8 - 0.7) b 500^2: U3 = f3 - f1 = 0.7825 N of pitch nobody asked for
    assert q.unmix(clipped, weak)[2] == pytest.approx(0.1 * P.thrust_coeff * 500.0**2, rel=1e-9)


def test_yaw_gives_way_before_roll_and_pitch():
    hover = P.mass * P.gravity
    # rotors 1 and 3 carry hover/4b + d/(4b') per unit of U4 and rotors 2, 4 minus it: a yaw moment that would
    # stop rotors 2 and 4 does not fit; the roll moment does
    U = [hover, 0.4, 0.0, 0.5]
    omega, saturated = q.rotor_speeds(U, P, PRIORITIZED)
    got = q.unmix(omega, P)
    assert saturated
    np.testing.assert_allclose(got[:3], U[:3], rtol=1e-9)  # thrust and roll exactly
    assert 0.0 < got[3] < U[3] and min(omega) == pytest.approx(0.0, abs=1e-6)  # yaw reduced until a rotor sits at 0


def test_the_prioritized_mixer_never_raises_the_thrust_and_stays_within_the_limits():
    rng = np.random.default_rng(3)
    full = 4 * P.thrust_coeff * 500.0**2
    for _ in range(500):
        U = [rng.uniform(0.0, 40.0), rng.normal(0, 3.0), rng.normal(0, 3.0), rng.normal(0, 0.3)]
        omega, _ = q.rotor_speeds(U, P, PRIORITIZED)
        assert np.all(omega >= 0.0) and np.all(omega <= 500.0 * (1 + 1e-12))
        np.testing.assert_allclose(q.unmix(omega, P)[0], min(U[0], full), rtol=1e-9)


def test_a_bad_mixer_name_is_refused_by_name():
    with pytest.raises(ValueError, match="Actuators.mixer"):
        q.Actuators(mixer="priority")


@pytest.mark.slow
def test_the_prioritized_mixer_keeps_the_default_flying_a_lighter_vehicle_that_clipping_loses():
    """The flight-loop default on the paper stack with a vehicle 20 % lighter than its model: each
    chattering moment that asks a rotor below zero raises the thrust when the mixer clips, the vehicle
    climbs away from the reference (z error 1.7 m) and the position observer, which learns from the
    command, winds the other way. With the thrust kept (docs/theory.md#mixer-priorities) it holds the track."""
    from quadsmc import robust, uncertainty
    from quadsmc.cli import common

    base = uncertainty.robust_scenario(common.load_study("paper_flight", None).scenario)
    ctl = robust.nominal_models({"gftsmc": q.default_controller("gftsmc")}, base)["gftsmc"]
    light = base.replace(vehicle=base.vehicle.replace(mass=0.8 * base.vehicle.mass))
    errors = {}
    for mixer in ("clip", "prioritized"):
        m = q.simulate(light.replace(actuators=light.actuators.replace(mixer=mixer)), ctl).metrics
        errors[mixer] = max(m["max_disturbance_error"][c] for c in "xyz")
    assert errors["clip"] > 0.5 and errors["prioritized"] < 0.05, errors


def test_the_engines_agree_with_the_prioritized_mixer():
    from quadsmc import _core

    sc = q.Scenario.paper().replace(duration=4.0)
    sc = sc.replace(actuators=PRIORITIZED.replace(omega_max=300.0, motor_time_constant=0.01))  # 300 rad/s: it saturates
    light = sc.replace(vehicle=sc.vehicle.replace(mass=0.55))
    ctl = q.default_controller("gftsmc", "robust").replace(model=sc.vehicle)
    scalar = _core._run_batch([sc, light], [ctl, ctl], 1, None, "scalar")
    assert all(r["status"] == "ok" for r in scalar)
    assert scalar[0]["metrics"]["saturation_share"] > 0
    for e in (e["name"] for e in q.engines() if e["available"] and e["name"] != "scalar"):
        for a, b in zip(scalar, _core._run_batch([sc, light], [ctl, ctl], 1, None, e)):
            assert b["status"] == a["status"]
            for ch in ("x", "y", "z"):
                np.testing.assert_allclose(b["metrics"]["itae"][ch], a["metrics"]["itae"][ch], rtol=1e-6)
