"""Air drag on the air-relative velocity (docs/theory.md#air-drag) and the wind field acting through it
(theory.md#wind): analytic terminal velocities of a free vehicle, zero drag reproducing the plant bit for bit,
the wind in the closed loop on every engine, in scenario files, and bad input named."""

import math

import numpy as np
import pytest

import quadsmc as q
from quadsmc import scenario_file as sf

DRAG = q.QuadParams(air_drag_linear=0.1, air_drag_quadratic=0.02)


@pytest.mark.parametrize("model", ["paper", "rigid_body"])
def test_a_falling_vehicle_reaches_the_analytic_terminal_velocity(model):
    """No thrust, still air: m g = c1 v + c2 v², v_t = (−c1 + √(c1² + 4 c2 m g)) / (2 c2)."""
    p, x = DRAG, np.zeros(12)
    for _ in range(60000):
        x = q.plant_step(x, [0, 0, 0, 0], 0.0, np.zeros(6), p, model, 1e-3)
    c1, c2, m, g = p.air_drag_linear, p.air_drag_quadratic, p.mass, p.gravity
    vt = (-c1 + math.sqrt(c1 ** 2 + 4 * c2 * m * g)) / (2 * c2)
    assert x[8] == pytest.approx(-vt, rel=1e-10)


@pytest.mark.parametrize("model", ["paper", "rigid_body"])
def test_a_hovering_free_vehicle_is_carried_to_the_wind_velocity(model):
    """Thrust balancing gravity, level, in a constant wind w: the relative velocity r = v − w keeps
    its direction and its size obeys m ṙ = −(c1 + c2 r) r, so
    r(t) = c1 r0 e^(−c1 t/m) / (c1 + c2 r0 (1 − e^(−c1 t/m)))."""
    p, x, w = DRAG, np.zeros(12), np.array([3.0, -2.0, 0.5])
    for _ in range(20000):
        x = q.plant_step(x, [p.mass * p.gravity, 0, 0, 0], 0.0, np.zeros(6), p, model, 1e-3, air=w)
    c1, c2, m, t = p.air_drag_linear, p.air_drag_quadratic, p.mass, 20.0
    r0, e = np.linalg.norm(w), math.exp(-c1 * t / m)
    r = c1 * r0 * e / (c1 + c2 * r0 * (1 - e))
    np.testing.assert_allclose(x[6:9], w - r * w / r0, rtol=1e-9)
    np.testing.assert_allclose(x[3:6], 0.0, atol=1e-12)  # drag acts at the centre of mass: no torque


def test_zero_drag_reproduces_the_plant_bit_for_bit_whatever_the_wind():
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, U, d = rng.normal(size=12), rng.normal(size=4) + [6.4, 0, 0, 0], rng.normal(size=6)
        air = rng.normal(size=3) * 5
        for model in ("paper", "rigid_body"):
            a = q.plant_derivative(x, U, 3.0, d, q.QuadParams(), model)
            b = q.plant_derivative(x, U, 3.0, d, q.QuadParams(), model, air=air)
            np.testing.assert_array_equal(a, b)
    sc = q.Scenario.paper().replace(duration=6.0)
    windy = sc.replace(wind=q.Wind(steady=[2.0, 1.0, 0.0], turbulence="moderate", gust=True))
    for engine in ("scalar", "auto"):
        a = q.simulate(sc, q.default_controller("smc"), engine=engine)
        b = q.simulate(windy, q.default_controller("smc"), engine=engine)
        np.testing.assert_array_equal(a.state, b.state)


def drag_scenario(**wind):
    return q.Scenario.paper().replace(duration=8.0, vehicle=q.QuadParams(air_drag_linear=0.25, air_drag_quadratic=0.02),
                                      wind=q.Wind(**wind))


def test_the_wind_acts_in_the_closed_loop_on_every_engine_to_the_problems_own_conditioning():
    """Light turbulence and a steady wind on a vehicle with drag the controller does not know. The
    batch engines agree with the scalar one as closely as the scalar engine agrees with itself when
    the mass moves by 1e-14 relative (times ten): the turbulent loop amplifies last-bit differences,
    and that — not a formula — is what separates the engines."""
    sc = drag_scenario(steady=[1.5, -1.0, 0.0], turbulence="light", seed=4)
    ctl = q.default_controller("gftsmc").replace(model=q.Scenario.paper().vehicle)
    ref = q.simulate(sc, ctl, engine="scalar")
    nudged = q.simulate(sc.replace(vehicle=sc.vehicle.replace(mass=sc.vehicle.mass * (1 + 1e-14))), ctl, engine="scalar")
    still = q.simulate(sc.replace(wind=q.Wind()), ctl, engine="scalar")
    assert ref.status == "ok"
    assert np.abs(ref.state[:, :3] - still.state[:, :3]).max() > 1e-3  # the wind moves the vehicle
    scale = max(np.abs(ref.state - nudged.state).max(), 1e-12)
    for e in q.engines():
        if e["available"] and e["single_run"] and e["name"] != "scalar":
            other = q.simulate(sc, ctl, engine=e["name"])
            assert np.abs(other.state - ref.state).max() <= 10 * scale, e["name"]


