"""Closed-loop behaviour of the default controllers on the paper scenario (docs/theory.md#dual-loop, theory.md#laws and methods.md#metrics)."""

import numpy as np
import pytest

import quadsmc as q

KINDS = ["gftsmc", "ntsmc", "smc", "pid"]
PLANTS = ["paper", "rigid_body"]


@pytest.fixture(scope="module")
def runs():
    return {(k, p): q.simulate(q.Scenario.paper().replace(plant=p), q.default_controller(k), log_every=10)
            for k in KINDS for p in PLANTS}


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("kind", KINDS)
def test_default_controllers_track_the_spiral_without_divergence(runs, kind, plant):
    r = runs[(kind, plant)]
    assert r.status == "ok" and r.stop_time == pytest.approx(10.0)
    assert np.all(np.isfinite(r.state))
    # Bound on the final tracking error (position norm over the last second, under the
    # 1 m/s² steady wind per axis plus noise): the sliding-mode laws hold each axis inside
    # their boundary layer, e_ss ≈ d / (c (k + eta/Phi)) for SMC (see test_smc_steady_error_...),
    # a few cm at most with the default gains, so |e| < 0.1 m; PID's clamped integrator can
    # supply Ki I_max far above 1 m/s² and removes the steady part, leaving the noise response.
    last = r.t >= 9.0
    ctl = q.default_controller(kind)
    if kind == "pid":
        assert np.all(ctl.position.ki * ctl.position.i_max > 1.0)
    assert np.max(np.linalg.norm(r.error[last, :3], axis=1)) < 0.1
    # The reference is the spiral: z climbs at 0.5 m/s, y starts 1 m off.
    assert r.reference[-1, 2] == pytest.approx(5.0, rel=1e-12)
    assert r.reference[0, 1] == 1.0 and r.error[0, 1] == -1.0


def test_smc_steady_error_under_wind_matches_the_boundary_layer_gain():
    """Inside the boundary layer SMC is linear: e'' = -c e' - (k + eta/Phi)(e' + c e) + d, so a
    steady wind d = 1 m/s² leaves e_ss = d / (c (k + eta/Phi)) on each position axis."""
    s = q.Scenario.paper().replace(disturbance=q.Disturbance(sigma_position=0.0))
    ctl = q.default_controller("smc", "robust")  # the law alone (the default's observer removes e_ss)
    r = q.simulate(s, ctl, log_every=10)
    law = ctl.position
    e_ss = 1.0 / (law.c * (law.k + law.eta / law.phi))
    late = r.t >= 8.0
    np.testing.assert_allclose(r.error[late, :3].mean(axis=0), e_ss, rtol=0.03)


def test_gftsmc_steady_error_under_wind_is_below_the_linearised_bound():
    """Near e = 0 GFTSMC's surface is s ≈ e' + beta l1 e with l1 = (2 - gamma2) eps^(gamma2-1)
    and its reaching gain inside the layer is at least eta/Phi, so e_ss ≤ d Phi / (beta l1 eta)."""
    s = q.Scenario.paper().replace(disturbance=q.Disturbance(sigma_position=0.0))
    r = q.simulate(s, q.default_controller("gftsmc"), log_every=10)
    law = q.default_controller("gftsmc").position
    l1 = (2 - law.gamma2[0]) * law.eps[0] ** (law.gamma2[0] - 1)
    bound = 1.0 * law.phi[0] / (law.beta[0] * l1 * law.eta[0])
    e_ss = r.error[r.t >= 8.0, :3].mean(axis=0)
    assert np.all(e_ss > 0) and np.all(e_ss <= bound)


