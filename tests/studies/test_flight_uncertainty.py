"""The flight loop's and the adaptive-control benchmark's additions to the uncertainty set
(docs/methods.md#flight-loop-uncertainty, methods.md#benchmark-uncertainty), the hard corner the
tail training draws from (methods.md#tail-training) and the chattering-priced cost
(methods.md#chattering-in-the-cost): each drawn value lands where the theory says, a set without
them draws what it always drew, and the cost adds exactly its two terms."""

import dataclasses

import numpy as np
import pytest

import quadsmc as q
from quadsmc import objectives as ob
from quadsmc import robust as R
from quadsmc import uncertainty as U
from quadsmc import scenario_file as sf


def crazyflie_flight():
    study = sf.Study.builtin("crazyflie")
    return study, U.robust_scenario(study.scenario).replace(stack=q.FlightStack.preset("crazyflie"))


@pytest.mark.parametrize("design", ["random", "lhs"])
def test_the_additions_leave_every_quantity_a_set_always_drew_as_it_was(design):
    study, base = crazyflie_flight()
    plain = U.draws(study.uncertainty, 12, 3, base, U.TRAINING_STREAM, design)
    wider = dataclasses.replace(study.uncertainty, imu_noise=(0.5, 2.0), latency=(0.0, 2.0), payload=(0.0, 0.5),
                                torque=(0.0, 1e-4), air_speed=(0.0, 3.0))
    more = U.draws(wider, 12, 3, base, U.TRAINING_STREAM, design)
    for a, b in zip(plain, more):
        assert {k: b.values[k] for k in a.values} == a.values
        assert b.scenario.vehicle.Ixx == a.scenario.vehicle.Ixx
        assert b.scenario.actuators == a.scenario.actuators
    assert any(b.scenario.vehicle.mass > a.scenario.vehicle.mass for a, b in zip(plain, more))


def test_a_sensing_draw_scales_the_stack_and_snaps_it_to_the_schedule():
    study, base = crazyflie_flight()
    st = base.stack
    uset = dataclasses.replace(study.uncertainty, imu_noise=(2.0, 2.0), position_noise=(0.5, 0.5), latency=(1.6, 1.6),
                               attitude_rate=(0.8, 0.8))
    for d in U.draws(uset, 3, 0, base):
        s = d.scenario.stack
        assert s.imu.gyro_noise_density == pytest.approx(2 * st.imu.gyro_noise_density)
        assert s.imu.accel_noise_density == pytest.approx(2 * st.imu.accel_noise_density)
        assert s.position_sensor.position_noise == pytest.approx(0.5 * st.position_sensor.position_noise)
        assert s.position_sensor.latency == pytest.approx(0.016)  # 16 whole IMU periods of 1 ms
        # 0.8 x 500 Hz = 400 Hz does not divide the 1 kHz IMU: the nearest that does is 500 Hz; 0.8 x 100 Hz
        # = 80 Hz is 6.25 attitude periods of 2 ms, snapped to 6: 83.3 Hz
        assert s.attitude_rate == pytest.approx(500.0) and s.position_rate == pytest.approx(1 / 0.012)
        assert d.values["imu_noise"] == 2.0 and d.values["attitude_rate"] == 0.8
    slow = dataclasses.replace(study.uncertainty, attitude_rate=(0.5, 0.5))
    s = U.draws(slow, 1, 0, base)[0].scenario.stack
    assert s.attitude_rate == pytest.approx(250.0) and s.position_rate == pytest.approx(50.0)


def test_sensing_ranges_need_a_flight_stack_and_air_needs_drag():
    with pytest.raises(ValueError, match=r"uncertainty.latency draws the flight loop's sensing.*ideal loop"):
        U.draws(R.UncertaintySet(latency=(0.0, 2.0)), 2)
    with pytest.raises(ValueError, match=r"uncertainty.air_speed moves the air.*vehicle.air_drag_linear"):
        U.draws(R.UncertaintySet(air_speed=(0.0, 3.0)), 2)
    with pytest.raises(ValueError, match=r"uncertainty.attitude_rate must be a range \[low, high\] with 0 < low"):
        R.UncertaintySet(attitude_rate=(0.0, 1.0))
    with pytest.raises(ValueError, match=r"uncertainty.payload must be a range \[low, high\] with 0 <= low"):
        R.UncertaintySet(payload=(-0.1, 0.5))


