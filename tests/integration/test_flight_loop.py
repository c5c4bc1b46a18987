"""The flight loop of docs/theory.md#flight-loop: loop rates and the computation delay, the sensors, the
error-state Kalman filter (consistency over Monte Carlo runs, agreement with an independent linear
Kalman filter, delayed measurements fused at their instant), the stacks and the chattering
metrics, in the scalar and batch engines and in scenario files."""

import math

import numpy as np
import pytest

import quadsmc as q
from quadsmc import _core
from quadsmc._simulate import _metrics_equal

scipy_stats = pytest.importorskip("scipy.stats")


def short(duration=2.0, **kw):
    sc = q.Scenario.paper().replace(duration=duration, **kw)
    return sc


def rotors(sc, tau=0.0):
    return sc.replace(actuators=q.Actuators(model="rotors", motor_time_constant=tau))


# --- 16.1 loop rates and delay ---------------------------------------------------------------

def test_the_default_stack_is_the_ideal_loop_bit_for_bit():
    sc = short()
    a = q.simulate(sc, q.default_controller("gftsmc"), engine="scalar")
    b = q.simulate(sc.replace(stack=q.FlightStack.preset("ideal")), q.default_controller("gftsmc"), engine="scalar")
    assert a == b
    # control_every written as two equal rates is the same schedule, hence the same run
    c = q.simulate(sc.replace(control_every=10), q.default_controller("smc"), engine="scalar")
    d = q.simulate(sc.replace(stack=q.FlightStack(attitude_rate=1000.0, position_rate=1000.0)), q.default_controller("smc"),
                   engine="scalar")
    assert np.array_equal(c.state, d.state) and c.metrics["itae"] == d.metrics["itae"]
    assert sc.stack.ideal_loop and not sc.stack.estimated
    assert "stack" not in repr(sc)  # stored studies keep their definition


def test_each_loop_updates_at_its_own_rate_and_holds_between():
    sc = short(1.0, stack=q.FlightStack(attitude_rate=500.0, position_rate=100.0))
    r = q.simulate(sc, q.default_controller("smc"), engine="scalar")
    k = np.arange(len(r.t))
    # the position loop's virtual control changes only at its updates (every 100 steps of 1e-4 s)
    changed_u = np.flatnonzero(np.any(np.diff(r.virtual_control, axis=0) != 0, axis=1)) + 1
    assert len(changed_u) > 50 and np.all(k[changed_u] % 100 == 0)
    # the attitude command only at attitude updates (every 20 steps), and there more often
    changed_a = np.flatnonzero(np.any(np.diff(r.attitude_command, axis=0) != 0, axis=1)) + 1
    assert np.all(k[changed_a] % 20 == 0) and len(changed_a) > 4 * len(changed_u)
    # with ideal actuators the applied U2 is piecewise constant on the attitude loop's grid
    changed_U = np.flatnonzero(np.diff(r.U[:, 1]) != 0) + 1
    assert np.all(k[changed_U] % 20 == 0)


def test_a_computation_delay_applies_each_command_that_many_steps_later():
    sc = short(0.5)
    ctl = q.default_controller("gftsmc")
    now = q.simulate(sc, ctl, engine="scalar")
    late = q.simulate(sc.replace(stack=q.FlightStack(computation_delay=0.003)), ctl, engine="scalar")
    m, g = sc.vehicle.mass, sc.vehicle.gravity
    # the hover command until the first command arrives, 30 steps after it was computed
    assert np.array_equal(late.U[:30], np.tile([m * g, 0, 0, 0], (30, 1)))
    assert np.array_equal(late.U[30], now.U[0])


def test_slower_loops_and_delay_cost_tracking_as_they_should():
    ctl = q.default_controller("smc", "nominal")
    err = {}
    for rate in (0.0, 500.0, 100.0):
        sc = short(6.0, stack=q.FlightStack(attitude_rate=rate, position_rate=rate))
        err[rate] = q.simulate(sc, ctl, log_every=1000).metrics["max_disturbance_error"]["x"]
    assert err[0.0] < err[500.0] < err[100.0]


# --- 16.2–16.3 sensors and the estimator -------------------------------------------------------

def consistency_runs(n_runs=50, duration=1.5):
    stack = q.FlightStack.preset("crazyflie")
    stack = stack.replace(position_sensor=stack.position_sensor.replace(latency=0.0))
    sc = short(duration, reference=q.Reference(kind="hover"))
    results = []
    for seed in range(n_runs):
        r = q.simulate(sc.replace(stack=stack.replace(seed=seed)), q.default_controller("pid"), engine="scalar")
        assert r.ok
        results.append(r)
    return results


