"""Composable sliding-mode laws (docs/theory.md#composable-laws): the named laws as compositions of one surface
and one reaching law, bit for bit on every engine; the pieces against hand-derived values; the
super-twisting law's finite-time convergence under a Lipschitz disturbance; the compositions that
are refused and why."""

import math

import numpy as np
import pytest

import quadsmc as q

SHORT = q.Scenario.paper().replace(duration=7.0)  # the wind starts at 5 s


def as_composite(law):
    """The composition a named law is, built from its own parameters."""
    n = type(law).__name__
    if n == "GFTSMC":
        return q.Composite(
            surface=q.FastTerminalSurface(alpha=law.alpha, beta=law.beta, gamma1=law.gamma1, gamma2=law.gamma2, eps=law.eps),
            reaching=q.PowerReaching(k1=law.k1, k2=law.k2, rho1=law.rho1, rho2=law.rho2, eta=law.eta, phi=law.phi,
                                     form=law.reaching))
    if n == "NTSMC":
        return q.Composite(surface=q.TerminalSurface(beta=law.beta, p=law.p, q=law.q),
                           reaching=q.ExponentialReaching(k=law.k, eta=law.eta, phi=law.phi))
    if n == "SMC":
        return q.Composite(surface=q.LinearSurface(c=law.c), reaching=q.ExponentialReaching(k=law.k, eta=law.eta, phi=law.phi))
    if n == "STSMC":
        return q.Composite(surface=q.LinearSurface(c=law.c), reaching=q.SuperTwisting(k1=law.k1, k2=law.k2))
    raise AssertionError(n)


def named(kind, reaching=None):
    c = q.default_controller(kind)
    if reaching:
        c = c.replace(position=c.position.replace(reaching=reaching), attitude=c.attitude.replace(reaching=reaching))
    return c


CASES = [("gftsmc", None), ("gftsmc", "saturated"), ("ntsmc", None), ("smc", None), ("stsmc", None)]
ENGINES = [e["name"] for e in q.engines() if e["available"] and e["single_run"]]


@pytest.mark.parametrize("kind,reaching", CASES)
@pytest.mark.parametrize("engine", ENGINES)
def test_a_named_law_and_its_composition_fly_the_same_bit_for_bit(kind, reaching, engine):
    ctl = named(kind, reaching)
    comp = ctl.replace(position=as_composite(ctl.position), attitude=as_composite(ctl.attitude))
    assert comp.kind == "composite"
    a, b = q.simulate(SHORT, ctl, engine=engine), q.simulate(SHORT, comp, engine=engine)
    for f in ("state", "U", "s_position", "s_attitude"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)


def test_compositions_in_a_monte_carlo_match_their_named_laws_on_the_batch_engine():
    """Packed lanes (the batch engine) give the same metrics for a law and its composition."""
    ctls = {k: named(k) for k in ("gftsmc", "ntsmc", "stsmc")}
    ctls.update({f"{k}_composite": c.replace(position=as_composite(c.position), attitude=as_composite(c.attitude))
                 for k, c in list(ctls.items())})
    df = q.montecarlo(SHORT, ctls, n=6, seed=4, progress=False)
    num = [c for c in df.columns if c.startswith(("settling_time", "max_disturbance_error", "itae", "tv"))]
    assert num
    for k in ("gftsmc", "ntsmc", "stsmc"):
        a = df[df.controller == k][num].to_numpy()
        b = df[df.controller == f"{k}_composite"][num].to_numpy()
        np.testing.assert_array_equal(a, b, err_msg=k)


# --- The pieces against hand-derived values ---------------------------------------------------

E, DE = np.array([0.3, -0.02, 0.0]), np.array([-0.4, 0.5, 0.1])


