"""The controller on a Cortex-M4F under QEMU (embedded/run.py): it builds with the ARM embedded
toolchain, runs the four laws over a recorded closed-loop input sequence, agrees with the host
float and double builds, never touches the heap, and refuses a bad configuration by name.

Needs gcc-arm-none-eabi, the newlib packages and qemu-system-arm (Debian); without them the test
is skipped, unless QUADSMC_REQUIRE_EMBEDDED=1 (as in CI), where a missing tool is a failure."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow  # cross-builds the firmware and runs it under QEMU
TOOLS = ("arm-none-eabi-gcc", "arm-none-eabi-g++", "qemu-system-arm")


def require_toolchain():
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing:
        if os.environ.get("QUADSMC_REQUIRE_EMBEDDED") == "1":
            pytest.fail(f"QUADSMC_REQUIRE_EMBEDDED=1 but {', '.join(missing)} not installed")
        pytest.skip(f"embedded toolchain not installed ({', '.join(missing)})")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    require_toolchain()
    build = tmp_path_factory.mktemp("embedded")
    out = build / "report.json"
    r = subprocess.run([sys.executable, str(ROOT / "embedded" / "run.py"), "--build", str(build), "--json", str(out)],
                       capture_output=True, text=True, timeout=1200)
    print(r.stdout)
    assert out.exists(), r.stderr
    return json.loads(out.read_text()), r


def test_firmware_runs_every_law_on_the_target_without_heap(report):
    rep, r = report
    assert rep["qemu_exit"] == 0 and rep["firmware_done"] == "ok", r.stderr
    for law, v in rep["laws"].items():
        assert v["updates"] == 2000 and v["failed"] == 0, law
        assert v["heap_bytes_during_updates"] == 0, law
        assert 0 < v["stack_bytes"] < 8192, law


def test_target_agrees_with_the_host_float_and_double_builds(report):
    rep, r = report
    sys.path.insert(0, str(ROOT / "embedded"))
    import run as emb  # the tolerances and their justification live beside the driver

    for law, v in rep["laws"].items():
        for i in range(1, 5):
            assert v["target_vs_host_float"][f"U{i}_relative"] <= emb.TOL_TARGET_HOST[i - 1], (law, i, v)
            assert v["target_vs_host_double"][f"U{i}_relative"] <= emb.TOL_FLOAT_DOUBLE[i - 1], (law, i, v)
    assert r.returncode == 0, r.stderr


def test_invalid_configuration_is_refused_by_name_on_the_target_and_the_c_api_test_passes(report):
    rep, _ = report
    assert rep["config_error"].startswith("position.gftsmc.gamma2[1] must be in (0, 1)")
    assert rep["c_api_exit"] == 0 and rep["c_api_test"].endswith(" 0 failed")


def test_the_state_estimator_runs_on_the_target_as_on_the_host(report):
    """The C API's error-state filter (docs/theory.md#kalman-filter) on the Cortex-M4F: 2,000 BMI088
    samples and 199 motion-capture fusions 10 ms late at hover, no heap, nothing refused, the
    final position within 5 mm of the truth (0) and within 1 µm of the host float build."""
    rep, _ = report
    e = rep["estimator"]
    assert e["ok"], e
    assert e["imu_updates"] == 2000 and e["fusions"] == 199 and e["heap_bytes"] == 0 and e["refused"] == 0
    assert e["target_vs_host_float_m"] <= 1e-6 and max(abs(v) for v in e["final_position"]) < 5e-3
    assert 0 < e["instructions_per_imu_update"] < 1e5 and 0 < e["stack_bytes"] < 8192
    assert rep["footprint_bytes"]["estimator"]["bss"] >= 6000  # its delay line and covariance live in the caller's storage


def test_the_float_update_does_no_double_arithmetic_and_the_one_law_build_fits_20_kb(report):
    """The M4F's FPU is single precision: a double routine linked into a float build means some
    formula is computed in software, hundreds of instructions a time (a finiteness check done in
    double cost about 1,000 instructions per update). The C API is left out: its messages format
    floats with snprintf, which works in double by the C standard."""
    rep, _ = report
    fp = rep["footprint_bytes"]
    for piece in ("gftsmc", "ntsmc", "smc", "pid", "stsmc", "all", "gftsmc_only"):
        assert fp[piece]["soft_double"] == [], (piece, fp[piece]["soft_double"])
    assert fp["c_api"]["soft_double"], "the C API's messages need snprintf's doubles: the check would see them"
    assert fp["gftsmc_only"]["text"] <= 20 * 1024, fp["gftsmc_only"]  # the flight build's flash target (README)


def test_instruction_counting_is_calibrated(report):
    rep, _ = report
    # QEMU's mps2 SysTick runs at 25 MHz; with -icount shift=0 one instruction is 1 ns: 40 per tick
    assert rep["calibration_instructions_per_tick"] == pytest.approx(40.0, rel=0.01)
    for v in rep["laws"].values():
        assert 100 < v["instructions_per_update"] < 1e6


# ------------------------------------------------------------------------------------------------
# The target in the loop (embedded/closed_loop.py): the firmware flies the plant under QEMU

@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    require_toolchain()
    sys.path.insert(0, str(ROOT / "embedded"))
    import closed_loop

    build = tmp_path_factory.mktemp("closed-loop")
    return closed_loop, closed_loop.build(build), build


@pytest.mark.parametrize("kind", ["gftsmc", "pid"])
def test_the_firmware_closes_the_loop_and_lands_where_the_host_does(loop, kind):
    """2 s of the paper scenario (rigid body, wind from 1 s) at 1 kHz: the flown trajectory stays
    within a micrometre of the same C code in float on the host, within 50 µm of quadsmc.simulate
    in double (float's 6e-8 relative precision, amplified by the closed loop: 14 µm for the robust
    GFTSMC, whose thin attitude boundary layer makes it the most sensitive, under 1 µm for PID),
    and the settling times agree."""
    closed_loop, paths, build = loop
    r = closed_loop.compare(kind, paths, 2.0, 10, 20.0, build)
    d = r["max_position_difference_m"]
    assert d["target_vs_double"] < 5e-5 and d["host_float_vs_double"] < 5e-5, d
    assert d["target_vs_host_float"] < 1e-6, d
    for who in ("target", "host_float"):
        for ch in ("x", "y", "z"):
            a, b = r["metrics"][who][f"settling_{ch}"], r["metrics"]["double"][f"settling_{ch}"]
            assert a == b or abs(a - b) <= 0.002, (who, ch, a, b)  # both inf: neither settled before the wind
        assert abs(r["metrics"][who]["max_error"] - r["metrics"]["double"]["max_error"]) < 5e-5  # as the trajectory
    ip = r["instructions_per_update"]
    assert ip["updates"] == 2001 and 1000 < ip["median"] <= ip["worst"] < 20000, ip
    assert r["heap_bytes"] == 0 and 0 < r["stack_bytes"] < 8192 and not r["faults"]


def test_the_firmware_flies_on_sensor_samples_through_its_estimator(loop):
    """The flight loop in the firmware (docs/theory.md#flight-loop): the target gets BMI088 samples at
    1 kHz and motion capture 10 ms late — the samples quadsmc.Sensors draws, which simulate()'s
    sensed stack draws too — estimates the state with the C API's filter and controls on it. Over
    2 s it flies within 50 µm of simulate() in double on the same stack (measured 9.8 µm) and
    within 10 µm of the host float build (libm differences inside the filter: 2.8 µm)."""
    closed_loop, paths, build = loop
    r = closed_loop.compare("gftsmc", paths, 2.0, 10, 20.0, build, sensed=True)
    d = r["max_position_difference_m"]
    assert r["sensed"] and d["target_vs_double"] < 5e-5 and d["target_vs_host_float"] < 1e-5, d
    ii = r["instructions_per_imu_update"]
    assert ii["updates"] == 2000 and 1000 < ii["median"] <= ii["worst"] < 1e5, ii
    assert r["heap_bytes"] == 0 and not r["faults"]


def test_faults_across_the_boundary_come_back_as_statuses_and_the_host_holds_its_command(loop):
    closed_loop, paths, build = loop
    link = closed_loop.qemu_link(paths["elf"], build / "faults.out", 20.0)
    sc = closed_loop.scenario(0.3)
    r = closed_loop.fly(link, "smc", sc, 10, faults={50: "nan", 100: "quaternion", 150: "tilt"})
    link.close()
    assert r["faults"] == {"invalid input": 1, "not a unit quaternion": 1, "near the Euler singularity": 1}
    assert [round(t, 6) for t, _ in r["events"]] == [0.05, 0.1, 0.15]
    assert len(r["ticks"]) == 301  # every update answered; the run went on with the held command


def test_a_firmware_that_does_not_answer_is_a_clear_error(loop):
    closed_loop, _, _ = loop
    silent = closed_loop.Link([sys.executable, "-c", "import time; time.sleep(30)"], timeout=1.0, name="silent firmware")
    with pytest.raises(closed_loop.FirmwareError, match="silent firmware: no answer within 1 s"):
        silent.request("C 0")
    silent.proc.kill()
