"""The `quadsmc` command end to end: compare, run, scenario, with their outputs."""

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quadsmc as q
from quadsmc import cli, report
from quadsmc import scenario_file as sf


def quadsmc(*args: str, cwd=None):
    return subprocess.run([sys.executable, "-m", "quadsmc", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_help_on_every_command():
    for args in ([], ["compare"], ["run"], ["scenario"], ["tune"], ["fmu"], ["bench"], ["montecarlo"]):
        out = quadsmc(*args, "--help")
        assert out.returncode == 0 and "usage: quadsmc" in out.stdout


def test_print_default_is_the_file_that_loads_as_the_paper_scenario(tmp_path):
    out = quadsmc("scenario", "--print-default")
    assert out.returncode == 0
    assert out.stdout == sf.default_text()
    path = tmp_path / "paper.toml"
    path.write_text(out.stdout)
    assert sf.load(path).scenario == q.Scenario.paper()
    check = quadsmc("scenario", "--check", str(path))
    assert check.returncode == 0 and "valid" in check.stdout


def test_compare_writes_tables_figures_csv_json_and_report(tmp_path):
    out_dir = tmp_path / "out"
    res = quadsmc("compare", "--out", str(out_dir))
    assert res.returncode == 0, res.stderr
    assert "Table 2" in res.stdout and "Table 3" in res.stdout and "vs PID (%)" in res.stdout
    assert "[4/4] pid" in res.stderr  # progress
    metrics = json.loads((out_dir / "metrics.json").read_text())
    expected = q.compare(q.Scenario.paper())
    for kind in q.PAPER_KINDS:
        for ch in ("x", "y", "z"):
            got = metrics["metrics"][kind]["max_disturbance_error"][ch]
            assert got == pytest.approx(expected[kind]["max_disturbance_error"][ch], rel=1e-12)
        # the printed table carries the same numbers
        row = next(line for line in res.stdout.splitlines() if line.startswith(report.LABELS[kind] + " "))
        assert f"{expected[kind]['max_disturbance_error']['x']:.4f}" in res.stdout.split("Table 3")[1]
        assert row
    for name in ("fig3_trajectory_3d", "fig4_position_errors", "fig5_yaw_error", "fig6_virtual_controls",
                 "fig7_yaw_moment", "fig8_total_lift", "fig9_sliding_variables"):
        png = out_dir / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
        assert f"({name}.png)" in (out_dir / "report.md").read_text()
    with open(out_dir / "timeseries_gftsmc.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == report.COLUMNS and len(rows) == 100000 // 100 + 2  # --csv-every 100 by default
    assert float(rows[-1][0]) == pytest.approx(10.0)
    assert sf.load(out_dir / "scenario.toml").scenario == q.Scenario.paper()


def test_compare_on_a_scenario_file_with_overrides(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text('[simulation]\nduration = 6.0\n[disturbance]\nseed = 4\n')
    res = quadsmc("compare", "--scenario", str(path), "--controllers", "gftsmc,smc", "--plant", "rigid_body",
                  "--no-figures", "--out", str(tmp_path / "o"))
    assert res.returncode == 0, res.stderr
    m = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert m["plant"] == "rigid_body" and set(m["metrics"]) == {"gftsmc", "smc"}
    direct = q.simulate(q.Scenario.paper().replace(duration=6.0, plant="rigid_body",
                                                    disturbance=q.Disturbance(seed=4)), q.default_controller("smc"))
    assert m["metrics"]["smc"]["rmse"]["y"] == pytest.approx(direct.metrics["rmse"]["y"], rel=1e-12)


def test_run_one_controller(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(sf.default_text())
    res = quadsmc("run", str(path), "--controller", "pid", "--no-figures", "--out", str(tmp_path / "o"))
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("pid: status ok")
    # the time series is the run itself: the same as quadsmc.simulate of the same file
    ts = __import__("pandas").read_csv(tmp_path / "o" / "timeseries_pid.csv")
    direct = q.simulate(sf.load(path).scenario, q.default_controller("pid"), log_every=100)
    np.testing.assert_allclose(ts["t"], direct.t, atol=1e-12)
    np.testing.assert_allclose(ts[["x", "y", "z"]].to_numpy(), direct.state[:, :3], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(ts["U1"], direct.U[:, 0], rtol=1e-8)


@pytest.mark.parametrize("args,needle", [
    (["compare", "--controllers", "gftsmc,lqr", "--no-figures"], "--controllers: unknown name 'lqr' (known: gftsmc, ntsmc, smc, pid, stsmc, mellinger, se3, indi, l1)"),
    (["compare", "--scenario", "missing.toml"], "missing.toml: cannot read"),
    (["run", "nope.toml"], "nope.toml: cannot read"),
])
def test_errors_are_one_clear_line(tmp_path, args, needle):
    res = quadsmc(*args, cwd=tmp_path)
    assert res.returncode == 2
    assert needle in res.stderr and "Traceback" not in res.stderr


def test_bad_scenario_file_names_file_and_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[vehicle]\nmass = 0\n")
    res = quadsmc("compare", "--scenario", str(path), cwd=tmp_path)
    assert res.returncode == 2 and "bad.toml: [vehicle] mass must be finite and > 0" in res.stderr
    assert not (tmp_path / "quadsmc-out").exists()  # nothing ran


def test_improvement_percentages_follow_the_paper_formula():
    assert report.improvement(0.13, 0.47) == pytest.approx(100 * (1 - 0.13 / 0.47))
    assert report.improvement(0.5, float("inf")) == 100.0
    assert np.isnan(report.improvement(float("inf"), float("inf")))


def test_montecarlo_command_writes_table_summary_and_figures(tmp_path):
    perturb = tmp_path / "perturb.toml"
    perturb.write_text('mass = { uniform = 0.1 }\nsteady_wind = { choice = [0.5, 1.5] }\n')
    scen = tmp_path / "short.toml"
    scen.write_text("[simulation]\nduration = 6.0\ndt = 2e-4\n")
    res = quadsmc("montecarlo", "--n", "6", "--scenario", str(scen), "--perturb", str(perturb), "--controllers",
                  "gftsmc,smc", "--workers", "2", "--no-progress", "--out", str(tmp_path / "mc"))
    assert res.returncode == 0, res.stderr
    table = __import__("pandas").read_csv(tmp_path / "mc" / "montecarlo.csv")
    assert len(table) == 12 and set(table["steady_wind"]) <= {0.5, 1.5}
    direct = q.montecarlo(sf.load(scen).scenario, ["gftsmc", "smc"], n=6, seed=0, progress=False,
                          perturb={"mass": q.Uniform(0.1), "steady_wind": q.Choice([0.5, 1.5])})
    np.testing.assert_allclose(table["max_disturbance_error_x"], direct["max_disturbance_error_x"], rtol=1e-12)
    summary = __import__("pandas").read_csv(tmp_path / "mc" / "summary.csv")
    row = summary[(summary["controller"] == "smc") & (summary["metric"] == "max_disturbance_error_x")].iloc[0]
    smc = table[table["controller"] == "smc"]["max_disturbance_error_x"]
    assert row["median"] == pytest.approx(np.median(smc), rel=1e-9) and row["diverged"] == 0
    for name in ("mc_settling_time.png", "mc_disturbance_error.png", "mc_scatter.png"):
        assert (tmp_path / "mc" / name).read_bytes()[:4] == b"\x89PNG"


def test_montecarlo_command_rejects_a_bad_perturbation_file(tmp_path):
    perturb = tmp_path / "p.toml"
    perturb.write_text('mass = { normal = 0.1 }\n')
    res = quadsmc("montecarlo", "--n", "3", "--perturb", str(perturb), "--no-progress", cwd=tmp_path)
    assert res.returncode == 2 and "a Normal can make mass negative" in res.stderr
    perturb.write_text('weight = { uniform = 0.1 }\n')
    res = quadsmc("montecarlo", "--n", "3", "--perturb", str(perturb), "--no-progress", cwd=tmp_path)
    assert res.returncode == 2 and "unknown parameter 'weight'" in res.stderr
    res = quadsmc("montecarlo", "--n", "0", "--no-progress", cwd=tmp_path)
    assert res.returncode == 2 and "n must be an integer > 0" in res.stderr


def test_version_and_described_options():
    res = subprocess.run([sys.executable, "-m", "quadsmc", "--version"], capture_output=True, text=True)
    assert res.returncode == 0 and res.stdout.strip() == f"quadsmc {q.__version__}"
    res = subprocess.run([sys.executable, "-m", "quadsmc", "montecarlo", "--help"], capture_output=True, text=True)
    # every option of montecarlo says what it does
    options = re.findall(r"^  (--[a-z-]+)", res.stdout, re.M)
    assert len(options) >= 10
    for opt in options:
        block = res.stdout.split(opt, 1)[1].split("\n  -", 1)[0]
        assert len(block.strip()) > 10, opt


def test_compare_animation_and_full_csv_on_a_short_scenario(tmp_path):
    from quadsmc import scenario_file as sf

    scen = tmp_path / "short.toml"
    study = sf.Study.paper()
    scen.write_text(sf.dumps(sf.Study(study.scenario.replace(duration=1.0), study.controllers, "short")))
    out = tmp_path / "o"
    res = subprocess.run([sys.executable, "-m", "quadsmc", "compare", "--scenario", str(scen), "--out", str(out),
                          "--no-figures", "--animate", "--csv-every", "1", "--controllers", "gftsmc,smc"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    with open(out / "timeseries_smc.csv") as f:
        assert sum(1 for _ in f) == 10000 + 2  # every step of 1 s at dt = 1e-4, plus the header
    gif = (out / "flight.gif").read_bytes()
    assert gif[:6] in (b"GIF89a", b"GIF87a") and len(gif) < 5_000_000
    from PIL import Image

    assert Image.open(out / "flight.gif").n_frames == 21  # 1 s at 20 frames per second, both ends
    assert "share of the run with |e| <= eps" in res.stdout


def test_the_output_folder_is_checked_before_any_work(tmp_path):
    blocker = tmp_path / "afile"
    blocker.write_text("not a folder")
    for cmd in (["compare", "--no-figures"], ["montecarlo", "--n", "2", "--no-figures"], ["fmu", "export"],
                ["robust", "--draws", "2"]):
        res = quadsmc(*cmd, "--out", str(blocker), cwd=tmp_path)
        assert res.returncode == 2 and f"--out {blocker}: a file is there" in res.stderr, (cmd, res.stderr)
        assert "Traceback" not in res.stderr and "Table 2" not in res.stdout
    res = quadsmc("compare", "--out", str(blocker / "sub"), cwd=tmp_path)
    assert res.returncode == 2 and "cannot create the output folder" in res.stderr


def test_one_folder_holds_one_commands_results(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(sf.default_text().replace("duration = 10.0", "duration = 1.0"))
    out = tmp_path / "o"
    assert quadsmc("run", str(path), "--controller", "smc", "--no-figures", "--out", str(out)).returncode == 0
    assert quadsmc("run", str(path), "--controller", "pid", "--no-figures", "--out", str(out)).returncode == 0  # again: fine
    res = quadsmc("compare", "--scenario", str(path), "--no-figures", "--out", str(out))
    assert res.returncode == 2 and "holds the results of `quadsmc run`" in res.stderr


def test_the_wrong_entry_of_a_list_is_named_and_json_has_no_inf_strings(tmp_path):
    res = quadsmc("compare", "--controllers", "gftsmc,smcc", "--no-figures", cwd=tmp_path)
    assert res.returncode == 2 and "unknown name 'smcc'" in res.stderr
    assert report._json_safe({"a": float("inf"), "b": [float("nan"), 1.0]}) == {"a": None, "b": [None, 1.0]}


def test_small_api_edges():
    r = q.simulate(q.Scenario.paper().replace(duration=0.01), log_every=10)
    assert r == q.simulate(q.Scenario.paper().replace(duration=0.01), log_every=10)
    assert r != q.simulate(q.Scenario.paper().replace(duration=0.02), log_every=10)
    assert "annotations" not in dir(q)
    one = q.simulate(q.Scenario.paper().replace(duration=0.01), log_every=10 ** 6)
    assert "1 sample over" in repr(one)
    with pytest.raises(ValueError, match="closed_loop FMU has no variable 'controler'.*did you mean controller"):
        q.fmu.start_values({"controler": "smc"})
    assert q.fmu.start_values({"controller": "smc", "dt": 1e-4}) == {"controller": 2, "dt": 1e-4}
    help_text = quadsmc("fmu", "--help").stdout
    assert "which FMU" in help_text and "FMI 2.0 or 3.0" in help_text


def test_an_unknown_option_gets_its_commands_usage_and_tables_compare_only_what_ran(tmp_path):
    res = quadsmc("compare", "--frobnicate", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.startswith("usage: quadsmc compare") and "--frobnicate" in res.stderr
    m = {"smc": {"settling_time": {c: 1.0 for c in report.SETTLING_CHANNELS},
                 "max_disturbance_error": {c: 0.01 for c in report.DISTURBANCE_CHANNELS}, "status": "ok"}}
    assert "GFTSMC improvement" not in report.tables(m)
    both = {"gftsmc": dict(m["smc"]), "pid": dict(m["smc"], status="diverged")}
    text = report.tables(both)
    assert "GFTSMC improvement" in text and "vs PID (%)" in text and "(diverged: not compared)" in text


@pytest.mark.slow
def test_an_unreachable_dask_scheduler_is_one_line(tmp_path):
    pytest.importorskip("distributed")
    res = quadsmc("montecarlo", "--n", "2", "--no-figures", "--dask", "tcp://127.0.0.1:9", "--out", str(tmp_path / "mc"))
    assert res.returncode == 2 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in res.stderr
    assert "Traceback" not in res.stderr


def _interrupt(args, tmp_path, ready: str, after: float = 1.0):
    """Starts `quadsmc ARGS`, waits for ``ready`` in its output (the long part has begun), sends
    SIGINT as Ctrl-C does, and returns (status, stderr, seconds from the signal to the exit)."""
    import signal
    import threading
    import time

    # a shell that runs the suite in the background ignores SIGINT and its children inherit that,
    # so the child gets the default disposition back, as a terminal's command has
    p = subprocess.Popen([sys.executable, "-m", "quadsmc", *args], cwd=tmp_path, text=True,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    seen = threading.Event()
    lines: list = []

    def read():
        for line in p.stdout:
            lines.append(line)
            if ready in line:
                seen.set()
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    assert seen.wait(120), "".join(lines)
    time.sleep(after)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    p.wait(timeout=120)
    seconds = time.perf_counter() - t0
    reader.join(10)
    return p.returncode, "".join(lines), seconds


def test_ctrl_c_stops_a_long_batch_at_once_with_one_line_and_status_130(tmp_path):
    # 4,096 draws x 4 controllers run for minutes; the batch runner looks for the signal between
    # packs, so the command stops within seconds (before, it ran the whole batch first and then
    # printed a KeyboardInterrupt traceback)
    status, out, seconds = _interrupt(["robust", "--draws", "4096", "--no-curves", "--out", "r"], tmp_path,
                                      f"controllers: the {q.DEFAULT_PRESET} defaults")
    assert status == 130, out
    assert "Traceback" not in out and "KeyboardInterrupt" not in out, out
    assert out.strip().splitlines()[-1].startswith("quadsmc robust: interrupted: nothing is kept"), out
    assert seconds < 30, seconds  # the whole batch takes minutes: the stop did not wait for it


class _RaisesInFinalizer:
    def __init__(self, stop):
        self.stop = stop

    def __del__(self):
        raise self.stop()


@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM"])
def test_a_stop_raised_inside_a_finalizer_is_raised_again_in_the_commands_code(signum):
    """Python swallows an exception raised in a __del__ or weakref callback; a Ctrl-C landing in
    one (the tuner's SQLAlchemy registry has them) must still stop the command."""
    import signal
    import time

    from quadsmc.cli import common

    stop = KeyboardInterrupt if signum == "SIGINT" else common.Terminated
    number = getattr(signal, signum)
    handler = signal.default_int_handler if signum == "SIGINT" else common.terminate
    previous = signal.signal(number, handler)
    try:
        with pytest.raises(stop):
            with common.interrupts_not_lost():
                _RaisesInFinalizer(stop)  # dropped at once: its __del__ raises where Python ignores it
                for _ in range(2000):  # the command goes on; the stop must arrive in this code
                    time.sleep(0.001)
        stray = []
        old_hook = sys.unraisablehook
        sys.unraisablehook = stray.append
        with common.interrupts_not_lost():  # other unraisable errors still reach the previous hook
            _RaisesInFinalizer(RuntimeError)
        sys.unraisablehook = old_hook
        assert len(stray) == 1 and stray[0].exc_type is RuntimeError
    finally:
        signal.signal(number, previous)


@pytest.mark.slow
def test_ctrl_c_in_tune_says_the_study_is_stored_and_the_same_command_resumes(tmp_path):
    args = ["tune", "--controllers", "smc", "--tuner-seeds", "0", "--budget-per-parameter", "60", "--out", "t"]
    status, out, _ = _interrupt(args, tmp_path, "tuning smc from tuner seed(s) 0", after=3.0)
    assert status == 130, out
    assert "Traceback" not in out, out
    last = out.strip().splitlines()[-1]
    assert "quadsmc tune: interrupted: every finished generation is stored in t/tune.db" in last, out
    assert "run the same command again to resume" in last
    again = quadsmc(*args, cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "smc seed 0" in again.stderr + again.stdout


def test_controller_lists_take_any_case_and_name_an_unknown_kind(tmp_path):
    out = quadsmc("compare", "--controllers", "GFTSMC,Pid", "--no-figures", "--out", str(tmp_path / "o"))
    assert out.returncode == 0, out.stderr
    assert "[1/2] gftsmc" in out.stderr and "[2/2] pid" in out.stderr
    bad = quadsmc("compare", "--controllers", "gftsm", "--out", str(tmp_path / "o"))
    assert bad.returncode == 2
    assert bad.stderr.strip() == ("quadsmc: error: --controllers: unknown name 'gftsm' "
                                  f"(known: {', '.join(q.CONTROLLER_KINDS)})")
    bad = quadsmc("tune", "--controllers", "gftsmc,lqr", "--out", str(tmp_path / "t"))
    assert bad.returncode == 2 and "unknown name 'lqr'" in bad.stderr and "smc_observer" in bad.stderr


def test_help_lists_every_kind_the_commands_accept():
    from quadsmc import tune

    run = quadsmc("run", "--help").stdout.replace("\n", " ")
    assert all(k in run for k in q.CONTROLLER_KINDS), run
    tune_help = " ".join(quadsmc("tune", "--help").stdout.split())
    for variant in tune.VARIANTS:
        assert variant in tune_help.replace(" ", ""), variant


def test_scenario_check_runs_the_formation_validation_the_run_runs(tmp_path):
    path = tmp_path / "f.toml"
    path.write_text(sf.default_text() + "\n[formation]\nd_min = -0.3\n")
    check = quadsmc("scenario", "--check", str(path))
    assert check.returncode == 2
    assert f"{path}: [formation] d_min must be in [0, 100] m (got -0.3) (line" in check.stderr, check.stderr
    run = quadsmc("formation", str(path), "--out", str(tmp_path / "o"))
    assert run.returncode == 2 and check.stderr == run.stderr


def test_compare_prints_the_steady_offset_and_writes_no_empty_figures_heading(tmp_path):
    path = tmp_path / "payload.toml"
    path.write_text('format = "quadsmc-scenario/1"\n[vehicle]\nmass = 0.9\n[controller_model]\nmass = 0.65\n'
                    '[controllers]\nkinds = ["smc"]\npreset = "robust"\n')  # the law alone: the default's observer removes the offset
    out = quadsmc("compare", "--scenario", str(path), "--no-figures", "--out", str(tmp_path / "o"))
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    at = lines.index("Steady offset - signed mean error after the wind starts (ours, docs/methods.md#metrics)")
    z = float(lines[at + 2].split()[-1])
    metrics = json.loads((tmp_path / "o" / "metrics.json").read_text())["metrics"]["smc"]
    assert z == pytest.approx(metrics["mean_disturbance_error"]["z"], abs=5e-5)
    assert z < -0.01  # 38 % of unknown mass: the boundary layer holds z a centimetre and more low
    report_md = (tmp_path / "o" / "report.md").read_text()
    assert "## Figures" not in report_md and "TV U2 over 1-5 s (N)" in report_md


def test_cmake_prefix_prints_the_installed_package_prefix(run_quadsmc, tmp_path):
    """`quadsmc --cmake-prefix` (what the README's C++ build and the sanitizer script use) prints
    the prefix find_package(quadsmc) reads, the same one quadsmc.cmake_prefix() returns."""
    p = run_quadsmc("--cmake-prefix", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == q.cmake_prefix()
    assert all(Path(part).is_dir() for part in p.stdout.strip().split(";"))


def test_the_mixer_option_reaches_the_scenario_a_command_runs(tmp_path):
    out = quadsmc("compare", "--actuators", "rotors", "--mixer", "prioritized", "--controllers", "smc", "--no-figures",
                  "--out", str(tmp_path / "o"))
    assert out.returncode == 0, out.stderr
    written = sf.load(tmp_path / "o" / "scenario.toml").scenario
    assert written.actuators.mixer == "prioritized" and written.actuators.model == "rotors"
    from quadsmc.cli import common

    # the option's choices are the names the library takes, each read back as given
    assert [q.Actuators(mixer=m).mixer for m in common.MIXERS] == list(common.MIXERS)
    bad = quadsmc("robust", "--mixer", "priority", "--out", str(tmp_path / "r"))
    assert bad.returncode == 2 and "invalid choice: 'priority'" in bad.stderr