def test_payload_torque_and_air_land_where_the_theory_says():
    study, base = crazyflie_flight()
    uset = dataclasses.replace(study.uncertainty, payload=(0.3, 0.3), torque=(2e-4, 2e-4), air_speed=(2.5, 2.5),
                               turbulence=(1.5, 1.5))
    v0 = base.vehicle
    seeds = set()
    for d in U.draws(uset, 6, 1, base):
        sc = d.scenario
        # a point mass at the centre of mass: the drawn factor's mass plus 30 % of the nominal
        assert sc.vehicle.mass == pytest.approx(v0.mass * (d.values["mass"] + 0.3))
        assert sc.vehicle.Ixx == pytest.approx(v0.Ixx * d.values["Ixx"])
        # the torque over the drawn inertia, its sign drawn per axis
        for j, a in enumerate("xyz"):
            inertia = getattr(sc.vehicle, f"I{a}{a}")
            assert abs(sc.disturbance.steady_attitude[j] * inertia) == pytest.approx(2e-4)
            assert sc.disturbance.steady_attitude[j] * inertia == pytest.approx(d.values[f"torque_{a}"])
        w = np.asarray(sc.wind.steady)
        assert np.hypot(w[0], w[1]) == pytest.approx(2.5) and w[2] == 0.0
        assert float(sc.wind.turbulence) == pytest.approx(1.5)
        seeds.add(sc.wind.seed)
    assert len(seeds) == 6  # every draw its own gusts


def test_the_hard_corner_cuts_each_range_to_its_hardest_fifth_and_tail_draws_come_from_it():
    study, base = crazyflie_flight()
    uset = dataclasses.replace(study.uncertainty, latency=(0.0, 2.0), attitude_rate=(0.5, 1.0))
    c = uset.corner()
    assert c.mass == pytest.approx((1.14, 1.2)) and c.thrust_coeff == pytest.approx((0.9, 0.94))
    assert c.motor_time_constant == pytest.approx((0.129, 0.145)) and c.wind == pytest.approx((0.8, 1.0))
    assert c.latency == pytest.approx((1.6, 2.0)) and c.attitude_rate == pytest.approx((0.5, 0.6))
    assert c.inertia == uset.inertia and c.drag_coeff == uset.drag_coeff  # not in HARD_END: whole
    scen = U.training(uset, 4, 0, base, "lhs", tail=5)
    assert len(scen) == 1 + 4 + 5
    for s in scen[5:]:
        assert 1.14 * base.vehicle.mass - 1e-12 <= s.vehicle.mass <= 1.2 * base.vehicle.mass + 1e-12
        assert s.actuators.motor_time_constant >= 0.129 - 1e-12
    assert U.training(uset, 4, 0, base, "lhs") == scen[:5]
    with pytest.raises(ValueError, match="tail must be an integer >= 0"):
        U.training(uset, 4, 0, base, tail=-1)


def metrics(itae, tv2, tv3, sat, hf2, hf3):
    return {"itae": {"x": itae, "y": 0.0, "z": 0.0, "yaw": 0.0}, "control_variation": {"U2": tv2, "U3": tv3},
            "peak_abs_U": {"U1": 1.0, "U2": 0.1, "U3": 0.1, "U4": 0.01}, "saturation_share": sat,
            "high_frequency_share": {"U2": hf2, "U3": hf3, "U4": 0.0}}


def test_the_chattering_cost_adds_its_two_terms_and_nothing_else():
    ms = [metrics(1.5, 20.0, 30.0, 0.25, 0.1, 0.3), metrics(2.0, 0.0, 0.0, 0.0, float("nan"), float("nan"))]
    tv = ob.scenario_costs(ms, ["ok", "ok"], "saturation")
    assert tv == pytest.approx([1.5 + 0.01 * 50.0, 2.0])
    ch = ob.scenario_costs(ms, ["ok", "ok"], "saturation", "chattering")
    assert ch == pytest.approx([1.5 + 0.5 + 10 * 0.25 + 10 * 0.2, 2.0])  # a constant command has no high-frequency power
    assert ob.scenario_costs(ms, ["diverged", "ok"], "saturation", "chattering")[0] == ob.FAILED
    with pytest.raises(ValueError, match="cost must be one of tv, chattering"):
        ob.scenario_costs(ms, ["ok", "ok"], "saturation", "smooth")
    name, f = ob.chattering_objective(1.0, 0.0, "mean")
    value, figures = f([{"metrics": m, "status": "ok"} for m in ms])
    assert value == pytest.approx(((2.0 + 0.25) + 2.0) / 2)
    assert figures == pytest.approx({"saturation_share": 0.125, "high_frequency_share": 0.1})


def test_the_verdict_prices_chattering_on_the_same_runs():
    study, base = crazyflie_flight()
    ctl = {"mellinger": q.default_controller("mellinger", "crazyflie_robust")}
    a = R.run(ctl, base, study.uncertainty, draws=8, workers=1, resamples=100)
    b = R.run(ctl, base, study.uncertainty, draws=8, workers=1, resamples=100, cost="chattering")
    assert b.robust_cost["mellinger"] > a.robust_cost["mellinger"] and b.to_dict()["cost"] == "chattering"
    np.testing.assert_array_equal(a.results["mellinger"], b.results["mellinger"])


