"""Wind as an air velocity (docs/theory.md#wind): the Dryden turbulence generator against its
specification — the intensities and length scales of MIL-F-8785C / MIL-HDBK-1797 written out, the
variance per axis, the power spectral density (Welch, computed here) against the analytic
spectrum, the autocorrelation at a fixed lag for two steps — and the discrete gust's shape."""

import math

import numpy as np
import pytest

import quadsmc as q

FT, KNOT = 0.3048, 0.514444


def scales_by_hand(h_m, w20):
    """MIL-HDBK-1797 low altitude, in feet, converted: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
    σ_w = 0.1 W20, σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4."""
    h = max(h_m, 10 * FT) / FT
    k = 0.177 + 0.000823 * h
    sw = 0.1 * w20
    su = sw / k ** 0.4
    Lu = h / k ** 1.2 * FT
    return np.array([su, su, sw]), np.array([Lu, Lu, h * FT])


@pytest.mark.parametrize("h", [1.0, 5.0, 50.0, 300.0])
@pytest.mark.parametrize("level,w20", [("light", 15 * KNOT), ("moderate", 30 * KNOT), ("severe", 45 * KNOT)])
def test_intensities_and_length_scales_are_the_standards(h, level, w20):
    d = q.dryden_scales(h, level)
    sigma, length = scales_by_hand(h, w20)
    np.testing.assert_allclose(d["sigma"], sigma, rtol=1e-12)
    np.testing.assert_allclose(d["length"], length, rtol=1e-12)
    if h < 10 * FT:  # below the standard's range: its 10 ft values
        np.testing.assert_allclose(d["length"], q.dryden_scales(10 * FT, level)["length"], rtol=1e-15)


def analytic_psd(f, sigma, L, V, axis):
    """One-sided PSD in Hz, S(f) = 2π Φ(2πf), with Φ(ω) the standard's spectrum (∫0^∞ Φ dω = σ²)."""
    w = 2 * np.pi * f
    x = (L * w / V) ** 2
    if axis == 0:
        phi = sigma ** 2 * (2 * L / (np.pi * V)) / (1 + x)
    else:
        phi = sigma ** 2 * (L / (np.pi * V)) * (1 + 3 * x) / (1 + x) ** 2
    return 2 * np.pi * phi


def welch(x, fs, nseg):
    """Welch's estimate (Hann window, half overlap, one-sided density): ∫ S df = variance."""
    win = np.hanning(nseg)
    step = nseg // 2
    segs = [x[i:i + nseg] for i in range(0, len(x) - nseg + 1, step)]
    scale = 1.0 / (fs * np.sum(win ** 2))
    p = np.mean([np.abs(np.fft.rfft((s - s.mean()) * win)) ** 2 for s in segs], axis=0) * scale
    p[1:-1] *= 2
    return np.fft.rfftfreq(nseg, 1 / fs), p, len(segs)


CASES = [(5.0, 2.0), (5.0, 10.0), (60.0, 2.0), (60.0, 10.0)]  # (altitude m, airspeed m/s)


@pytest.mark.parametrize("h,V", CASES)
@pytest.mark.slow
def test_a_long_sample_has_the_specified_variance_and_spectrum(h, V):
    """Four runs of 4,000 correlation times of the slowest axis each. The variance of each axis is
    within 8 % of σ² (the standard error of a variance estimated over n correlation times is about
    √(2/n) per run, 2.2 % here for four runs); the Welch PSD, averaged over each of four
    log-spaced bands between 4/T_seg and a fifth of the Nyquist frequency, is within 15 % of the
    analytic spectrum (per-bin error 1/√segments, averaged over the band's bins)."""
    d = q.dryden_scales(h, "moderate")
    sigma, L = d["sigma"], d["length"]
    T_slow = L.max() / V
    dt = min(0.05, 0.02 * L.min() / V)
    duration = 4000 * T_slow
    var, psd = [], []
    for seed in range(4):
        t, w = q.turbulence_sample(duration, dt, altitude=h, wind_speed_6m="moderate", airspeed=V, seed=seed)
        var.append(w.var(axis=0))
        nseg = 2 ** int(np.log2(len(t) / 64))
        f, p, nsegs = zip(*[welch(w[:, a], 1 / dt, nseg) for a in range(3)])
        psd.append(np.array(p))
    np.testing.assert_allclose(np.mean(var, axis=0) / sigma ** 2, 1.0, atol=0.08)
    f, P = f[0], np.mean(psd, axis=0)
    lo, hi = 4 / (nseg * dt), 0.2 * (0.5 / dt)
    edges = np.geomspace(lo, hi, 5)
    for a in range(3):
        for b0, b1 in zip(edges[:-1], edges[1:]):
            band = (f >= b0) & (f < b1)
            ratio = P[a][band].mean() / analytic_psd(f[band], sigma[a], L[a], V, a).mean()
            assert abs(ratio - 1) < 0.15, (a, b0, b1, ratio)