def test_the_estimator_is_consistent_over_monte_carlo_runs():
    """Average NEES (15 dof) at each IMU tick and average NIS (3 dof) of each fused sample over 50
    runs, inside their two-sided 95 % chi-square bounds at (about) 95 % of the instants."""
    runs = consistency_runs()
    n = len(runs)
    nees = np.array([r.nees[~np.isnan(r.nees)] for r in runs])
    nis = np.array([r.nis[~np.isnan(r.nis)] for r in runs])
    assert nees.shape[1] > 1000 and nis.shape[1] > 100
    lo, hi = scipy_stats.chi2.ppf([0.025, 0.975], 15 * n) / n
    inside = np.mean((nees.mean(0) >= lo) & (nees.mean(0) <= hi))
    assert inside >= 0.9, inside
    lo, hi = scipy_stats.chi2.ppf([0.025, 0.975], 3 * n) / n
    inside = np.mean((nis.mean(0) >= lo) & (nis.mean(0) <= hi))
    assert inside >= 0.9, inside
    # and the time-averaged figures sit at their degrees of freedom
    assert abs(nees.mean() / 15 - 1) < 0.1 and abs(nis.mean() / 3 - 1) < 0.1


def test_a_broken_estimator_is_seen_by_the_consistency_check():
    """The same statistic on a filter that believes its position source ten times better than it is
    fails: the check tells a consistent filter from an overconfident one."""
    stack = q.FlightStack.preset("crazyflie")
    stack = stack.replace(position_sensor=stack.position_sensor.replace(latency=0.0))
    imu, ps = stack.imu, stack.position_sensor
    quiet = stack.replace(position_sensor=ps.replace(position_noise=ps.position_noise / 10),
                          estimator=stack.estimator.replace(gate=1e9))
    rng = np.random.default_rng(0)
    h = 1e-3
    good, bad = q.StateEstimator(stack), q.StateEstimator(quiet)
    nis_good, nis_bad = [], []
    for tick in range(1, 3001):  # at rest at the origin, level: the IMU reads its noise and g e3
        gyro = rng.normal(0, imu.gyro_noise_density / math.sqrt(h), 3)
        acc = np.array([0, 0, 9.81]) + rng.normal(0, imu.accel_noise_density / math.sqrt(h), 3)
        good.imu(gyro, acc), bad.imu(gyro, acc)
        if tick % 10 == 0:
            z = rng.normal(0, ps.position_noise, 3)
            nis_good.append(good.fuse(z)), nis_bad.append(bad.fuse(z))
    assert abs(np.mean(nis_good) / 3 - 1) < 0.25
    assert np.mean(nis_bad) > 30


def test_the_position_velocity_part_equals_an_independent_kalman_filter():
    """With the attitude known (no gyro noise or bias, a level vehicle) the filter's position and
    velocity are a linear Kalman filter with the accelerometer as input: filterpy's, step for step."""
    filterpy = pytest.importorskip("filterpy.kalman")
    h, sa, sp = 1e-3, 0.02, 0.003
    imu = q.Imu(rate=1000.0, gyro_noise_density=1e-12, accel_noise_density=sa)
    ps = q.PositionSensor(kind="motion_capture", rate=100.0, position_noise=sp)
    est = q.Estimator(kind="eskf", initial_position_sigma=0.05, initial_velocity_sigma=0.2, initial_attitude_sigma=1e-9)
    stack = q.FlightStack(imu=imu, position_sensor=ps, estimator=est)
    ours = q.StateEstimator(stack, position=[0.1, -0.2, 1.0], velocity=[0.3, 0.0, -0.1])
    kf = filterpy.KalmanFilter(dim_x=6, dim_z=3, dim_u=3)
    kf.x = np.array([0.1, -0.2, 1.0, 0.3, 0.0, -0.1])
    kf.F = np.block([[np.eye(3), h * np.eye(3)], [np.zeros((3, 3)), np.eye(3)]])
    kf.B = np.vstack([0.5 * h * h * np.eye(3), h * np.eye(3)])
    kf.H = np.hstack([np.eye(3), np.zeros((3, 3))])
    kf.P = np.diag([0.05 ** 2] * 3 + [0.2 ** 2] * 3)
    kf.Q = np.diag([0.0] * 3 + [sa * sa * h] * 3)
    kf.R = sp * sp * np.eye(3)
    rng = np.random.default_rng(3)
    worst = 0.0
    p, v = np.array([0.12, -0.18, 1.03]), np.array([0.25, 0.05, -0.1])  # the truth, off the filters' start
    for tick in range(1, 2001):
        a = np.array([0.5 * math.sin(tick * h * 3), -0.2, 0.1 * math.cos(tick * h)])  # inertial acceleration
        p, v = p + h * v + 0.5 * h * h * a, v + h * a
        f = a + rng.normal(0, sa / math.sqrt(h), 3)  # the accelerometer's reading, less g
        ours.imu([0, 0, 0], f + [0, 0, 9.81])  # level: specific force = a + g e3 in body axes
        kf.predict(u=f)
        if tick % 10 == 0:
            z = p + rng.normal(0, sp, 3)
            nis = ours.fuse(z)
            assert nis < 16.27  # fused, not refused
            kf.update(z)
        hz = ours.horizon
        worst = max(worst, np.max(np.abs(np.concatenate([hz["position"], hz["velocity"]]) - kf.x)))
        P = hz["covariance"][:6, :6]
        np.testing.assert_allclose(P, kf.P, rtol=1e-6, atol=1e-15)
    assert worst < 1e-9, worst


