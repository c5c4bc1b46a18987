"""The built-in flight-loop studies (docs/methods.md#flight-loop-study): each flies its stack with
its widened set, and the paper vehicle's 4 kHz plant step gives what 10 kHz gives."""

import numpy as np
import pytest

import quadsmc as q
from quadsmc import robust as R
from quadsmc import scenario_file as sf
from quadsmc import uncertainty as U


@pytest.mark.parametrize("name,stack,rate", [("paper_flight", "px4_rtk", 250.0), ("crazyflie_flight", "crazyflie", 500.0)])
def test_a_flight_study_flies_its_stack_and_draws_its_sensing(name, stack, rate):
    study = sf.Study.builtin(name)
    base = U.robust_scenario(study.scenario)
    assert base.stack == q.FlightStack.preset(stack).replace(seed=base.stack.seed)
    assert base.stack.attitude_rate == rate and base.actuators.model == "rotors"
    u = study.uncertainty
    assert u.imu_noise == (0.5, 2.0) and u.position_noise == (0.5, 2.0) and u.latency == (0.0, 2.0)
    rates = {d.scenario.stack.attitude_rate for d in U.draws(u, 32, 0, base)}
    assert len(rates) >= 3 and all(1000.0 / r == pytest.approx(round(1000.0 / r)) for r in rates)


def test_the_paper_flight_plant_at_4_khz_gives_what_10_khz_gives():
    study = sf.Study.builtin("paper_flight")
    base = U.robust_scenario(study.scenario)
    assert base.dt == 2.5e-4
    draws = U.draws(study.uncertainty, 4, 0, base, U.VALIDATION_STREAM)
    ctl = {k: q.default_controller(k).replace(model=base.vehicle) for k in ("gftsmc", "indi")}
    coarse = R.evaluate(ctl, [d.scenario for d in draws], 2)
    fine = R.evaluate(ctl, [d.scenario.replace(dt=1e-4) for d in draws], 2)
    j = list(R.METRICS).index("max_error")
    for k in ctl:
        assert np.all(np.isfinite(coarse[k][:, j]))
        np.testing.assert_allclose(coarse[k][:, j], fine[k][:, j], rtol=1e-2)


@pytest.mark.slow
def test_the_flight_loop_study_end_to_end_from_the_command_line(run_quadsmc, tmp_path):
    """The offline study reduced: tune one law in the Crazyflie's flight loop with tail draws and the
    chattering cost, then judge the tuned set beside the ideal-loop one on held-out draws."""
    import json

    p = run_quadsmc("tune", "--robust", "--scenario", "crazyflie_flight", "--controllers", "se3", "--budget-per-parameter", 2,
                    "--tuner-seeds", 0, "--training-draws", 2, "--tail-draws", 2, "--validation-draws", 3, "--cost",
                    "chattering", "--workers", 1, "--out", str(tmp_path / "t"), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    report = json.loads((tmp_path / "t" / "tune.json").read_text())
    assert report["preset"] == "crazyflie_flight_robust" and report["cost"] == "chattering" and report["tail_draws"] == 2
    assert report["variants"]["se3"]["runs"][0]["evaluations"] == 12
    p = run_quadsmc("robust", "--scenario", "crazyflie_flight", "--controllers", "se3", "--tuned", str(tmp_path / "t" / "tune.json"),
                    "--draws", 6, "--cost", "chattering", "--no-figures", "--resamples", 100, "--workers", 1,
                    "--out", str(tmp_path / "r"), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    verdict = json.loads((tmp_path / "r" / "verdict.json").read_text())
    assert verdict["controllers"] == ["se3", "se3_tuned"] and verdict["cost"] == "chattering"
    assert {"saturation_share", "high_frequency_share", "estimation_error"} <= set(verdict["metrics"])
    assert "flight stack: attitude 500 Hz, position 100 Hz, estimator eskf" in p.stdout
    curves = (tmp_path / "r" / "robust_curves.csv").read_text()
    assert "\nrate," in curves and "\nlatency," in curves