def test_flight_loop_curves_sweep_rate_noise_and_latency_only_in_a_flight_loop():
    study, base = crazyflie_flight()
    ctl = {"mellinger": q.default_controller("mellinger", "crazyflie_robust")}
    df = R.curves(ctl, base, mass_errors=(0.0,), wind_magnitudes=(1.0,), seeds=(0,), workers=1,
                  rate_factors=(0.5, 1.0), noise_factors=(1.0, 4.0), latency_factors=(0.0,))
    assert set(df["curve"]) == {"mass", "wind", "rate", "noise", "latency"}
    nominal = df[(df["curve"] == "noise") & (df["x"] == 1.0)]["max_error"].iloc[0]
    noisy = df[(df["curve"] == "noise") & (df["x"] == 4.0)]["max_error"].iloc[0]
    assert noisy != nominal  # four times the sensor noise is a different run
    ideal = R.curves(ctl, U.robust_scenario(study.scenario), mass_errors=(0.0,), wind_magnitudes=(1.0,), seeds=(0,),
                     workers=1)
    assert set(ideal["curve"]) == {"mass", "wind"}


def test_rotor_efficiencies_are_drawn_per_rotor_onto_the_vehicle():
    study, base = crazyflie_flight()
    uset = dataclasses.replace(study.uncertainty, rotor_efficiency=(0.7, 1.3))
    ds = U.draws(uset, 16, 2, base, design="lhs")
    etas = np.array([d.scenario.vehicle.rotor_efficiency for d in ds])
    assert etas.min() >= 0.7 and etas.max() <= 1.3
    assert len({tuple(e) for e in etas}) == 16 and np.ptp(etas[:, 0]) > 0.4  # per rotor, spread over the range
    for d in ds:
        np.testing.assert_array_equal(d.scenario.vehicle.rotor_efficiency,
                                      [d.values[f"rotor_efficiency_{r}"] for r in range(1, 5)])
    mc = U.apply(base, {"rotor_efficiency_3": 0.8}, seed=0)
    np.testing.assert_array_equal(mc.vehicle.rotor_efficiency, [1.0, 1.0, 0.8, 1.0])
    assert U.nominal_value(mc, "rotor_efficiency_3") == 0.8


def test_the_benchmark_set_adds_payload_efficiency_torque_and_air_only_where_air_acts():
    paper = R.robust_scenario()
    u = R.UncertaintySet().with_benchmark(paper)
    v = paper.vehicle
    assert u.payload == (0.0, 0.5) and u.rotor_efficiency == (0.7, 1.3)
    # a tenth of the moment one rotor's hover thrust makes: 0.1 * 0.65 * 9.81 / 4 * 0.23 N m
    assert u.torque == pytest.approx((0.0, 0.1 * 0.65 * 9.81 / 4 * 0.23))
    assert u.air_speed == (0.0, 0.0) and u.mass == R.DEFAULT_RANGES["mass"]  # no air drag on the paper vehicle
    study, base = crazyflie_flight()
    cf = study.uncertainty.with_benchmark(base)
    assert cf.air_speed == (0.0, 3.0) and cf.turbulence[1] == pytest.approx(15 * 0.514444)
    assert cf.mass == study.uncertainty.mass and cf.imu_noise == study.uncertainty.imu_noise
    heavy = [d.scenario.vehicle.mass / base.vehicle.mass for d in U.draws(cf, 64, 0, base)]
    assert max(heavy) > 1.5 and min(heavy) >= 0.9 - 1e-12  # the payload on top of the mass factor
    assert v.mass == 0.65


def test_monte_carlo_takes_the_new_keys_about_their_nominal_values():
    base = q.Scenario.paper().replace(plant="rigid_body", vehicle=q.QuadParams(air_drag_linear=0.2),
                                      wind=q.Wind(steady=[1.0, -2.0, 0.0]))
    assert U.nominal_value(base, "air_y") == -2.0 and U.nominal_value(base, "air_drag_linear") == 0.2
    assert U.nominal_value(base, "steady_attitude_z") == 0.0 and U.nominal_value(base, "rotor_efficiency_2") == 1.0
    sc = U.apply(base, {"air_x": 3.0, "steady_attitude_y": 0.5}, seed=1)
    assert list(sc.wind.steady) == [3.0, -2.0, 0.0] and list(sc.disturbance.steady_attitude) == [0.0, 0.5, 0.0]