def test_a_delayed_measurement_is_fused_at_the_instant_it_was_taken():
    """A filter with a 20-period latency, given each sample 20 periods late, holds at its horizon
    exactly what an undelayed filter held then; its present estimate is that state predicted
    through the buffered IMU samples — not the undelayed filter's answer with the sample applied late."""
    base = q.FlightStack.preset("crazyflie")
    now = q.StateEstimator(base.replace(position_sensor=base.position_sensor.replace(latency=0.0)))
    late = q.StateEstimator(base.replace(position_sensor=base.position_sensor.replace(latency=0.02)))
    rng = np.random.default_rng(1)
    history, samples = {}, {}
    h, a = 1e-3, 0.2  # level, accelerating along x from rest at the origin
    for tick in range(1, 601):
        gyro = rng.normal(0, base.imu.gyro_noise_density / math.sqrt(h), 3)
        acc = np.array([a, 0.0, 9.81]) + rng.normal(0, base.imu.accel_noise_density / math.sqrt(h), 3)
        now.imu(gyro, acc), late.imu(gyro, acc)
        if tick % 10 == 0:
            samples[tick] = np.array([0.5 * a * (tick * h) ** 2, 0, 0]) + rng.normal(0, 5e-4, 3)
            assert now.fuse(samples[tick]) < 16.27
        if tick - 20 in samples:
            late.fuse(samples[tick - 20])
        history[tick] = now.horizon
        if tick > 20:
            hz = late.horizon
            assert hz["tick"] == tick - 20
            for key in ("position", "velocity", "quaternion", "gyro_bias", "accel_bias", "covariance"):
                np.testing.assert_allclose(hz[key], history[tick - 20][key], rtol=0, atol=1e-12, err_msg=key)
    # the present differs only by the two samples the late filter has not had yet, and little
    assert late.present()["tick"] == 600
    gap = np.abs(late.present()["position"] - now.present()["position"]).max()
    assert 1e-9 < gap < 1e-3


def test_the_estimate_the_controller_gets_is_close_and_reported():
    sc = short(3.0, stack="crazyflie")
    r = q.simulate(sc, q.default_controller("pid"))
    m = r.metrics
    assert r.ok
    assert 0 < m["estimation_rms_position"]["x"] < 2e-3 and 0 < m["estimation_rms_attitude_deg"]["x"] < 1.0
    # the logged controller state is the estimate, not the truth, and close to it
    d = r.controller_state[:, :3] - r.state[:, :3]
    assert np.all(np.abs(d[1000:]) < 0.01) and np.any(d != 0)
    truth = q.simulate(short(3.0), q.default_controller("pid"))
    assert truth.metrics["estimation_rms_position"] == {"x": 0.0, "y": 0.0, "z": 0.0}
    assert np.array_equal(truth.controller_state[:, :9], truth.state[:, :9])


def test_gnss_stack_runs_and_gps_grade_noise_costs_what_it_should():
    mocap = q.simulate(short(4.0, stack="crazyflie"), q.default_controller("pid"), log_every=100).metrics
    gnss = q.simulate(short(4.0, stack="px4"), q.default_controller("pid"), log_every=100).metrics
    assert gnss["estimation_rms_position"]["x"] > 50 * mocap["estimation_rms_position"]["x"]