def test_super_twisting_by_hand():
    g = q.STSMC(c=[2.0, 1.5, 3.0], k1=[4.0, 2.0, 1.0], k2=[3.0, 5.0, 2.0])
    w0 = np.array([0.2, -0.1, 0.0])
    v, s, w = g.evaluate(E, DE, dt=0.01, twist=w0)
    s_hand = DE + np.array([2.0, 1.5, 3.0]) * E
    v_hand = -np.array([2.0, 1.5, 3.0]) * DE - np.array([4.0, 2.0, 1.0]) * np.sqrt(np.abs(s_hand)) * np.sign(s_hand) + w0
    np.testing.assert_allclose(s, s_hand, rtol=0, atol=1e-15)
    np.testing.assert_allclose(v, v_hand, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(w, w0 - np.array([3.0, 5.0, 2.0]) * np.sign(s_hand) * 0.01, rtol=0, atol=1e-15)


def test_integral_surface_with_exponential_reaching_by_hand():
    law = q.Composite(surface=q.IntegralSurface(c=[2.0, 1.0, 0.5], ci=[1.5, 0.5, 2.0], i_max=[0.05, 1.0, 1.0]),
                      reaching=q.ExponentialReaching(k=[3.0, 1.0, 2.0], eta=[0.5, 0.2, 1.0], phi=[0.1, 0.1, 0.2]))
    assert law.pieces == ("integral", "exponential")
    z0 = np.array([0.048, -0.2, 0.3])
    v, s, z, w = law.evaluate(E, DE, dt=0.01, integral=z0)
    z_hand = np.clip(z0 + E * 0.01, -np.array([0.05, 1.0, 1.0]), [0.05, 1.0, 1.0])  # x clamps at 0.05
    assert z_hand[0] == 0.05
    c, ci = np.array([2.0, 1.0, 0.5]), np.array([1.5, 0.5, 2.0])
    s_hand = DE + c * E + ci * z_hand
    v_hand = -c * DE - ci * E - np.array([3.0, 1.0, 2.0]) * s_hand - np.array([0.5, 0.2, 1.0]) * np.clip(s_hand / [0.1, 0.1, 0.2], -1, 1)
    np.testing.assert_allclose(z, z_hand, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s, s_hand, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(v, v_hand, rtol=1e-13, atol=1e-15)
    np.testing.assert_array_equal(w, 0.0)


def test_an_equivalent_term_cancels_the_surface_drift():
    """For a unit-gain surface, ṡ = v − v_eq + d: along ë = v the surface moves only by the reaching
    term. With the integral surface and super-twisting, s(t+h) − s(t) ≈ h (v − v_eq) checked by a
    finite difference of the surface along one exact step of ë = v."""
    law = q.Composite(surface=q.IntegralSurface(c=1.7, ci=0.8, i_max=10.0), reaching=q.SuperTwisting(k1=2.0, k2=1.0))
    h = 1e-6
    e, de = np.array([0.2, -0.1, 0.05]), np.array([0.3, 0.2, -0.4])
    v, s0, z0, w = law.evaluate(e, de, dt=h)
    # v − v_eq is the reaching term alone: −k1 sig^½(s) + w_before (w_before = 0)
    reach = -2.0 * np.sqrt(np.abs(s0)) * np.sign(s0)
    e1, de1 = e + h * de + 0.5 * h * h * v, de + h * v
    _, s1, _, _ = law.evaluate(e1, de1, dt=h, integral=z0)
    np.testing.assert_allclose((s1 - s0) / h, reach, rtol=1e-4, atol=1e-6)


def test_super_twisting_reaches_the_surface_in_finite_time_under_a_lipschitz_disturbance():
    """Levant's condition (docs/theory.md#composable-laws): with |ḋ| ≤ L, k2 > L and k1² ≥ 4L(k2 + L)/(k2 − L),
    s reaches 0 in finite time and stays within O(h²)·k2 of it, with a continuous command; the
    boundary-layer law with the same disturbance keeps |s| of the order of Φ·|d|/η."""
    L = 2.0
    k2 = 1.5 * L
    k1 = math.sqrt(4 * L * (k2 + L) / (k2 - L)) * 1.05
    law = q.STSMC(c=1.0, k1=k1, k2=k2)
    h, T = 1e-4, 6.0
    e, de, w = np.array([0.5, -0.3, 0.0]), np.zeros(3), np.zeros(3)
    late = []
    for k in range(int(T / h)):
        t = k * h
        d = np.array([1.0 + math.sin(2 * t), -1.0 + math.cos(2 * t), 0.5 * math.sin(2 * t)])  # |ḋ| ≤ 2 = L
        v, s, w = law.evaluate(e, de, dt=h, twist=w)
        if t > 4.0:
            late.append(np.abs(s).max())
        acc = v + d
        e, de = e + h * de + 0.5 * h * h * acc, de + h * acc
    assert max(late) < 1e-4
    # on the surface s = ė + e = 0 the error decays like exp(−t): after ~2 s on it
    assert np.abs(e).max() < 0.2


# --- Refused compositions and bad pieces ------------------------------------------------------

def test_super_twisting_on_the_nonsingular_terminal_surface_is_refused_with_the_reason():
    with pytest.raises(ValueError, match=r"super-twisting reaching law needs a surface with ds/dt = v - v_eq \+ d"):
        q.Composite(surface=q.TerminalSurface(), reaching=q.SuperTwisting())


@pytest.mark.parametrize("make,needle", [
    (lambda: q.LinearSurface(c=-1.0), r"LinearSurface\.c must be in \(0, 1e6\]"),
    (lambda: q.IntegralSurface(ci=[0.0, -1.0, 0.0]), r"IntegralSurface\.ci\[1\] must be in \[0, 1e6\]"),
    (lambda: q.TerminalSurface(p=4.0), r"TerminalSurface\.p must be an odd integer"),
    (lambda: q.FastTerminalSurface(gamma2=1.2), r"FastTerminalSurface\.gamma2 must be in \(0, 1\)"),
    (lambda: q.PowerReaching(rho1=0.5), r"PowerReaching\.rho1 must be in \(1, 3\]"),
    (lambda: q.SuperTwisting(k2=0.0), r"SuperTwisting\.k2 must be in \(0, 1e6\]"),
    (lambda: q.STSMC(k1=float("nan")), r"STSMC\.k1 must be in \(0, 1e6\]"),
    (lambda: q.Composite(surface=q.SMC()), r"Composite\.surface must be a LinearSurface"),
    (lambda: q.Composite(reaching=q.LinearSurface()), r"Composite\.reaching must be an ExponentialReaching"),
])
def test_a_bad_piece_is_a_value_error_naming_the_piece_and_its_range(make, needle):
    with pytest.raises(ValueError, match=needle):
        make()


def test_a_controller_gives_back_the_composite_it_was_given_and_flies_it():
    ok = q.Composite(surface=q.LinearSurface(c=2.0), reaching=q.SuperTwisting())
    ctl = q.Controller(position=ok, attitude=ok)
    assert ctl.kind == "composite"
    assert ctl.position.surface == q.LinearSurface(c=2.0)
    assert ctl.position.reaching == q.SuperTwisting()
    mixed = ctl.replace(attitude=named("smc").attitude)
    r = q.simulate(SHORT, mixed)
    assert r.status == "ok"
    # the position loop really runs the composite: it is STSMC with these gains, bit for bit
    twin = mixed.replace(position=q.STSMC(c=2.0, k1=ok.reaching.k1, k2=ok.reaching.k2))
    np.testing.assert_array_equal(r.state, q.simulate(SHORT, twin).state)


def test_the_composite_repr_round_trips():
    law = q.Composite(surface=q.IntegralSurface(c=2.0, ci=0.5), reaching=q.PowerReaching(k1=3.0))
    ns = {k: getattr(q, k) for k in dir(q) if not k.startswith("_")}
    ns["array"] = np.array
    assert eval(repr(law), ns) == law