def test_gftsmc_sliding_variables_enter_the_layer_and_do_not_grow_without_disturbance():
    s = q.Scenario.paper().replace(disturbance=q.Disturbance(enabled=False))
    c = q.default_controller("gftsmc")
    r = q.simulate(s, c)
    phi_p, phi_a = c.position.phi, c.attitude.phi
    after = r.t >= 2.0  # past the initial transient
    s_all = np.abs(np.hstack([r.s_position, r.s_attitude]))
    # inside the boundary layer of each channel
    assert np.all(s_all[after] < np.concatenate([phi_p, phi_a]))
    # |s| does not grow: on the spiral it is periodic (period 2 pi s), so the peak over the
    # second period after the transient is no larger than over the first.
    period = 2 * np.pi
    first = s_all[(r.t >= 2.0) & (r.t < 2.0 + period)].max(axis=0)
    second = s_all[r.t >= 2.0 + period].max(axis=0)
    assert np.all(second <= first * 1.02 + 1e-12)


def test_gftsmc_sliding_variables_decrease_towards_a_set_point():
    """Lyapunov decrease of |s| in the closed loop: from an offset start to a hover point the
    peak |s| of every channel over successive 0.25 s windows never grows, down to the
    quasi-sliding band of the sampled law (below 1e-7: the paper reaching law's k2 sig^rho2(s)
    has an unbounded slope at 0, so at a fixed step |s| settles in a band instead of at 0). The law
    alone: the ideal-loop set, which runs without the position loop's observer (the default carries
    one, whose estimate moves s while it converges)."""
    s = q.Scenario.paper().replace(reference=q.Reference(kind="hover", center=[0.3, -0.2, 0.2], yaw=0.1),
                                   disturbance=q.Disturbance(enabled=False), duration=4.0)
    r = q.simulate(s, q.default_controller("gftsmc", "robust"))
    s_all = np.abs(np.hstack([r.s_position, r.s_attitude]))
    # past the coupled transient of the first second (attitude settling while position moves)
    peaks = [s_all[(r.t >= a) & (r.t < a + 0.25)].max(axis=0) for a in np.arange(1.0, 4.0, 0.25)]
    band = 1e-7
    for earlier, later in zip(peaks, peaks[1:]):
        assert np.all((later <= earlier + 1e-12) | (later < band)), (earlier, later)
    assert np.all((peaks[-1] < 1e-3 * peaks[0]) | (peaks[-1] < band))  # three decades, or into the band


def test_hover_equilibrium_is_held_exactly():
    s = q.Scenario.paper().replace(reference=q.Reference(kind="hover", yaw=0.0), duration=1.0,
                                   disturbance=q.Disturbance(enabled=False))
    for kind in KINDS:
        r = q.simulate(s, q.default_controller(kind))
        assert np.max(np.abs(r.state)) < 1e-12
        np.testing.assert_allclose(r.U[:, 0], 0.65 * 9.81, rtol=1e-14)


def test_step_refinement_changes_the_metrics_by_under_one_percent():
    coarse = q.simulate(q.Scenario.paper(), q.default_controller("gftsmc"), log_every=100).metrics
    fine = q.simulate(q.Scenario.paper().replace(dt=5e-5), q.default_controller("gftsmc"), log_every=200).metrics
    for key in ("settling_time", "max_disturbance_error", "rmse"):
        for ch in ("x", "y", "z", "yaw"):
            a, b = coarse[key][ch], fine[key][ch]
            if a == 0.0 and b == 0.0:
                continue
            # settling times are resolved to one step (1e-4 s) on top of the 1 %; the yaw
            # disturbance error is round-off (1e-14 rad) on the paper plant
            assert abs(a - b) <= 0.01 * abs(a) + (1e-4 if key == "settling_time" else 1e-9), (key, ch, a, b)


