"""The reference trajectories of docs/theory.md#references: each one's velocity and acceleration are the
derivatives of its position (and the yaw rate and acceleration of its yaw), checked by central
differences at many times — an independent check of every formula a controller feeds forward."""

import numpy as np
import pytest

import quadsmc as q

KINDS = {
    "spiral": q.Reference(kind="spiral", amplitude=1.3, angular_rate=0.8, climb_rate=0.4, center=[0.2, -0.1, 0.3]),
    "circle": q.Reference(kind="circle", amplitude=0.7, angular_rate=1.7, center=[0.0, 0.5, 1.0]),
    "lemniscate": q.Reference(kind="lemniscate", amplitude=1.1, angular_rate=1.3),
    "hover": q.Reference(kind="hover", center=[0.3, 0.2, 1.0], yaw=0.4),
    "sampled": q.Reference(kind="sampled", times=np.linspace(0, 10, 41),
                           positions=np.column_stack([np.sin(np.linspace(0, 10, 41)), np.linspace(0, 2, 41) ** 2,
                                                      np.cos(0.5 * np.linspace(0, 10, 41))])),
}


@pytest.mark.parametrize("kind", list(KINDS))
def test_velocity_and_acceleration_are_the_derivatives_of_the_position(kind):
    ref = KINDS[kind]
    h = 1e-5
    for t in np.linspace(0.3, 9.7, 37):
        r, rp, rm = ref.evaluate(t), ref.evaluate(t + h), ref.evaluate(t - h)
        np.testing.assert_allclose(r["velocity"], (rp["position"] - rm["position"]) / (2 * h), rtol=1e-6, atol=1e-7,
                                   err_msg=f"{kind} velocity at t = {t}")
        np.testing.assert_allclose(r["acceleration"], (rp["velocity"] - rm["velocity"]) / (2 * h), rtol=1e-5, atol=1e-6,
                                   err_msg=f"{kind} acceleration at t = {t}")
        assert r["yaw_rate"] == pytest.approx((rp["yaw"] - rm["yaw"]) / (2 * h), abs=1e-7)
        assert r["yaw_acceleration"] == pytest.approx((rp["yaw_rate"] - rm["yaw_rate"]) / (2 * h), abs=1e-6)