def test_an_estimator_that_refuses_everything_stops_the_run_with_its_reason():
    stack = q.FlightStack.preset("crazyflie")
    stack = stack.replace(estimator=stack.estimator.replace(gate=1e-9, max_refused_time=0.2))
    r = q.simulate(short(2.0, stack=stack), q.default_controller("pid"))
    assert r.status == "diverged" and "refused" in r.status_detail
    assert 0.15 < r.stop_time < 0.3


# --- engines, metrics and files ---------------------------------------------------------------

@pytest.mark.parametrize("stack", ["crazyflie", "px4_rtk", q.FlightStack(attitude_rate=500.0, position_rate=100.0,
                                                                         computation_delay=0.002)])
def test_a_sensed_batch_lane_equals_a_direct_simulate(stack):
    scs = [rotors(short(2.0, stack=stack), 0.02).replace(vehicle=q.QuadParams(mass=0.6 + 0.02 * i)) for i in range(5)]
    scs = [s.replace(stack=s.stack.replace(seed=i)) for i, s in enumerate(scs)]
    ctls = [q.default_controller("gftsmc")] * 5
    scalar = _core._run_batch(scs, ctls, 1, None, "scalar")
    for path in [e["name"] for e in q.engines() if e["name"] != "scalar" and e["available"]]:
        batch = _core._run_batch(scs, ctls, 1, None, path)
        for a, b in zip(scalar, batch):
            assert a["status"] == b["status"] and a["stop_time"] == b["stop_time"]
            np.testing.assert_allclose(b["metrics"]["itae"]["x"], a["metrics"]["itae"]["x"], rtol=1e-6)
            np.testing.assert_allclose(b["metrics"]["estimation_rms_position"]["x"], a["metrics"]["estimation_rms_position"]["x"],
                                       rtol=1e-6)
    for s, a in zip(scs, scalar):
        d = q.simulate(s, q.default_controller("gftsmc"), engine="scalar", log_every=1000)
        assert _metrics_equal(d.metrics, a["metrics"])


def test_chattering_metrics_by_hand():
    sc = short(3.0)
    r = q.simulate(sc, q.default_controller("pid"), engine="scalar")
    m = r.metrics
    win = (r.t >= 1.0) & (r.t <= 3.0)  # the variation window [1, 5] s cut by the run's end
    # saturation share: the clipped samples over all samples
    assert m["saturation_share"] == m["saturated_steps"] / len(r.t)
    # the rotor command's total variation per second (ideal actuators: the command is mix(U))
    w = r.omega[win]
    assert m["rotor_command_variation"] == pytest.approx(np.abs(np.diff(w, axis=0)).sum() / ((win.sum() - 1) * sc.dt), rel=1e-9)
    # the high-frequency share with scipy's Butterworth high-pass at 20 Hz, started at rest
    signal = pytest.importorskip("scipy.signal")
    b, a = signal.butter(2, 20.0, btype="highpass", fs=1 / sc.dt)
    for i, name in ((1, "U2"), (2, "U3"), (3, "U4")):
        u = r.U[win, i]
        y, _ = signal.lfilter(b, a, u, zi=signal.lfilter_zi(b, a) * u[0])
        expected = np.sum(y * y) / np.sum((u - u.mean()) ** 2)
        assert m["high_frequency_share"][name] == pytest.approx(expected, rel=1e-6)


def test_a_slow_noisy_loop_shows_up_in_the_chattering_metrics():
    ctl = q.default_controller("gftsmc", "robust")  # tuned in the ideal loop
    ideal = q.simulate(rotors(short(3.0), 0.02), ctl, log_every=1000).metrics
    flight = q.simulate(rotors(short(3.0, stack="crazyflie"), 0.02), ctl, log_every=1000).metrics
    assert flight["high_frequency_share"]["U2"] > 2 * ideal["high_frequency_share"]["U2"]
    assert flight["rotor_command_variation"] > 10 * ideal["rotor_command_variation"]
    # the default, tuned in a flight loop, chatters less there than the ideal-loop set
    shipped = q.simulate(rotors(short(3.0, stack="crazyflie"), 0.02), q.default_controller("gftsmc"), log_every=1000).metrics
    assert shipped["rotor_command_variation"] < 0.5 * flight["rotor_command_variation"]


