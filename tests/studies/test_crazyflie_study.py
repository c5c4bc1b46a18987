"""The Crazyflie study (docs/methods.md#crazyflie-study): the built-in scenario is the identified
vehicle on a task sized to it, its uncertainty set is the published variants' spread, the studies
keep its own rotor limits and motor lag, and its tuned presets fly it where the paper vehicle's do not."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import quadsmc as q
from quadsmc import robust as R
from quadsmc import scenario_file as sf
from quadsmc import tune as tn

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = q.CRAZYFLIE_VARIANTS
CF2X = [v for v in VARIANTS if v.startswith("cf2x")]


@pytest.fixture(scope="module")
def study():
    return sf.Study.builtin("crazyflie")


def test_the_built_in_study_is_the_identified_l250_on_a_task_sized_to_it(study):
    sc = study.scenario
    assert sc.vehicle == q.QuadParams.crazyflie("cf2x_L250")
    assert sc.actuators == q.Actuators.crazyflie("cf2x_L250")
    assert sc.plant == "rigid_body" and sc.reference.yaw == 0.0
    # the task's largest acceleration (centripetal A w^2) fits the thrust-to-weight ratio with room to spare
    v, a = sc.vehicle, sc.actuators
    tw = 4 * (v.thrust_coeff * a.omega_max ** 2 + v.thrust_coeff_linear * a.omega_max) / (v.mass * v.gravity)
    assert tw == pytest.approx(1.534, abs=1e-3)
    accel = sc.reference.amplitude * sc.reference.angular_rate ** 2
    assert np.hypot(accel, v.gravity) < 0.75 * tw * v.gravity
    # its controllers start from the Crazyflie's robust set; the name and a file path load the same study
    assert study.preset == "crazyflie_robust"
    assert study.controllers["gftsmc"] == q.default_controller("gftsmc", "crazyflie_robust")
    assert repr(sf.load("crazyflie").scenario) == repr(sc)
    assert repr(sf.load(sf.BUILTIN_STUDIES["crazyflie"]).scenario) == repr(sc)


def test_the_uncertainty_set_spans_the_published_variants_spread(study):
    u, l250 = study.uncertainty, q.QuadParams.crazyflie("cf2x_L250")
    lags = [q.Actuators.crazyflie(v).motor_time_constant for v in VARIANTS]
    assert u.motor_time_constant[0] == pytest.approx(min(lags), abs=1e-3)
    assert u.motor_time_constant[1] == pytest.approx(max(lags), abs=1e-3)
    masses = [q.QuadParams.crazyflie(v).mass / l250.mass for v in CF2X]
    assert u.mass[0] <= min(masses) and max(masses) <= u.mass[1]
    props = [q.QuadParams.crazyflie(v).rotor_inertia / l250.rotor_inertia for v in VARIANTS]
    assert u.rotor_inertia[0] <= min(props) and max(props) <= u.rotor_inertia[1]
    # the hard corner: at the heaviest mass and the weakest rotors the thrust still holds the strongest
    # vertical wind (T/W 1.15 against the 1.10 that takes), with little left to track with
    a = study.scenario.actuators
    top = 4 * (l250.thrust_coeff * a.omega_max ** 2 + l250.thrust_coeff_linear * a.omega_max) * u.thrust_coeff[0]
    tw = top / (l250.mass * u.mass[1] * l250.gravity)
    assert (l250.gravity + u.wind[1]) / l250.gravity < tw < 1.2
    # the draws apply it to the Crazyflie, with its own rotor limits and lag range
    draws = R.held_out(u, 40, 0, R.robust_scenario(study.scenario))
    lag = [d.scenario.actuators.motor_time_constant for d in draws]
    assert min(lag) >= u.motor_time_constant[0] and max(lag) <= u.motor_time_constant[1]
    assert all(d.scenario.actuators.omega_max == a.omega_max for d in draws)
    assert all(d.scenario.vehicle.layout == "x" for d in draws)


def test_the_robust_scenario_keeps_a_rotor_models_own_limits(study):
    cf = R.robust_scenario(study.scenario)
    assert cf.actuators.omega_max == study.scenario.actuators.omega_max == pytest.approx(2431.15, abs=0.01)
    assert cf.actuators.omega_min == study.scenario.actuators.omega_min
    paper = R.robust_scenario()  # the paper's ideal actuators get the paper vehicle's rotor limit
    assert paper.actuators.model == "rotors" and paper.actuators.omega_max == 500.0
    assert R.robust_scenario(study.scenario, omega_max=2000.0).actuators.omega_max == 2000.0
    assert R.robust_scenario(study.scenario, limits="penalty").actuators.omega_max == R.UNSATURATED_OMEGA_MAX


def test_an_actuator_models_lag_is_searched_over_the_scenarios_motors():
    def ceiling(variant, lag):
        return {n: hi for n, lo, hi, _ in tn.search_space(variant, lag)}

    assert ceiling("indi", 0.0)["roll_pitch.lag"] == 0.1  # the paper vehicle's box
    assert ceiling("indi", 0.145)["roll_pitch.lag"] == pytest.approx(0.2175)
    assert ceiling("l1", 0.145)["position.lag"] == pytest.approx(0.2175)
    assert ceiling("smc", 0.145) == ceiling("smc", 0.0)  # the laws without an actuator model are untouched


def test_the_presets_are_named_and_an_unknown_one_lists_them():
    assert q.PRESETS == ("robust", "nominal", "crazyflie_robust", "crazyflie_nominal", "paper_flight_robust",
                         "crazyflie_flight_robust")
    for kind in q.CONTROLLER_KINDS:
        sets = [q.default_controller(kind, p) for p in q.PRESETS]
        assert sets[2] != sets[0] and sets[3] != sets[1], kind  # the Crazyflie's are its own
        assert sets[4] != sets[0] and sets[5] != sets[2], kind  # and the flight loop's theirs
    with pytest.raises(ValueError, match="preset must be one of robust, nominal, crazyflie_robust, crazyflie_nominal, "
                                         "paper_flight_robust, crazyflie_flight_robust"):
        q.default_controller("gftsmc", "crazyflie")
    with pytest.raises(ValueError, match="no built-in study 'cf' \\(built in: crazyflie, crazyflie_flight, paper_flight\\)"):
        sf.Study.builtin("cf")
    with pytest.raises(ValueError, match="preset must be one of robust, nominal, crazyflie_robust"):
        sf.loads('[controllers]\npreset = "fast"\n')


def test_the_crazyflie_sets_are_the_ones_their_stored_studies_chose():
    sys.path.insert(0, str(ROOT / "tools"))
    import write_defaults

    for names, preset in ((("tune_crazyflie_robust_b60.json",), "crazyflie_robust"),
                          (("tune_crazyflie_nominal_b120.json",), "crazyflie_nominal"),
                          (("tune_crazyflie_flight_robust_b20.json", "tune_crazyflie_flight_robust_b20_warm_gftsmc.json",
                            "tune_crazyflie_flight_robust_b20_warm_gftsmc_observer.json",
                            "tune_crazyflie_flight_robust_b20_warm_observers.json"),
                           "crazyflie_flight_robust"),
                          (("tune_paper_flight_robust_b20.json",), "paper_flight_robust")):
        reports = [json.loads((ROOT / "docs" / "data" / name).read_text()) for name in names]
        chosen = write_defaults.chosen(*reports)
        assert set(chosen) == set(tn.SHIPPED), names
        for kind, (ctl, _, variant) in chosen.items():
            shipped = q.default_controller(kind, preset)
            assert [v for _, *vs in tn.header_entries(kind, ctl, variant) for v in vs] == pytest.approx(
                [v for _, *vs in tn.header_entries(kind, shipped, variant) for v in vs], rel=1e-5), (names, kind)
            # the variant without the observer ships none
            assert (shipped.position_observer_bandwidth > 0) == variant.endswith("_observer"), (names, kind)


def test_the_crazyflie_sets_fly_the_crazyflie_where_the_paper_vehicles_lose_it(study):
    """The reason for a preset per vehicle: on the Crazyflie's task, with its 0.145 s rotor lag and a
    thrust-to-weight ratio of 1.53, the paper vehicle's robust sets lose the vehicle, its own hold it."""
    sc = study.scenario
    for kind in ("gftsmc", "smc", "pid"):
        assert q.simulate(sc, q.default_controller(kind, "robust")).status == "diverged", kind
    for kind in q.CONTROLLER_KINDS:
        r = q.simulate(sc, q.default_controller(kind, "crazyflie_robust"))
        assert r.status == "ok", kind
        assert max(r.metrics["max_disturbance_error"][a] for a in "xyz") < 0.3, kind