def test_two_runs_with_one_seed_are_bit_identical_and_another_seed_differs():
    s = q.Scenario.paper().replace(duration=6.0)
    a = q.simulate(s, q.default_controller("gftsmc"))
    b = q.simulate(s, q.default_controller("gftsmc"))
    for name in ("t", "state", "U", "omega", "error", "s_position", "s_attitude"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    c = q.simulate(s.replace(disturbance=q.Disturbance(seed=1)), q.default_controller("gftsmc"))
    assert not np.array_equal(a.state, c.state)
    assert np.array_equal(a.state[a.t < 5.0], c.state[c.t < 5.0])  # identical before the wind


def test_log_every_keeps_every_nth_sample_and_metrics_from_every_step():
    s = q.Scenario.paper().replace(duration=6.0)
    full = q.simulate(s, q.default_controller("smc"))
    thin = q.simulate(s, q.default_controller("smc"), log_every=7)
    assert len(thin.t) == 60000 // 7 + 1
    np.testing.assert_array_equal(thin.state, full.state[::7])
    assert thin.metrics == full.metrics


def test_settling_time_metric_by_hand_on_the_logged_error():
    r = q.simulate(q.Scenario.paper(), q.default_controller("smc"))
    before = r.t < 5.0
    for i, ch in enumerate(("x", "y", "z", "yaw")):
        tol = 0.01
        bad = np.nonzero(np.abs(r.error[before, i]) > tol)[0]
        expected = 0.0 if len(bad) == 0 else r.t[bad[-1] + 1]
        assert r.metrics["settling_time"][ch] == pytest.approx(expected, abs=1e-12)
        assert r.metrics["max_disturbance_error"][ch] == pytest.approx(np.max(np.abs(r.error[~before, i])), rel=1e-15)


def test_control_total_variation_by_hand():
    r = q.simulate(q.Scenario.paper(), q.default_controller("smc"))
    w = (r.t >= 1.0) & (r.t <= 5.0)
    tv = np.abs(np.diff(r.U[w], axis=0)).sum(axis=0)
    for i, name in enumerate(("U1", "U2", "U3", "U4")):
        assert r.metrics["control_variation"][name] == pytest.approx(tv[i], rel=1e-9)


def test_rotor_actuators_respect_their_limits_and_lag():
    s = q.Scenario.paper().replace(actuators=q.Actuators(model="rotors", omega_max=400.0, motor_time_constant=0.02))
    r = q.simulate(s, q.default_controller("smc"))
    assert r.status == "ok"
    assert r.omega.max() <= 400.0 + 1e-9 and r.omega.min() >= 0.0
    np.testing.assert_allclose(r.U[:, 0], 3.13e-5 * np.sum(r.omega**2, axis=1), rtol=1e-12)
    # first-order lag: the rotor speeds change by at most (target - current) dt / tau per step
    assert np.max(np.abs(np.diff(r.omega, axis=0))) <= 400.0 * 1e-4 / 0.02 + 1e-9


def test_sampled_reference_reproduces_the_spiral_it_was_sampled_from():
    t = np.linspace(0, 10, 201)
    pos = np.column_stack([np.sin(t), np.cos(t), 0.5 * t])
    ref = q.Reference(kind="sampled", times=t, positions=pos, yaw_samples=np.full_like(t, 0.5))
    spiral = q.Reference()
    for tt in (0.5, 3.21, 7.77):
        a, b = ref.evaluate(tt), spiral.evaluate(tt)
        np.testing.assert_allclose(a["position"], b["position"], atol=1e-5)
        np.testing.assert_allclose(a["velocity"], b["velocity"], atol=1e-3)
        np.testing.assert_allclose(a["acceleration"], b["acceleration"], atol=2e-2)
    m_sampled = q.simulate(q.Scenario.paper().replace(reference=ref), q.default_controller("smc"), log_every=100).metrics
    m_spiral = q.simulate(q.Scenario.paper(), q.default_controller("smc"), log_every=100).metrics
    assert m_sampled["max_disturbance_error"]["x"] == pytest.approx(m_spiral["max_disturbance_error"]["x"], rel=0.05)


@pytest.mark.parametrize("kind", ["circle", "lemniscate", "hover"])
def test_other_references_are_tracked(kind):
    s = q.Scenario.paper().replace(reference=q.Reference(kind=kind, center=[0.0, 0.0, 1.0]))
    r = q.simulate(s, q.default_controller("gftsmc"), log_every=10)
    assert r.status == "ok"
    assert np.max(np.abs(r.error[(r.t > 3) & (r.t < 5), :3])) < 0.05
