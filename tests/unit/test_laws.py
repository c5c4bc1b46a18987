"""Each channel law against the formula of docs/theory.md#laws written out here, at chosen points."""

import numpy as np
import pytest

import quadsmc as q


def sig(x, g):
    return np.abs(x) ** g * np.sign(x)


def sat(x):
    return np.clip(x, -1.0, 1.0)


GF = dict(alpha=[2.0, 1.5, 3.0], beta=[1.0, 2.0, 0.5], gamma1=1.4, gamma2=[0.6, 0.5, 0.7], k1=[2.0, 3.0, 1.0],
          k2=[1.5, 2.5, 4.0], rho1=1.4, rho2=0.6, eta=[0.5, 1.0, 0.2], phi=0.1, eps=0.01)


def gftsmc_by_hand(e, de, g, reaching="paper"):
    """docs/theory.md#gftsmc, axis by axis, with psi_eps written from its definition; `reaching`
    picks the reaching law: the paper's (only the switching term saturated) or every term saturated."""
    v, s = np.zeros(3), np.zeros(3)
    for i in range(3):
        a, b, g1, g2 = g["alpha"][i], g["beta"][i], g["gamma1"], g["gamma2"][i]
        k1, k2, r1, r2, eta = g["k1"][i], g["k2"][i], g["rho1"], g["rho2"], g["eta"][i]
        phi, eps = g["phi"], g["eps"]
        if abs(e[i]) > eps:
            psi, dpsi = sig(e[i], g2), g2 * abs(e[i]) ** (g2 - 1)
        else:
            l1, l2 = (2 - g2) * eps ** (g2 - 1), (g2 - 1) * eps ** (g2 - 2)
            psi, dpsi = l1 * e[i] + l2 * e[i] * abs(e[i]), l1 + 2 * l2 * abs(e[i])
        s[i] = de[i] + a * sig(e[i], g1) + b * psi
        if reaching == "paper":
            reach = k1 * sig(s[i], r1) + k2 * sig(s[i], r2) + eta * sat(s[i] / phi)
        else:
            reach = (k1 * abs(s[i]) ** r1 + k2 * abs(s[i]) ** r2 + eta) * sat(s[i] / phi)
        v[i] = -a * g1 * abs(e[i]) ** (g1 - 1) * de[i] - b * dpsi * de[i] - reach
    return v, s


# outside the layer (|s| > phi), inside it, and inside |e| <= eps on some axes
POINTS = [
    ([0.5, -0.8, 1.2], [0.3, 0.2, -0.4]),
    ([0.02, -0.03, 0.015], [-0.01, 0.02, 0.005]),
    ([0.005, -0.009, 0.0], [0.001, -0.002, 0.003]),
    ([-0.004, 0.3, -0.0099], [0.2, -0.5, 0.0]),
]