def test_the_sensor_settings_are_described_once_and_every_channel_reads_that():
    """settings() of each sensor struct (sensing.hpp) is what the Python fields, the FMU's
    stack.* variables and the validation use: the same names in the same order, each FMU variable
    with the description's unit and bound."""
    import xml.etree.ElementTree as ET
    import zipfile

    with zipfile.ZipFile(q.fmu.path("closed_loop")) as z:
        variables = {v.get("name"): v for v in ET.fromstring(z.read("modelDescription.xml")).iter("ScalarVariable")}
    expected = {  # name: (unit, lower bound) of the description, by part
        "imu": [("rate", "Hz"), ("gyro_noise_density", "rad/(s.Hz0.5)"), ("gyro_bias_random_walk", "rad/s/s0.5"),
                ("gyro_turn_on_bias", "rad/s"), ("gyro_range", "rad/s"), ("accel_noise_density", "m/(s2.Hz0.5)"),
                ("accel_bias_random_walk", "m/s2/s0.5"), ("accel_turn_on_bias", "m/s2"), ("accel_range", "m/s2")],
        "position_sensor": [("rate", "Hz"), ("latency", "s"), ("position_noise", "m"), ("velocity_noise", "m/s"),
                            ("attitude_noise", "rad")],
        "estimator": [("initial_position_sigma", "m"), ("initial_velocity_sigma", "m/s"), ("initial_attitude_sigma", "rad"),
                      ("gate", "1"), ("max_refused_time", "s")]}
    classes = {"imu": q.Imu, "position_sensor": q.PositionSensor, "estimator": q.Estimator}
    for part, settings in expected.items():
        python_fields = [k for k in classes[part]().to_dict() if k not in ("kind", "attitude")]
        assert python_fields == [n for n, _ in settings], part
        for name, unit in settings:
            v = variables[f"stack.{part}.{name}"]
            assert v.find("Real").get("unit") == unit, (part, name)
            assert f"({unit})" in classes[part].__doc__.split(f"{name} [")[1].split("\n")[0]


def test_bad_stacks_are_refused_naming_the_key():
    with pytest.raises(ValueError, match=r"stack.attitude_rate must be .*whole number of plant steps"):
        short(stack=q.FlightStack(attitude_rate=3000.0))
    with pytest.raises(ValueError, match=r"Imu.gyro_noise_density must be finite and >= 0"):
        q.Imu(gyro_noise_density=-1.0)
    with pytest.raises(ValueError, match=r"^Imu.rate must be finite and >= 0 \(0: no IMU\) \(got -1\)$"):
        q.Imu(rate=-1.0)  # once said the computation delay's range
    with pytest.raises(ValueError, match=r"^Imu.accel_range must be > 0 \(may be inf\) \(got 0\)$"):
        q.Imu(accel_range=0.0)
    with pytest.raises(ValueError, match=r"^Estimator.max_refused_time must be finite and > 0 \(got 0\)$"):
        q.Estimator(max_refused_time=0.0)
    with pytest.raises(ValueError, match=r"^PositionSensor.attitude_noise must be finite and >= 0 \(got nan\)$"):
        q.PositionSensor(attitude_noise=float("nan"))
    with pytest.raises(ValueError, match=r"stack.position_sensor.latency must be .*below the run's duration"):
        short(1.0, stack=q.FlightStack.preset("crazyflie").replace(
            position_sensor=q.PositionSensor.motion_capture().replace(latency=2.0)))
    with pytest.raises(ValueError, match=r"stack.position_sensor.latency must be a whole number of IMU periods"):
        short(stack=q.FlightStack.preset("crazyflie").replace(position_sensor=q.PositionSensor.motion_capture().replace(latency=0.0105)))
    with pytest.raises(ValueError, match=r"'eskf' needs a position source"):
        short(stack=q.FlightStack(imu=q.Imu.bmi088(), estimator=q.Estimator(kind="eskf")))
    with pytest.raises(ValueError, match=r"'eskf' needs an IMU"):
        q.FlightStack(position_sensor=q.PositionSensor.motion_capture(), estimator=q.Estimator(kind="eskf"))
    with pytest.raises(ValueError, match=r"unknown stack preset 'cf' \(presets: 'ideal', 'crazyflie', 'px4', 'px4_rtk'\)"):
        short(stack="cf")
    with pytest.raises(ValueError, match=r"computation_delay must be"):
        short(stack=q.FlightStack(computation_delay=-0.001))
    with pytest.raises(ValueError, match=r"position_rate must be a whole fraction of attitude_rate"):
        short(stack=q.FlightStack(attitude_rate=500.0, position_rate=400.0))
    class Hover:
        def update(self, t, x, r):
            return np.array([6.4, 0, 0, 0])

    with pytest.raises(ValueError, match=r"Python controller runs both loops"):
        q.simulate(short(stack=q.FlightStack(attitude_rate=500.0, position_rate=100.0)), Hover())