def autocorrelation(x, lag):
    x = x - x.mean()
    return float(np.dot(x[:-lag], x[lag:]) / np.dot(x, x))


def test_halving_the_step_leaves_the_statistics_unchanged():
    """Exact discretisation: the variance and the autocorrelation at a fixed lag (half the
    longitudinal correlation time, where the standard's u has exp(-1/2)) are the same for dt and
    dt/2, and the longitudinal one is the analytic value."""
    h, V = 5.0, 5.0
    L = q.dryden_scales(h, "light")["length"]
    tau = 0.5 * L[0] / V
    stats = []
    for dt in (0.04, 0.02):
        runs = [q.turbulence_sample(3000 * L[0] / V, dt, altitude=h, airspeed=V, seed=s)[1] for s in range(3)]
        lag = int(round(tau / dt))
        rho = np.mean([[autocorrelation(w[:, a], lag) for a in range(3)] for w in runs], axis=0)
        var = np.mean([w.var(axis=0) for w in runs], axis=0)
        stats.append((rho, var))
    (r1, v1), (r2, v2) = stats
    np.testing.assert_allclose(r1, r2, atol=0.03)
    np.testing.assert_allclose(v1 / v2, 1.0, atol=0.06)
    assert r1[0] == pytest.approx(math.exp(-0.5), abs=0.03) and r2[0] == pytest.approx(math.exp(-0.5), abs=0.03)


def test_a_sample_is_a_pure_function_of_its_seed_and_starts_stationary():
    a = q.turbulence_sample(5.0, 0.01, seed=7)[1]
    b = q.turbulence_sample(5.0, 0.01, seed=7)[1]
    c = q.turbulence_sample(5.0, 0.01, seed=8)[1]
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # the first sample of many seeds has the stationary variance (no start-up transient)
    sigma = q.dryden_scales(5.0, "light")["sigma"]
    w0 = np.array([q.turbulence_sample(0.01, 0.01, seed=s)[1][0] for s in range(3000)])
    np.testing.assert_allclose(w0.var(axis=0) / sigma ** 2, 1.0, atol=0.1)


def test_the_discrete_gust_is_the_standards_one_minus_cosine():
    A, d_m, t0, V = np.array([4.0, -2.0, 1.0]), 12.0, 2.0, 6.0
    t = np.array([0.0, 1.999, 2.0, 2.0 + 0.5 * d_m / V, 2.0 + d_m / V, 10.0])
    w = q.gust_sample(t, A, length=d_m, start=t0, speed=V)
    np.testing.assert_array_equal(w[:3], 0.0)
    np.testing.assert_allclose(w[3], A / 2, rtol=1e-14)
    np.testing.assert_allclose(w[4], A, rtol=1e-14)
    np.testing.assert_array_equal(w[5], A)
    x = np.linspace(0, d_m, 7)
    np.testing.assert_allclose(q.gust_sample(t0 + x / V, A, d_m, t0, V), np.outer((1 - np.cos(np.pi * x / d_m)) / 2, A),
                               rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("call,needle", [
    (lambda: q.dryden_scales(0.0), r"turbulence\.altitude must be in \(0, 304\.8\] m"),
    (lambda: q.dryden_scales(400.0), r"turbulence\.altitude must be in \(0, 304\.8\] m"),
    (lambda: q.dryden_scales(5.0, -1.0), r"turbulence\.wind_speed_6m must be in \[0, 100\] m/s"),
    (lambda: q.dryden_scales(5.0, "gale"), r"wind_speed_6m must be a number \(m/s\) or 'light', 'moderate', 'severe'"),
    (lambda: q.turbulence_sample(1.0, 0.01, airspeed_floor=0.0), r"turbulence\.airspeed_floor must be in \[0\.1, 100\]"),
    (lambda: q.gust_sample([0.0], [1, 0, 0], length=0.0), r"gust\.length must be in \(0, 1e4\] m"),
    (lambda: q.gust_sample([0.0], [1, 0, 0], speed=-1.0), r"gust\.speed must be in \(0, 100\] m/s"),
])
def test_bad_wind_parameters_are_value_errors_naming_the_key(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()