@pytest.mark.parametrize("reaching", ["paper", "saturated"])
@pytest.mark.parametrize("e,de", POINTS)
def test_gftsmc_matches_spec_formula(e, de, reaching):
    law = q.GFTSMC(**GF, reaching=reaching)
    v, s = law.evaluate(e, de)
    v_ref, s_ref = gftsmc_by_hand(np.array(e), np.array(de), GF, reaching)
    np.testing.assert_allclose(s, s_ref, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(v, v_ref, rtol=1e-12, atol=1e-14)


def test_paper_reaching_law_is_the_default_and_the_forms_differ_only_inside_the_layer():
    assert q.GFTSMC().reaching == "paper" and q.default_controller("gftsmc").position.reaching == "paper"
    paper, saturated = q.GFTSMC(**GF), q.GFTSMC(**GF, reaching="saturated")
    e, de = [0.5, -0.8, 1.2], [0.3, 0.2, -0.4]  # |s| > phi on every axis: sat = sign, the forms agree
    np.testing.assert_allclose(paper.evaluate(e, de)[0], saturated.evaluate(e, de)[0], rtol=1e-14)
    # Inside the layer the paper form keeps k2 |s|^rho2 whole; the saturated one scales it by |s|/phi.
    law = dict(alpha=1e-6, beta=1e-6, k1=1e-6, k2=1.0, rho2=0.5, eta=0.0, phi=0.1)
    s = 0.01  # de = s, e = 0 makes s = de
    v_paper = q.GFTSMC(**law).evaluate([0, 0, 0], [s, s, s])[0][0]
    v_sat = q.GFTSMC(**law, reaching="saturated").evaluate([0, 0, 0], [s, s, s])[0][0]
    cancel = 1e-6 * (2 - 0.6) * 0.01 ** (0.6 - 1) * s  # beta psi_eps'(0) de, default gamma2 and eps
    assert v_paper == pytest.approx(-cancel - (1e-6 * s**1.4 + s**0.5), rel=1e-12)
    assert v_sat == pytest.approx(-cancel - (1e-6 * s**1.4 + s**0.5) * s / 0.1, rel=1e-12)
    with pytest.raises(ValueError, match="GFTSMC.reaching must be one of 'paper', 'saturated'"):
        q.GFTSMC(reaching="sign")


def test_paper_reaching_law_tends_to_smc_as_the_exponents_tend_to_one():
    """With gamma1, rho1 -> 1+ and gamma2, rho2 -> 1-, beta -> 0, the paper form becomes SMC with
    c = alpha and k = k1 + k2 (docs/theory.md#gftsmc); the saturated form does not."""
    e, de = np.array([0.05, -0.02, 0.3]), np.array([0.01, 0.07, -0.2])  # |s| = 0.11, 0.03, 0.4: y inside the layer
    g = q.GFTSMC(alpha=2.0, beta=1e-9, gamma1=1 + 1e-9, gamma2=1 - 1e-9, k1=1.5, k2=2.5, rho1=1 + 1e-9,
                 rho2=1 - 1e-9, eta=0.7, phi=0.1, eps=1e-6)
    smc = q.SMC(c=2.0, k=4.0, eta=0.7, phi=0.1)
    v_g, s_g = g.evaluate(e, de)
    v_s, s_s = smc.evaluate(e, de)
    np.testing.assert_allclose(s_g, s_s, rtol=1e-7)
    np.testing.assert_allclose(v_g, v_s, rtol=1e-7)
    v_sat, _ = g.replace(reaching="saturated").evaluate(e, de)
    assert np.max(np.abs(v_sat - v_s)) > 1e-3


@pytest.mark.parametrize("make", [
    lambda x: q.GFTSMC(alpha=x["gain"], beta=x["gain"], k1=x["gain"], k2=x["gain"], eta=x["gain"], gamma1=x["high"],
                       rho1=x["high"], gamma2=x["low"], rho2=x["low"], phi=x["width"], eps=x["width"], reaching=x["reach"]),
    lambda x: q.NTSMC(beta=x["width"], p=x["p"], q=x["q"], k=x["gain"], eta=x["gain"], phi=x["width"]),
    lambda x: q.SMC(c=x["gain"], k=x["gain"], eta=x["gain"], phi=x["width"]),
])
def test_finite_inputs_within_the_stated_range_give_finite_outputs_at_the_parameter_bounds(make):
    """docs/theory.md#parameter-ranges: gains <= 1e6, high exponents <= 3, widths >= 1e-6 and |e|, |de| <= 1e6."""
    corners = []
    for gain in (1e-9, 1e6):
        for width in (1e-6, 1e6):
            for high, low in ((1 + 1e-9, 1e-3), (3.0, 1 - 1e-9)):
                for reach in ("paper", "saturated"):
                    corners.append(dict(gain=gain, width=width, high=high, low=low, reach=reach, p=999, q=501))
    for x in corners:
        law = make(x)
        for mag in (0.0, 1e-300, 1e-6, 1.0, 1e6):
            for sign_e, sign_de in ((1, 1), (1, -1), (-1, 1)):
                v, s = law.evaluate(np.full(3, sign_e * mag), np.full(3, sign_de * mag))
                assert np.all(np.isfinite(v)) and np.all(np.isfinite(s)), (x, mag)


def test_parameters_outside_the_finite_range_are_refused_with_the_range():
    for make, msg in [(lambda: q.GFTSMC(beta=1e300), r"GFTSMC.beta must be in \(0, 1e6\]"),
                      (lambda: q.GFTSMC(rho1=1e300), r"GFTSMC.rho1 must be in \(1, 3\]"),
                      (lambda: q.GFTSMC(eps=1e-9), r"GFTSMC.eps must be in \[1e-6, 1e6\]"),
                      (lambda: q.SMC(phi=0.0), r"SMC.phi must be in \[1e-6, 1e6\]"),
                      (lambda: q.NTSMC(beta=1e-7), r"NTSMC.beta must be in \[1e-6, 1e6\]"),
                      (lambda: q.NTSMC(p=1001, q=3), r"NTSMC.p must be an odd integer in \[1, 999\]"),
                      (lambda: q.PID(kp=2e6), r"PID.kp must be in \[0, 1e6\]")]:
        with pytest.raises(ValueError, match=msg):
            make()


def test_gftsmc_points_cover_both_sides_of_the_boundary_layer():
    law = q.GFTSMC(**GF)
    inside = outside = 0
    for e, de in POINTS:
        _, s = law.evaluate(e, de)
        inside += np.sum(np.abs(s) < 0.1)
        outside += np.sum(np.abs(s) > 0.1)
    assert inside >= 3 and outside >= 3


def test_gftsmc_hand_value_at_one_point():
    # One axis fully by hand: alpha = beta = 1, gamma1 = 1.5, gamma2 = 0.5, e = 0.25, de = 0
    law = q.GFTSMC(alpha=1, beta=1, gamma1=1.5, gamma2=0.5, k1=1, k2=1, rho1=2.0, rho2=0.5, eta=0, phi=10, eps=0.01)
    v, s = law.evaluate([0.25, 0, 0], [0, 0, 0])
    assert s[0] == pytest.approx(0.625, rel=1e-15)  # 0.25^1.5 + 0.25^0.5 = 0.125 + 0.5
    # paper reaching law: the power terms act whole, only eta sat(s/phi) (here 0) is smoothed
    assert v[0] == pytest.approx(-(0.625**2 + 0.625**0.5), rel=1e-14)
    assert s[1] == 0.0 and v[1] == 0.0
    v, _ = law.replace(reaching="saturated").evaluate([0.25, 0, 0], [0, 0, 0])
    assert v[0] == pytest.approx(-(0.625**2 + 0.625**0.5) * 0.0625, rel=1e-14)  # times sat(0.625 / 10)


def test_psi_eps_is_continuous_with_continuous_slope_at_eps():
    eps, g2 = 0.01, 0.6
    law = q.GFTSMC(alpha=1e-9, beta=1.0, gamma1=1.4, gamma2=g2, eps=eps)
    # With de = 0 and alpha negligible, s = beta psi_eps(e).
    psi = lambda e: law.evaluate([e, -e, 0.0], [0.0, 0.0, 0.0])[1][:2]
    h = 1e-7
    below, above = psi(eps - h), psi(eps + h)
    np.testing.assert_allclose(below, above, atol=3 * h * g2 * eps ** (g2 - 1))
    slope_below = (psi(eps - h) - psi(eps - 2 * h)) / h
    slope_above = (psi(eps + 2 * h) - psi(eps + h)) / h
    np.testing.assert_allclose(slope_below, slope_above, rtol=1e-3)
    assert slope_above[0] == pytest.approx(g2 * eps ** (g2 - 1), rel=1e-3)
    # Bounded slope at the origin: l1 = (2 - gamma2) eps^(gamma2 - 1).
    slope0 = (psi(h) - psi(-h)) / (2 * h)
    assert slope0[0] == pytest.approx((2 - g2) * eps ** (g2 - 1), rel=1e-5)  # + l2 h, l2 h / l1 ≈ 3e-6


NT = dict(beta=[1.0, 2.0, 0.5], p=5, q=3, k=[4.0, 2.0, 1.0], eta=[1.0, 0.5, 2.0], phi=0.1)


@pytest.mark.parametrize("e,de", POINTS)
def test_ntsmc_matches_spec_formula(e, de):
    e, de = np.array(e), np.array(de)
    v, s = q.NTSMC(**NT).evaluate(e, de)
    b, k, eta = np.array(NT["beta"]), np.array(NT["k"]), np.array(NT["eta"])
    r = 5 / 3
    s_ref = e + sig(de, r) / b
    v_ref = -b * (3 / 5) * sig(de, 2 - r) - k * s_ref - eta * sat(s_ref / 0.1)
    np.testing.assert_allclose(s, s_ref, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(v, v_ref, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("e,de", POINTS)
def test_smc_matches_spec_formula(e, de):
    e, de = np.array(e), np.array(de)
    c, k, eta, phi = np.array([2.0, 1.0, 3.0]), np.array([4.0, 5.0, 0.0]), np.array([1.0, 0.0, 2.0]), 0.05
    v, s = q.SMC(c=c, k=k, eta=eta, phi=phi).evaluate(e, de)
    s_ref = de + c * e
    np.testing.assert_allclose(s, s_ref, rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(v, -c * de - k * s_ref - eta * sat(s_ref / phi), rtol=1e-13, atol=1e-15)


def test_pid_integrates_clamps_and_differentiates_on_the_rate():
    pid = q.PID(kp=[2.0, 1.0, 3.0], ki=[0.5, 1.0, 2.0], kd=[1.0, 0.5, 0.0], i_max=[1.0, 0.05, 10.0])
    e, de, dt = np.array([0.4, 0.2, -1.0]), np.array([0.1, -0.3, 2.0]), 0.5
    v, integral = pid.evaluate(e, de, dt=dt, integral=[0.1, 0.0, -0.2])
    expected_I = np.clip(np.array([0.1, 0.0, -0.2]) + e * dt, -np.array([1.0, 0.05, 10.0]), [1.0, 0.05, 10.0])
    np.testing.assert_allclose(integral, expected_I, rtol=1e-15)
    assert integral[1] == 0.05  # clamped
    np.testing.assert_allclose(v, -np.array([2.0, 1.0, 3.0]) * e - np.array([0.5, 1.0, 2.0]) * expected_I
                               - np.array([1.0, 0.5, 0.0]) * de, rtol=1e-14)


def test_pid_integrator_clamps_at_both_bounds_and_keeps_values_on_them():
    pid = q.PID(kp=1.0, ki=2.0, kd=0.5, i_max=[1.0, 0.5, 0.25])
    # pushed below -i_max, pushed above +i_max, and landing exactly on -i_max (all exact in binary)
    e, de, dt = np.array([-1.0, 1.0, -0.5]), np.zeros(3), 0.5
    v, integral = pid.evaluate(e, de, dt=dt, integral=[-0.75, 0.25, 0.0])
    np.testing.assert_array_equal(integral, [-1.0, 0.5, -0.25])
    np.testing.assert_array_equal(v, -1.0 * e - 2.0 * np.array([-1.0, 0.5, -0.25]))
    v, integral = pid.evaluate([-4.0, 4.0, 0.0], de, dt=1.0, integral=[0.0, 0.0, 0.25])
    np.testing.assert_array_equal(integral, [-1.0, 0.5, 0.25])


def test_scalar_gain_broadcasts_to_all_axes():
    a = q.SMC(c=2.0, k=3.0)
    b = q.SMC(c=[2.0, 2.0, 2.0], k=[3.0, 3.0, 3.0])
    assert a == b
    np.testing.assert_array_equal(a.c, [2.0, 2.0, 2.0])


def test_reaching_law_decreases_s_squared_on_a_double_integrator():
    """Lyapunov: with e'' = v and no disturbance, V = s^2/2 is non-increasing along the
    closed loop of each sliding-mode law (here integrated finely by hand in the test), down to
    the quasi-sliding band of the discretised law: the paper form's k2 sig^rho2(s) has an
    unbounded slope at s = 0, so a fixed step of 1e-4 s lets |s| wander below 1e-4 (0.1 % of Φ)."""
    for law in (q.GFTSMC(**GF), q.SMC(c=2.0, k=3.0, eta=1.0, phi=0.1)):
        e, de = np.array([0.8, -0.5, 0.02]), np.array([0.0, 0.4, -0.1])
        dt = 1e-4
        _, s = law.evaluate(e, de)
        prev = np.abs(s)
        for _ in range(30000):  # 3 s
            v, _ = law.evaluate(e, de)
            de = de + v * dt  # semi-implicit Euler on e'' = v
            e = e + de * dt
            _, s = law.evaluate(e, de)
            assert np.all((np.abs(s) <= prev + 1e-9) | (prev < 1e-4))
            prev = np.abs(s)
        assert np.all(np.abs(s) < 0.01)


def test_optimised_powers_agree_with_the_plain_formula_to_1e12():
    """The C++ laws take powers as exp(γ log x) for speed; over a wide random sample of
    errors, rates and exponents they stay within 1e-12 relative of the formula with `**`."""
    rng = np.random.default_rng(7)
    worst_s = worst_v = 0.0
    for _ in range(300):
        g = dict(alpha=rng.uniform(0.1, 20, 3), beta=rng.uniform(0.1, 20, 3), gamma1=rng.uniform(1.01, 3.0, 3),
                 gamma2=rng.uniform(0.05, 0.95, 3), k1=rng.uniform(0.1, 50, 3), k2=rng.uniform(0.1, 50, 3),
                 rho1=rng.uniform(1.01, 3.0, 3), rho2=rng.uniform(0.05, 0.95, 3), eta=rng.uniform(0, 5, 3),
                 phi=rng.uniform(0.01, 1, 3), eps=rng.uniform(1e-4, 0.1, 3))
        reaching = ("paper", "saturated")[_ % 2]
        law = q.GFTSMC(**{k: list(v) for k, v in g.items()}, reaching=reaching)
        e = rng.choice([-1, 1], 3) * 10 ** rng.uniform(-8, 1, 3)
        de = rng.choice([-1, 1], 3) * 10 ** rng.uniform(-8, 1, 3)
        v, s = law.evaluate(e, de)
        scalar_keys = ("gamma1", "rho1", "rho2", "phi", "eps")  # gftsmc_by_hand takes these as scalars
        v_ref, s_ref = np.zeros(3), np.zeros(3)
        for i in range(3):
            one = {k: (val[i] if k in scalar_keys else [val[i]] * 3) for k, val in g.items()}
            vr, sr = gftsmc_by_hand(np.full(3, e[i]), np.full(3, de[i]), one, reaching)
            v_ref[i], s_ref[i] = vr[0], sr[0]
        worst_s = max(worst_s, np.max(np.abs(s - s_ref) / np.maximum(np.abs(s_ref), 1e-300)))
        worst_v = max(worst_v, np.max(np.abs(v - v_ref) / np.maximum(np.abs(v_ref), 1e-300)))
    assert worst_s < 1e-12 and worst_v < 1e-12, (worst_s, worst_v)
    rng = np.random.default_rng(8)
    for _ in range(300):
        p = rng.choice([5, 7, 9])
        qq = {5: 3, 7: 5, 9: 5}[p]
        law = q.NTSMC(beta=rng.uniform(0.1, 20), p=p, q=qq, k=rng.uniform(0, 20), eta=rng.uniform(0, 5), phi=0.1)
        e, de = rng.normal(0, 1, 3), rng.choice([-1, 1], 3) * 10 ** rng.uniform(-8, 1, 3)
        v, s = law.evaluate(e, de)
        b, r = law.beta[0], p / qq
        s_ref = e + sig(de, r) / b
        v_ref = -b * (qq / p) * sig(de, 2 - r) - law.k[0] * s_ref - law.eta[0] * sat(s_ref / 0.1)
        np.testing.assert_allclose(s, s_ref, rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(v, v_ref, rtol=1e-12, atol=1e-13 * np.max(np.abs(v_ref)))


# Each law's parameters are described once in C++ (parameters.hpp); the checks below hold the
# description to what the laws do: every described parameter is a field, validation refuses a value
# just outside its described range and names it, and a named law's description is its pieces'.
LAW_CLASSES = [q.GFTSMC, q.NTSMC, q.SMC, q.PID, q.STSMC, q.LinearSurface, q.IntegralSurface, q.TerminalSurface,
               q.FastTerminalSurface, q.ExponentialReaching, q.PowerReaching, q.SuperTwisting]
OUTSIDE = {"in (0, 1e6]": (0.0, 2e6), "in [0, 1e6]": (-1e-9, 2e6), "in [1e-6, 1e6]": (5e-7, 2e6),
           "in (1, 3]": (1.0, 3.5), "in (0, 1)": (0.0, 1.0), "an odd integer in [1, 999]": (4.0, 1001.0)}


@pytest.mark.parametrize("cls", LAW_CLASSES, ids=lambda c: c.__name__)
def test_the_description_of_each_law_is_what_validation_and_the_fields_use(cls):
    described = cls.parameters()
    assert described and all(p["range"] in OUTSIDE for p in described)
    fields = cls().to_dict()
    assert [p["name"] for p in described] == [n for n in fields if n not in ("reaching", "form")]
    for p in described:
        for bad in OUTSIDE[p["range"]]:
            value = [bad, 1.0, 1.0] if p["name"] not in ("p", "q") else [bad, 3.0, 3.0]
            with pytest.raises(ValueError) as info:
                cls(**{p["name"]: value})
            msg = str(info.value)
            assert f"{cls.__name__}.{p['name']}[0] must be {p['range']}" in msg, msg
        assert p["doc"] and p["doc"] in cls.__doc__  # the docstring lists the described doc


@pytest.mark.parametrize("law,surface,reaching", [(q.GFTSMC, q.FastTerminalSurface, q.PowerReaching),
                                                   (q.NTSMC, q.TerminalSurface, q.ExponentialReaching),
                                                   (q.SMC, q.LinearSurface, q.ExponentialReaching),
                                                   (q.STSMC, q.LinearSurface, q.SuperTwisting)])
def test_a_named_laws_description_is_its_pieces(law, surface, reaching):
    pieces = surface.parameters() + reaching.parameters()
    assert sorted(law.parameters(), key=lambda p: p["name"]) == sorted(pieces, key=lambda p: p["name"])