def test_scenario_files_carry_the_stack_and_check_every_key(tmp_path):
    from quadsmc import scenario_file as sf
    study = sf.Study.paper()
    study.scenario = study.scenario.replace(stack="crazyflie")
    text = sf.dumps(study)
    assert "[stack]" in text and "[stack.imu]" in text
    back = sf.loads(text)
    assert back.scenario.stack == study.scenario.stack
    assert "[stack]" not in sf.dumps(sf.Study.paper())  # the ideal loop writes no section
    ok = sf.loads('[stack]\npreset = "px4"\nattitude_rate = 500.0\n[stack.imu]\ngyro_noise_density = 1e-4\n')
    assert ok.scenario.stack.attitude_rate == 500.0 and ok.scenario.stack.imu.gyro_noise_density == 1e-4
    assert ok.scenario.stack.position_sensor.kind == "gnss"
    for text, match in [('[stack]\npreset = "cf"\n', r"\[stack\] preset must be one of ideal, crazyflie"),
                        ('[stack]\nattitude_rate = 3000.0\n', r"\[stack\] attitude_rate must be .* \(line 2\)"),
                        ('[stack.imu]\ngyro_range = -1.0\n', r"\[stack.imu\] gyro_range must be > 0"),
                        ('[stack.imu]\nbogus = 1\n', r"\[stack.imu\] unknown key 'bogus'"),
                        ('[stack]\npreset = "crazyflie"\n[stack.position_sensor]\nlatency = 0.0105\n',
                         r"\[stack.position_sensor\] latency must be a whole number of IMU periods")]:
        with pytest.raises(sf.ScenarioFileError, match=match):
            sf.loads(text, source="s.toml")


def test_monte_carlo_perturbs_the_stack_and_rows_equal_direct_runs():
    sc = short(2.0, stack="crazyflie")
    res = q.montecarlo(sc, ["pid"], n=4, seed=5, progress=False,
                       perturb={"imu_noise": q.Uniform(0.5), "latency": q.Uniform(0.5), "attitude_rate": q.Choice([250.0, 500.0])})
    table = res.to_frame() if hasattr(res, "to_frame") else res
    assert len(table) == 4 and "estimation_rms_position_x" in table.columns and "high_frequency_share_U2" in table.columns
    assert table["estimation_rms_position_x"].nunique() == 4  # every run its own sensor noise



def test_the_tuner_can_price_chattering():
    from quadsmc import tune

    def run(status="ok", itae=1.0, tv=2.0, sat=0.1, hf=0.4):
        return {"status": status, "metrics": {
            "itae": {"x": itae, "y": 0.0, "z": 0.0, "yaw": 0.0}, "control_variation": {"U2": tv, "U3": 0.0},
            "peak_abs_U": {"U2": 0.0, "U3": 0.0, "U4": 0.0, "U1": 0.0}, "saturation_share": sat,
            "high_frequency_share": {"U2": hf, "U3": hf, "U4": 0.0}}}

    name, f = tune.chattering_objective(saturation_weight=10.0, high_frequency_weight=5.0)
    value, figures = f([run(), run(itae=3.0, sat=0.3, hf=0.2)])
    by_hand = [1.0 + tune.TV_WEIGHT * 2.0 + 10 * 0.1 + 5 * 0.4, 3.0 + tune.TV_WEIGHT * 2.0 + 10 * 0.3 + 5 * 0.2]
    assert value == pytest.approx(np.mean(by_hand)) and figures["saturation_share"] == pytest.approx(0.2)
    assert f([run(), run(status="diverged")])[0] == tune.FAILED
    assert "chattering" in name
    with pytest.raises(ValueError, match="saturation_weight must be a finite number >= 0"):
        tune.chattering_objective(saturation_weight=-1.0)
    # and it drives a (tiny) tuning on a sensed stack
    sc = rotors(short(1.0, stack="crazyflie"), 0.02)
    res = tune.tune("pid", budget_per_parameter=1, workers=1, scenarios=[sc], objective=tune.chattering_objective())
    assert math.isfinite(res.cost) and all("saturation_share" in t[2] for t in res.trials)
