"""quadsmc's controllers flown in RotorPy (quadsmc.rotorpy, docs/rotorpy.md): the adapter's state
conversion against the flight adapter, the model taken from RotorPy's vehicle, clear errors,
hover and the spiral with RotorPy's aerodynamics on, and agreement with quadsmc's own plant with
them off. Skipped without RotorPy unless QUADSMC_REQUIRE_ROTORPY=1 (as in CI)."""

import math
import os

import numpy as np
import pytest

if os.environ.get("QUADSMC_REQUIRE_ROTORPY") == "1":
    import rotorpy  # noqa: F401  (CI installs it: a missing RotorPy is a failure there)
else:
    pytest.importorskip("rotorpy")

from rotorpy.vehicles.hummingbird_params import quad_params as HB  # noqa: E402

import quadsmc as q  # noqa: E402
from quadsmc import rotorpy as qr  # noqa: E402

KINDS = ("gftsmc", "ntsmc", "smc", "pid")
RATE = 500.0  # Hz: RotorPy integrates every step with solve_ivp; the study itself runs at 1 kHz
# The bounds below were read on the nominal set (docs/rotorpy.md's study): the robust defaults,
# tuned around the paper's 0.65 kg vehicle, settle RotorPy's 0.5 kg Hummingbird with its drag more
# slowly (14 cm off the spiral at 2.5 s, 10 cm at 4 s, where the nominal set is within 5 cm).
PRESET = "nominal"


def test_the_model_comes_from_rotorpys_vehicle_and_bad_vehicles_are_named():
    m = qr.model_from(HB)
    assert (m.mass, m.Ixx, m.Iyy, m.Izz) == (HB["mass"], HB["Ixx"], HB["Iyy"], HB["Izz"])
    assert m.thrust_coeff == HB["k_eta"] and m.drag_coeff == HB["k_m"] and m.rotor_inertia == 0.0
    assert m.arm_length == pytest.approx(0.17, rel=1e-9)  # |rotor_pos| of the X layout
    for change, needle in (({"mass": 0.0}, r"quad_params\['mass'\] must be finite and > 0"),
                           ({"num_rotors": 6}, r"quad_params\['num_rotors'\] must be 4"),
                           ({"Ixx": float("nan")}, r"quad_params\['Ixx'\] must be finite and > 0"),
                           ({"Ixy": 1e-3}, r"quad_params\['Ixy'\] is more than 5 %")):
        with pytest.raises(ValueError, match=needle):
            qr.model_from(dict(HB, **change))
    with pytest.raises(ValueError, match="quad_params is needed"):
        qr.QuadsmcController("smc")


@pytest.mark.parametrize("kind", KINDS)
def test_the_adapter_is_the_flight_adapter_on_random_states(kind):
    """RotorPy's [i, j, k, w] quaternion and body rates in, thrust and body moments
    (U1, l U2, l U3, U4) out: exactly what the flight adapter and the C++ controller give."""
    rng = np.random.default_rng(7)
    traj = qr.ReferenceTrajectory()
    model = qr.model_from(HB)
    for _ in range(20):
        eta = rng.uniform([-0.4, -0.4, -3.0], [0.4, 0.4, 3.0])
        wxyz = q.quaternion_from_euler(*eta)
        state = {"x": rng.uniform(-1, 1, 3), "v": rng.uniform(-1, 1, 3), "q": np.array([*wxyz[1:], wxyz[0]]),
                 "w": rng.uniform(-1, 1, 3), "wind": np.zeros(3), "rotor_speeds": np.full(4, 470.0)}
        flat = traj.update(rng.uniform(0, 10))
        cmd = qr.QuadsmcController(kind, HB, RATE).update(0.0, state, flat)
        ref = {"position": flat["x"], "velocity": flat["x_dot"], "acceleration": flat["x_ddot"], "yaw": flat["yaw"],
               "yaw_rate": flat["yaw_dot"], "yaw_acceleration": 0.0}
        fc = q.FlightController(q.default_controller(kind).replace(model=model))
        U = fc.update(q.controller_state(state["x"], state["v"], wxyz, state["w"]), ref, dt=1 / RATE)["U"]
        assert cmd["cmd_thrust"] == U[0]
        np.testing.assert_array_equal(cmd["cmd_moment"], [model.arm_length * U[1], model.arm_length * U[2], U[3]])


