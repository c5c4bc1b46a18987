"""Counter-based disturbance noise of docs/theory.md#disturbances: reproducible, order-free, statistically sound."""

import numpy as np

import quadsmc as q


def test_same_seed_same_samples_and_different_seed_different_samples():
    a = [q.gaussian_sample(7, 0, k) for k in range(100)]
    b = [q.gaussian_sample(7, 0, k) for k in range(100)]
    c = [q.gaussian_sample(8, 0, k) for k in range(100)]
    assert a == b
    assert a != c


def test_sample_k_does_not_depend_on_what_was_drawn_before():
    forward = [q.gaussian_sample(3, 1, k) for k in range(50)]
    backward = [q.gaussian_sample(3, 1, k) for k in reversed(range(50))][::-1]
    assert forward == backward


def test_samples_are_the_recorded_values_on_every_platform():
    """docs/theory.md#disturbances: sample k of stream j is a pure function of (seed, j, k), written in the
    library (SplitMix64-style hash, Box-Muller), so these values, recorded once, hold on every
    platform and in every channel (C++, Python, FMUs); a changed hash or transform changes them."""
    recorded = {(3, 1, 0): 0.8027052063004222, (3, 1, 1): -0.8543895720075851, (3, 1, 2): 1.7042943571635913,
                (3, 1, 10**6): -0.28767822763510786, (3, 1, 10**12): -0.21726280018887312,
                (0, 0, 0): 0.7966432461629357, (2**63, 5, 7): 0.2529767360180422}
    for (seed, stream, k), value in recorded.items():
        assert q.gaussian_sample(seed, stream, k) == value, (seed, stream, k)


def test_mean_and_standard_deviation_within_statistical_bounds():
    n = 100_000
    x = np.array([q.gaussian_sample(0, 2, k) for k in range(n)])
    # Mean: standard error 1/sqrt(n) ≈ 0.0032; 5 sigma bound.
    assert abs(x.mean()) < 5 / np.sqrt(n)
    # Standard deviation: standard error ≈ 1/sqrt(2n) ≈ 0.0022; 5 sigma bound.
    assert abs(x.std() - 1.0) < 5 / np.sqrt(2 * n)
    # Tails of a normal: P(|x| > 3) ≈ 0.0027.
    assert 0.0020 < np.mean(np.abs(x) > 3) < 0.0035
    # Streams are uncorrelated.
    y = np.array([q.gaussian_sample(0, 3, k) for k in range(n)])
    assert abs(np.corrcoef(x, y)[0, 1]) < 5 / np.sqrt(n)


def test_disturbance_is_steady_part_plus_held_noise_after_onset():
    d = q.Disturbance(t_on=5.0, steady_position=[1.0, 2.0, 3.0], sigma_position=0.2, sample_time=0.01, seed=11)
    np.testing.assert_array_equal(d.evaluate(4.9999), np.zeros(6))
    for t, k in [(5.0, 0), (5.004, 0), (5.0099, 0), (5.01, 1), (7.3456, 234)]:
        expected = [c + 0.2 * q.gaussian_sample(11, j, k) for j, c in enumerate([1.0, 2.0, 3.0])]
        np.testing.assert_allclose(d.evaluate(t)[:3], expected, rtol=1e-15)
        np.testing.assert_array_equal(d.evaluate(t)[3:], 0.0)
    off = d.replace(t_off=6.0)
    np.testing.assert_array_equal(off.evaluate(6.0), np.zeros(6))


def test_noise_has_the_configured_standard_deviation_in_the_simulation_input():
    d = q.Disturbance(t_on=0.0, steady_position=0.0, sigma_position=0.2, sample_time=0.01, seed=0)
    samples = np.array([d.evaluate(0.01 * k + 0.005)[0] for k in range(20000)])
    assert abs(samples.std() - 0.2) < 5 * 0.2 / np.sqrt(2 * 20000)
