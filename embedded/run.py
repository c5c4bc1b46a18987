"""Builds the Cortex-M4F firmware, runs it under QEMU, compares it with the host builds, and
reports the footprint and the cost of a control update (docs/embedding.md, "Cortex-M4F").

    python embedded/run.py [--build DIR] [--json FILE]

Needs Debian's gcc-arm-none-eabi, libstdc++-arm-none-eabi-newlib, libnewlib-arm-none-eabi,
qemu-system-arm and libeigen3-dev (or EIGEN3_INCLUDE_DIR pointing at an Eigen), and an installed
quadsmc for the recorded inputs. Exits non-zero when a tool is missing, the firmware fails, or
target and host disagree beyond the stated tolerance.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path
from typing import Dict, List, Optional, Tuple

HERE = Path(__file__).resolve().parent
LAWS = ("gftsmc", "ntsmc", "smc", "pid", "stsmc", "mellinger", "se3", "indi", "l1")
TOOLS = ("arm-none-eabi-gcc", "arm-none-eabi-g++", "arm-none-eabi-size", "arm-none-eabi-nm", "qemu-system-arm", "cmake")

# Agreement bounds, relative to each input's largest magnitude over the replay (see docs/embedding.md):
# target and host run the same float code and differ only by libm (newlib vs glibc expf, logf,
# sinf, atan2f, asinf: 1-2 ulp) and by fused multiply-adds; float against double differs by
# float rounding, ~1e-7 relative per operation, through a few dozen operations.
# Per input U1..U4. The yaw moment U4 is held to 1e-2: the paper's spiral holds the heading, so U4's
# largest magnitude over the replay is small (0.1 N m) and its difference is the rounding of the yaw
# channel's error amplified by the low powers' unbounded slope near zero (k2 rho2 |s|^(rho2-1),
# docs/theory.md#gftsmc-smc-limit), which the flight-loop sets put at their operating point: 7.6e-4 N m
# absolute for GFTSMC, a one-update difference the closed loop does not accumulate (embedded/closed_loop.py).
TOL_TARGET_HOST = (1e-4, 1e-4, 1e-4, 1e-2)
TOL_FLOAT_DOUBLE = (1e-3, 1e-3, 1e-3, 1e-2)


def run(cmd: List[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, check=True, text=True, capture_output=True, **kw)


def parse(text: str) -> Tuple[Dict[str, List[Tuple[float, ...]]], Dict[str, Dict[str, int]], Dict[str, str]]:
    """U lines per law, STATS per law, and the other tagged lines."""
    commands: Dict[str, List[Tuple[float, ...]]] = {k: [] for k in LAWS}
    stats: Dict[str, Dict[str, int]] = {}
    other: Dict[str, str] = {}
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "U":
            vals = tuple(struct.unpack("<f", struct.pack("<I", int(v, 16)))[0] if v.startswith("0x") else float(v)
                         for v in parts[3:7])
            commands[parts[1]].append(vals)
        elif parts[0] == "STATS":
            stats[parts[1]] = {k: int(v) for k, v in (p.split("=") for p in parts[2:])}
        else:
            other[parts[0]] = " ".join(parts[1:])
    return commands, stats, other


def estimator_report(target: Dict[str, str], host: Dict[str, str], per_tick: float) -> Dict[str, object]:
    """The ESTIMATOR line of the target and the host float build: instructions per IMU update and
    per fusion, its stack and heap, and how far the two final positions are apart."""
    if "ESTIMATOR" not in target or "ESTIMATOR" not in host:
        return {"ok": False, "error": target.get("ESTIMATOR_FAILED", "no ESTIMATOR line")}
    t = dict(p.split("=") for p in target["ESTIMATOR"].split())
    h = dict(p.split("=") for p in host["ESTIMATOR"].split())
    pos = lambda d: [struct.unpack("<f", struct.pack("<I", int(d[k], 16)))[0] for k in "xyz"]  # noqa: E731
    gap = max(abs(a - b) for a, b in zip(pos(t), pos(h)))
    r = {"imu_updates": int(t["imu"]), "fusions": int(t["fuse"]), "refused": int(t["refused"]),
         "instructions_per_imu_update": int(t["imu_ticks"]) * per_tick / int(t["imu"]),
         "instructions_worst_imu_update": int(t["imu_ticks_max"]) * per_tick,
         "instructions_per_fusion": int(t["fuse_ticks"]) * per_tick / max(int(t["fuse"]), 1),
         "instructions_worst_fusion": int(t["fuse_ticks_max"]) * per_tick,
         "stack_bytes": int(t["stack"]), "heap_bytes": int(t["heap"]), "final_position": pos(t), "target_vs_host_float_m": gap}
    r["ok"] = r["heap_bytes"] == 0 and r["refused"] == 0 and gap <= 1e-6 and all(abs(v) < 5e-3 for v in pos(t))
    return r


def largest_difference(a: List[Tuple[float, ...]], b: List[Tuple[float, ...]]) -> Dict[str, float]:
    """Per input U1..U4: max |a − b| and that relative to max |b| over the run."""
    if len(a) != len(b) or not a:
        raise SystemExit(f"replays differ in length: {len(a)} vs {len(b)} samples")
    out = {}
    for k in range(4):
        scale = max(abs(r[k]) for r in b) or 1.0
        diff = max(abs(x[k] - y[k]) for x, y in zip(a, b))
        out[f"U{k + 1}"] = diff
        out[f"U{k + 1}_relative"] = diff / scale
    return out


def sizes(elf: Path) -> Tuple[int, int, int]:
    """Flash (code, constants, vectors, init arrays), initialised RAM (.data, also in flash) and
    zeroed RAM (.bss) of an ELF; the heap and stack regions are the linker script's, not the code's."""
    sec = {}
    for line in run(["arm-none-eabi-size", "-A", str(elf)]).stdout.splitlines()[2:]:
        parts = line.split()
        if len(parts) >= 2 and parts[1].isdigit():
            sec[parts[0]] = int(parts[1])
    text = sum(sec.get(k, 0) for k in (".isr_vector", ".text", ".ARM.exidx", ".preinit_array", ".init_array", ".fini_array"))
    return text, sec.get(".data", 0), sec.get(".bss", 0)


# libgcc's software double routines: a float build that links one does double arithmetic in
# software (a float promoted by a double literal, a cast, a double overload), hundreds of
# instructions each on an M4F, whose FPU is single precision
SOFT_DOUBLE = re.compile(r"^__(aeabi_(d[a-z]+|[fiu]l?2d|d2[fiu]z?|l2d|ul2d)|(add|sub|mul|div|eq|ne|lt|le|gt|ge|cmp|unord)df[23]|"
                         r"(extendsf|truncdf|float(un)?[sd]i)df2?|fix(uns)?dfsi)$")


def soft_double_routines(elf: Path) -> List[str]:
    """The software double routines linked into an ELF (an empty list for a float-only build)."""
    names = (line.split()[-1] for line in run(["arm-none-eabi-nm", str(elf)]).stdout.splitlines() if line.strip())
    return sorted({n for n in names if SOFT_DOUBLE.match(n)})


def stack_usage(build: Path, function: str) -> Optional[int]:
    """The frame of `function` from GCC's -fstack-usage files (its own frame, not its callees);
    None when it has none: the compiler inlined it into its callers."""
    for su in build.rglob("*.su"):
        for line in su.read_text().splitlines():
            if re.search(rf"\b{re.escape(function)}\(", line.split("\t")[0]):
                return int(line.split("\t")[1])
    return None


def _frame(name: str, frame: Optional[int]) -> str:
    return f"{name} {frame} B" if frame is not None else f"{name} inlined (no frame of its own)"


def eigen_include() -> str:
    """EIGEN3_INCLUDE_DIR if set, else the cmeel-eigen wheel's headers (a dependency of quadsmc),
    else nothing (CMake then looks in the system's include folders, libeigen3-dev)."""
    if os.environ.get("EIGEN3_INCLUDE_DIR"):
        return os.environ["EIGEN3_INCLUDE_DIR"]
    try:
        prefix = run([sys.executable, "-m", "cmeel", "cmake"]).stdout.strip().split(os.pathsep)[0]
    except (OSError, subprocess.CalledProcessError):
        return ""
    inc = Path(prefix) / "include" / "eigen3"
    return str(inc) if (inc / "Eigen" / "Core").exists() else ""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build-embedded", help="build folder (default: %(default)s)")
    ap.add_argument("--json", help="also write the report as JSON")
    ap.add_argument("--seconds", type=float, default=2.0, help="length of the recorded input (default: %(default)s)")
    args = ap.parse_args()
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing:
        print(f"embedded: missing {', '.join(missing)}: apt-get install gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib "
              "libnewlib-arm-none-eabi qemu-system-arm libeigen3-dev", file=sys.stderr)
        return 2
    build = Path(args.build).resolve()
    inputs = build / "inputs"
    run([sys.executable, str(HERE / "make_inputs.py"), str(inputs), "--seconds", str(args.seconds)])
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    eigen_dir = eigen_include()
    eigen = [f"-DEIGEN3_INCLUDE_DIR={eigen_dir}"] if eigen_dir else []
    run(["cmake", "-S", str(HERE), "-B", str(build / "m4"), *gen, *eigen,
         f"-DCMAKE_TOOLCHAIN_FILE={HERE / 'cortex-m4.cmake'}", f"-DQUADSMC_INPUTS_DIR={inputs}"])
    run(["cmake", "--build", str(build / "m4")])
    run(["cmake", "-S", str(HERE / "host"), "-B", str(build / "host"), *gen, *eigen, f"-DQUADSMC_INPUTS_DIR={inputs}"])
    run(["cmake", "--build", str(build / "host")])

    capi = subprocess.run([str(build / "host" / "test_c_api")], text=True, capture_output=True)
    out_file = build / "firmware.out"
    out_file.unlink(missing_ok=True)
    qemu = subprocess.run(["qemu-system-arm", "-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic", "-monitor", "none",
                           "-serial", "none", "-chardev", f"file,id=semi,path={out_file}",
                           "-semihosting-config", "enable=on,target=native,chardev=semi", "-icount", "shift=0",
                           "-kernel", str(build / "m4" / "firmware.elf")], text=True, capture_output=True, timeout=600)
    qemu.stdout = out_file.read_text() if out_file.exists() else ""
    host_f = run([str(build / "host" / "host_float")])
    host_d = run([str(build / "host" / "host_double")])
    target, stats, other = parse(qemu.stdout)
    hostf, _, hostf_other = parse(host_f.stdout)
    hostd, _, _ = parse(host_d.stdout)

    cal = dict(p.split("=") for p in other.get("CALIBRATION", "").split())
    per_tick = int(cal["instructions"]) / int(cal["ticks"]) if cal.get("ticks") else float("nan")
    base = sizes(build / "m4" / "footprint_none.elf")
    footprint = {}
    for piece in ("gftsmc", "ntsmc", "smc", "pid", "stsmc", "all", "gftsmc_only", "c_api", "estimator"):
        s = sizes(build / "m4" / f"footprint_{piece}.elf")
        footprint[piece] = {"text": s[0] - base[0], "data": s[1] - base[1], "bss": s[2] - base[2],
                            "soft_double": soft_double_routines(build / "m4" / f"footprint_{piece}.elf")}
    report = {
        "qemu_exit": qemu.returncode, "firmware_done": other.get("DONE"), "config_error": other.get("CONFIG_ERROR"),
        "c_api_test": capi.stdout.strip().splitlines()[-1] if capi.stdout.strip() else capi.stderr, "c_api_exit": capi.returncode,
        "calibration_instructions_per_tick": per_tick, "footprint_bytes": footprint,
        "stack_frame_quadsmc_update": stack_usage(build / "m4", "quadsmc_update"),
        "stack_frame_controller_update": stack_usage(build / "m4", "Controller<T>::update"),
        "laws": {},
        "estimator": estimator_report(other, hostf_other, per_tick),
    }
    for law in LAWS:
        st = stats.get(law, {})
        n = max(st.get("updates", 0) - st.get("failed", 0), 1)
        report["laws"][law] = {
            "updates": st.get("updates"), "failed": st.get("failed"), "heap_bytes_during_updates": st.get("heap"),
            "stack_bytes": st.get("stack"),
            "instructions_per_update": st.get("ticks", 0) * per_tick / n,
            "instructions_worst_update": st.get("ticks_max", 0) * per_tick,
            "target_vs_host_float": largest_difference(target[law], hostf[law]),
            "target_vs_host_double": largest_difference(target[law], hostd[law]),
            "host_float_vs_host_double": largest_difference(hostf[law], hostd[law]),
        }
    text = json.dumps(report, indent=2)
    if args.json:
        Path(args.json).write_text(text)
    print_report(report)
    ok = (qemu.returncode == 0 and other.get("DONE") == "ok" and capi.returncode == 0 and report["estimator"].get("ok", False) and
          all(report["laws"][k]["failed"] == 0 and report["laws"][k]["heap_bytes_during_updates"] == 0 and
              all(report["laws"][k]["target_vs_host_float"][f"U{i}_relative"] <= TOL_TARGET_HOST[i - 1] and
                  report["laws"][k]["target_vs_host_double"][f"U{i}_relative"] <= TOL_FLOAT_DOUBLE[i - 1] for i in range(1, 5))
              for k in LAWS))
    if not ok:
        print("embedded: FAILED (see above)", file=sys.stderr)
        print(qemu.stderr[-2000:], file=sys.stderr)
    return 0 if ok else 1


def print_report(r: dict) -> None:
    print(f"firmware under QEMU mps2-an386: exit {r['qemu_exit']}, {r['firmware_done']}; C API host test: {r['c_api_test']}")
    print(f"invalid configuration on target: {r['config_error']}")
    print(f"calibration: {r['calibration_instructions_per_tick']:.2f} instructions per SysTick tick (-icount shift=0)")
    print("\nfootprint (bytes over the start-up baseline, arm-none-eabi-gcc -Os, Cortex-M4F):")
    print(f"  {'piece':<44}{'.text':>8}{'.data':>8}{'.bss':>8}  software double")
    names = {"gftsmc": "GFTSMC law (3 channels)", "ntsmc": "NTSMC law", "smc": "SMC law", "pid": "PID law",
             "mellinger": "Mellinger law", "se3": "SE(3) law", "indi": "INDI law", "l1": "L1-adaptive law",
             "stsmc": "STSMC law", "all": "Controller::update, every law",
             "gftsmc_only": "Controller::update, QUADSMC_LAWS=1 (GFTSMC)", "c_api": "C API: create/validate + update",
             "estimator": "C API state estimator (ESKF)"}
    for k, v in r["footprint_bytes"].items():
        soft = f"{len(v['soft_double'])} routines" if v["soft_double"] else "none"
        print(f"  {names[k]:<44}{v['text']:>8}{v['data']:>8}{v['bss']:>8}  {soft}")
    print(f"\nstack: own frames (-fstack-usage) {_frame('quadsmc_update', r['stack_frame_quadsmc_update'])}, "
          f"{_frame('Controller::update', r['stack_frame_controller_update'])}; whole update with its callees, "
          "measured by painting:")
    print(f"  {'law':<8}{'stack B':>9}{'instr/update':>14}{'worst':>9}{'target-host f32':>17}{'target-f64':>12}{'f32-f64':>10}")
    for law, v in r["laws"].items():
        th = max(v["target_vs_host_float"][f"U{i}_relative"] for i in range(1, 5))
        td = max(v["target_vs_host_double"][f"U{i}_relative"] for i in range(1, 5))
        fd = max(v["host_float_vs_host_double"][f"U{i}_relative"] for i in range(1, 5))
        print(f"  {law:<8}{v['stack_bytes']:>9}{v['instructions_per_update']:>14.0f}{v['instructions_worst_update']:>9.0f}"
              f"{th:>17.2e}{td:>12.2e}{fd:>10.2e}")
    print("  (differences: largest |ΔU| over the replay relative to the largest |U| of that input)")
    e = r.get("estimator", {})
    if "instructions_per_imu_update" in e:
        print(f"\nstate estimator (ESKF, BMI088 at 1 kHz, motion capture 10 ms late at 100 Hz, {e['imu_updates']} IMU samples): "
              f"{e['instructions_per_imu_update']:.0f} instructions per IMU update (worst {e['instructions_worst_imu_update']:.0f}), "
              f"{e['instructions_per_fusion']:.0f} per fusion (worst {e['instructions_worst_fusion']:.0f}); stack {e['stack_bytes']} B, "
              f"heap {e['heap_bytes']} B; final position target vs host float {e['target_vs_host_float_m']:.2g} m")
    else:
        print(f"\nstate estimator: {e.get('error')}")


if __name__ == "__main__":
    sys.exit(main())