def test_a_wind_run_is_a_pure_function_of_its_seed():
    ctl = q.default_controller("smc")
    a = q.simulate(drag_scenario(turbulence="moderate", seed=2), ctl)
    b = q.simulate(drag_scenario(turbulence="moderate", seed=2), ctl)
    c = q.simulate(drag_scenario(turbulence="moderate", seed=3), ctl)
    np.testing.assert_array_equal(a.state, b.state)
    assert not np.array_equal(a.state, c.state)


def test_the_wind_velocity_is_the_steady_part_plus_turbulence_plus_gust():
    w = q.Wind(steady=[1.0, 2.0, 0.0], gust=True, gust_amplitude=[0.0, 0.0, 2.0], gust_length=10.0, gust_start=1.0,
               gust_speed=5.0)
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    v = w.velocity(t)
    np.testing.assert_allclose(v[:, :2], [[1.0, 2.0]] * 5)
    np.testing.assert_allclose(v[:, 2], q.gust_sample(t, [0, 0, 2.0], 10.0, 1.0, 5.0)[:, 2])
    turb = w.replace(turbulence="severe", gust=False)
    assert np.std(turb.velocity(np.arange(0, 200, 0.05), speed=5.0)[:, 0]) > 1.0


def test_the_wind_and_the_drag_round_trip_through_a_scenario_file():
    sc = drag_scenario(steady=[2.0, 0.0, 0.0], turbulence=9.0, altitude=20.0, seed=11, gust=True, gust_amplitude=[0, 3, 0])
    study = sf.Study(sc, {"smc": q.default_controller("smc")})
    text = sf.dumps(study)
    assert "[wind]" in text and "air_drag_linear" in text
    assert sf.loads(text).scenario == sc
    with pytest.raises(ValueError, match=r"\[wind\].*turbulence must be 'none', 'light', 'moderate', 'severe'"):
        sf.loads(text.replace("turbulence = 9.0", 'turbulence = "gale"'))


@pytest.mark.parametrize("make,needle", [
    (lambda: q.QuadParams(air_drag_linear=-0.1), r"QuadParams\.air_drag_linear must be in \[0, 100\]"),
    (lambda: q.QuadParams(air_drag_quadratic=float("nan")), r"QuadParams\.air_drag_quadratic must be in \[0, 100\]"),
    (lambda: q.Wind(altitude=0.0, turbulence="light"), r"wind\.turbulence\.altitude must be in \(0, 304\.8\] m"),
    (lambda: q.Wind(gust_length=-1.0), r"wind\.gust\.length must be in \(0, 1e4\] m"),
    (lambda: q.Wind(steady=[0, 200.0, 0]), r"wind\.steady\[1\] must be in \[-100, 100\] m/s"),
    (lambda: q.Scenario.paper().replace(wind=3.0), r"Scenario\.wind must be a Wind"),
])
def test_bad_drag_and_wind_parameters_are_value_errors_naming_the_key(make, needle):
    with pytest.raises(ValueError, match=needle):
        make()


def test_fields_added_later_stay_out_of_the_repr_at_their_defaults_so_stored_studies_resume():
    """Studies store the repr of their scenario and controllers as their definition (a results
    file, the tuner's storage) and refuse to resume under another one; the drag, the wind and the
    observers' bandwidths appear in a repr only when set, so a study defined before they existed
    resumes."""
    sc, ctl = q.Scenario.paper(), q.default_controller("gftsmc", "robust")  # a set without the observer
    for r in (repr(sc), repr(ctl), repr(q.QuadParams())):
        for name in ("air_drag", "wind=", "observer_bandwidth"):
            assert name not in r
    # set, it appears: the default carries the position loop's observer
    assert "position_observer_bandwidth=" in repr(q.default_controller("gftsmc"))
    ns = {k: getattr(q, k) for k in dir(q) if not k.startswith("_")}
    ns.update(array=np.array, inf=float("inf"), np=np, float64=np.float64)
    windy = sc.replace(vehicle=q.QuadParams(air_drag_linear=0.1), wind=q.Wind(turbulence="light", seed=4))
    assert "air_drag_linear=0.1" in repr(windy) and "turbulence='light'" in repr(windy)
    assert eval(repr(windy.vehicle), ns) == windy.vehicle and eval(repr(windy.wind), ns) == windy.wind
    observed = ctl.replace(position_observer_bandwidth=20.0)
    assert "position_observer_bandwidth=20.0" in repr(observed) and eval(repr(observed), ns) == observed
