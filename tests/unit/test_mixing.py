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