@pytest.mark.slow
def test_compare_runs_the_built_in_study_by_name(run_quadsmc, tmp_path):
    p = run_quadsmc("compare", "--scenario", "crazyflie", "--controllers", "gftsmc,se3", "--no-figures",
                    "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "controllers: the crazyflie_robust defaults (tuned for the Crazyflie study's uncertainty set" in p.stdout
    assert "diverged" not in p.stdout


def test_write_defaults_writes_a_studys_preset_and_refuses_the_wrong_procedure(tmp_path):
    header = tmp_path / "defaults.hpp"
    header.write_text((ROOT / "cpp" / "include" / "quadsmc" / "defaults.hpp").read_text())
    values = {n: float(i + 1) for i, (n, *_) in enumerate(tn.search_space("smc"))}
    run = {"seed": 0, "values": values, "held_out_cost": 2.5}
    report = {"variants": {"smc": {"runs": [run], "best_seed": 0}}, "budget_per_parameter": 60, "tuner_seeds": [0],
              "robust": True, "training_draws": 24, "training_design": "lhs", "limits": "saturation",
              "validation_draws": 64, "scenario": "crazyflie", "preset": tn.preset_of(True, "crazyflie")}
    assert report["preset"] == "crazyflie_robust" and tn.preset_of(False, "crazyflie") == "crazyflie_nominal"
    assert tn.preset_of(True, None) == "robust" and tn.preset_of(False, "my_file.toml") == "nominal"
    path = tmp_path / "tune.json"
    path.write_text(json.dumps(report))
    sys.path.insert(0, str(ROOT / "tools"))
    import write_defaults

    assert write_defaults.main([str(path), str(header)]) == 0
    text = header.read_text()
    assert "constexpr Tuned<T> crazyflie_robust_smc[] = {  // held-out cost 2.5\n    {\"c\", T(1), T(5), T(9)}," in text
    assert "the nominal Crazyflie scenario and 24 training draws" in text
    # a robust study cannot become a nominal set
    assert write_defaults.main([str(path), str(header), "--preset", "crazyflie_nominal"]) == 2


@pytest.mark.slow
def test_compare_puts_a_flight_stack_in_the_loop(run_quadsmc, tmp_path, study):
    """--stack replaces the scenario's flight stack with a preset: the run is the one of the
    scenario with that stack, and the sets tuned in the ideal loop are judged in it."""
    p = run_quadsmc("compare", "--scenario", "crazyflie", "--stack", "crazyflie", "--controllers", "mellinger,indi",
                    "--no-figures", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "flight stack: attitude 500 Hz, position 100 Hz, estimator eskf" in p.stdout + p.stderr
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())["metrics"]
    direct = q.simulate(study.scenario.replace(stack="crazyflie"), q.default_controller("mellinger", "crazyflie_robust"))
    assert direct.status == "ok"
    assert metrics["mellinger"]["max_disturbance_error"]["x"] == pytest.approx(direct.metrics["max_disturbance_error"]["x"],
                                                                             rel=1e-9)
    assert metrics["mellinger"]["saturation_share"] == pytest.approx(direct.metrics["saturation_share"], rel=1e-9)
    ideal = q.simulate(study.scenario, q.default_controller("mellinger", "crazyflie_robust"))
    assert ideal.metrics["max_disturbance_error"]["x"] != pytest.approx(direct.metrics["max_disturbance_error"]["x"])
    bad = run_quadsmc("compare", "--stack", "hover", cwd=tmp_path)
    assert bad.returncode != 0 and "invalid choice: 'hover' (choose from 'ideal', 'crazyflie', 'px4', 'px4_rtk')" in bad.stderr


@pytest.mark.slow
def test_the_robust_verdict_runs_in_the_flight_loop(run_quadsmc, tmp_path, study):
    """quadsmc robust --stack judges every draw behind the preset's stack, each draw with its own
    sensor noise: the verdict is robust.run on the scenario with that stack, and not the ideal loop's."""
    args = ["robust", "--scenario", "crazyflie", "--controllers", "mellinger", "--draws", "4", "--no-curves", "--no-figures"]
    p = run_quadsmc(*args, "--stack", "crazyflie", "--out", str(tmp_path / "flight"), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "flight stack: attitude 500 Hz, position 100 Hz, estimator eskf" in p.stdout
    import pandas as pd

    table = pd.read_csv(tmp_path / "flight" / "robust_draws.csv")
    ctl = {"mellinger": q.default_controller("mellinger", "crazyflie_robust")}
    direct = R.run(ctl, study.scenario.replace(stack="crazyflie"), study.uncertainty, draws=4).to_frame()
    np.testing.assert_allclose(table["max_error"], direct["max_error"], rtol=1e-9)
    ideal = R.run(ctl, study.scenario, study.uncertainty, draws=4).to_frame()
    assert not np.allclose(table["max_error"], ideal["max_error"], rtol=1e-3)
    # each draw's sensors have their own noise: the draws' stack seeds differ
    draws = R.held_out(study.uncertainty, 4, 0, R.robust_scenario(study.scenario.replace(stack="crazyflie")))
    assert len({d.scenario.stack.seed for d in draws}) == 4