def test_a_state_with_nan_is_a_clear_error_not_a_nan_command():
    ctl = qr.QuadsmcController("gftsmc", HB, RATE)
    state = {"x": np.array([0.0, np.nan, 0.0]), "v": np.zeros(3), "q": np.array([0, 0, 0, 1.0]), "w": np.zeros(3)}
    with pytest.raises(ValueError, match=r"quadsmc controller at t = 0.5 s: state\['x'\] is not finite"):
        ctl.update(0.5, state, qr.ReferenceTrajectory().update(0.5))
    bad_q = dict(state, x=np.zeros(3), q=np.array([0.0, 0.0, 0.0, 2.0]))
    with pytest.raises(ValueError, match="quadsmc controller at t = 0.5 s: .*quaternion"):
        ctl.update(0.5, bad_q, qr.ReferenceTrajectory().update(0.5))


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.slow
def test_every_law_hovers_in_rotorpy_with_its_aerodynamics_within_a_centimetre(kind):
    hover = q.Reference(kind="hover", center=[0.0, 0.0, 1.0], yaw=0.3)
    out = qr.run(kind, HB, aero=True, t_final=5.0, rate=RATE, reference=hover, initial_position=(0.0, 0.0, 1.0),
                 preset=PRESET)
    err = np.linalg.norm(out["state"]["x"] - out["flat"]["x"], axis=1)
    assert np.max(err) < 0.01, np.max(err)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.slow
def test_every_law_tracks_the_spiral_in_rotorpy_with_aerodynamics_and_wind(kind):
    """The paper's spiral from the origin (y starts 1 m off) with RotorPy's drag, blade flapping
    and motor lag and the paper-equivalent wind from 2 s: tracked to within 5 cm from 2.5 s on."""
    wind = qr.OnsetWind(qr.paper_wind(HB), t_on=2.0)
    out = qr.run(kind, HB, aero=True, wind=wind, t_final=4.0, rate=RATE, preset=PRESET)
    t = out["time"]
    err = np.linalg.norm(out["state"]["x"] - out["flat"]["x"], axis=1)
    assert np.all(np.isfinite(err))
    assert np.max(err[t >= 2.5]) < 0.05, np.max(err[t >= 2.5])


@pytest.mark.slow
def test_without_aerodynamics_rotorpy_flies_what_quadsmcs_plant_flies():
    """The same vehicle, rates, motor lag and rotor limits on quadsmc's rigid-body plant and in
    RotorPy without aerodynamics (docs/rotorpy.md: what remains is RotorPy's RK45 against our
    RK4 at the control rate, and its X allocation of the same wrench through lagged motors)."""
    ours = qr.own_plant("gftsmc", HB, RATE, 3.0, wind=False, preset=PRESET)
    theirs = qr.run("gftsmc", HB, aero=False, t_final=3.0, rate=RATE, preset=PRESET)
    n = min(len(ours.t), len(theirs["time"]))
    diff = np.linalg.norm(ours.state[:n, :3] - theirs["state"]["x"][:n], axis=1)
    assert np.max(diff) < 0.01, np.max(diff)


def test_the_paper_wind_speed_gives_the_paper_acceleration_through_rotorpys_drag():
    v = qr.paper_wind(HB)
    w_h = qr.hover_rotor_speed(HB)
    ax = (4 * HB["k_d"] * w_h * v[0] + HB["c_Dx"] * v[0] ** 2) / HB["mass"]
    az = (4 * HB["k_z"] * w_h * v[2] + HB["c_Dz"] * v[2] ** 2) / HB["mass"]
    assert ax == pytest.approx(1.0, rel=1e-12) and az == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(ValueError, match="no drag"):
        qr.wind_for_acceleration(dict(HB, k_d=0.0, c_Dx=0.0))
    assert math.isfinite(qr.wind_for_acceleration(dict(HB, c_Dx=0.0)))
