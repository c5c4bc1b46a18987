"""The target in the loop (docs/embedding.md, "In the loop"): the Cortex-M4F firmware flies the
simulated vehicle under QEMU, in lock-step with the host's plant, and is compared with the same
loop on the host in float and with quadsmc.simulate in double.

    python embedded/closed_loop.py [--seconds 10] [--laws gftsmc,ntsmc,smc,pid] [--json FILE] [--sensors]

The host integrates quadsmc's rigid-body plant (quadsmc.plant_step, double, dt = 1e-4 s, the
paper's step) and, every `--control-every` steps (10: a 1 kHz flight controller), sends the
flight stack's view — position, velocity, attitude quaternion, body rates — with the reference
sample, the previous command's net rotor speed and the control period to the firmware over its
UART (QEMU's -serial); the firmware runs quadsmc_update (the C API, float) and answers with the
status and U1..U4. A non-zero status makes the host hold the last command (and count it); a
firmware that does not answer within --timeout seconds stops the run with a clear error.
Needs the ARM toolchain and QEMU of embedded/run.py and an installed quadsmc.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import select
import shutil
import statistics
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import run as firmware  # noqa: E402  (embedded/run.py: the build helpers)

LAWS = ("gftsmc", "ntsmc", "smc", "pid", "stsmc", "mellinger", "se3", "indi", "l1")
KIND_NUMBERS = {"gftsmc": 0, "ntsmc": 1, "smc": 2, "pid": 3, "stsmc": 4, "mellinger": 6, "se3": 7, "indi": 8, "l1": 9}  # quadsmc_law_kind
CLOCK_HZ = 168e6  # an STM32F4-class Cortex-M4F
STATUS = {0: "ok", 1: "invalid config", 2: "invalid argument", 3: "invalid input", 4: "not a unit quaternion",
          5: "near the Euler singularity", 6: "non-finite command"}


class FirmwareError(RuntimeError):
    pass


def hex_float(x: float) -> str:
    return struct.pack(">f", x).hex()


def from_hex(h: str) -> float:
    return struct.unpack(">f", bytes.fromhex(h))[0]


class Link:
    """One firmware process (QEMU running loop.elf, or the host build loop_host) and its
    request/answer line protocol (embedded/loop.c), with a bound on each answer."""

    def __init__(self, cmd: Sequence[str], timeout: float = 10.0, name: str = ""):
        self.name, self.timeout = name or cmd[0], timeout
        self.proc = subprocess.Popen(list(cmd), stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self._buf = b""

    def request(self, line: str) -> str:
        try:
            self.proc.stdin.write((line + "\n").encode())
            self.proc.stdin.flush()
        except BrokenPipeError:
            raise FirmwareError(f"{self.name}: the firmware has stopped (exit {self.proc.poll()})") from None
        deadline = time.monotonic() + self.timeout
        fd = self.proc.stdout.fileno()
        while b"\n" not in self._buf:
            left = deadline - time.monotonic()
            ready = select.select([fd], [], [], max(0.0, left))[0] if left > 0 else []
            if not ready:
                raise FirmwareError(f"{self.name}: no answer within {self.timeout:g} s to {line[:40]!r}")
            chunk = os.read(fd, 65536)
            if not chunk:
                raise FirmwareError(f"{self.name}: the firmware closed its output (exit {self.proc.poll()})")
            self._buf += chunk
        answer, self._buf = self._buf.split(b"\n", 1)
        return answer.decode().strip()

    def close(self) -> str:
        out = ""
        try:
            out = self.request("Q")
        except FirmwareError:
            pass
        try:
            self.proc.stdin.close()
            self.proc.wait(timeout=5)
        except (subprocess.TimeoutExpired, BrokenPipeError):
            self.proc.kill()
        return out


def qemu_link(elf: Path, semi_out: Path, timeout: float) -> Link:
    return Link(["qemu-system-arm", "-machine", "mps2-an386", "-cpu", "cortex-m4", "-display", "none", "-monitor", "none",
                 "-serial", "stdio", "-chardev", f"file,id=semi,path={semi_out}",
                 "-semihosting-config", "enable=on,target=native,chardev=semi", "-icount", "shift=0", "-kernel", str(elf)],
                timeout, "QEMU mps2-an386")


def build(build_dir: Path) -> Dict[str, Path]:
    """The closed-loop firmware and its host build (only those targets)."""
    missing = [t for t in firmware.TOOLS if shutil.which(t) is None]
    if missing:
        raise SystemExit(f"closed loop: missing {', '.join(missing)} (see embedded/run.py)")
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    eigen_dir = firmware.eigen_include()
    eigen = [f"-DEIGEN3_INCLUDE_DIR={eigen_dir}"] if eigen_dir else []
    firmware.run(["cmake", "-S", str(HERE), "-B", str(build_dir / "m4"), *gen, *eigen,
                  f"-DCMAKE_TOOLCHAIN_FILE={HERE / 'cortex-m4.cmake'}"])
    firmware.run(["cmake", "--build", str(build_dir / "m4"), "--target", "loop.elf"])
    firmware.run(["cmake", "-S", str(HERE / "host"), "-B", str(build_dir / "host"), *gen, *eigen])
    firmware.run(["cmake", "--build", str(build_dir / "host"), "--target", "loop_host"])
    return {"elf": build_dir / "m4" / "loop.elf", "host": build_dir / "host" / "loop_host"}


def scenario(seconds: float):
    import quadsmc as q

    sc = q.Scenario.paper().replace(plant="rigid_body", duration=seconds)
    # a run shorter than the paper's still meets its wind: from half-way, at most from 5 s
    return sc.replace(disturbance=sc.disturbance.replace(t_on=min(sc.disturbance.t_on, seconds / 2)))


def sensed_stack(control_every: int, dt: float):
    """The Crazyflie-like stack of the sensed loop (docs/theory.md#stacks) with both loops at the
    host's control rate and no computation delay: the firmware's C API estimator is
    quadsmc_estimator_config_default, the preset's BMI088 and motion capture 10 ms late."""
    import quadsmc as q

    rate = 1.0 / (control_every * dt)
    return q.FlightStack.preset("crazyflie").replace(attitude_rate=rate, position_rate=rate, computation_delay=0.0)


def fly(link: Link, kind: str, sc, control_every: int, faults: Optional[Dict[int, str]] = None) -> Dict:
    """The paper scenario (rigid body, wind on) with the firmware closing the loop. `faults` maps
    a control sample to a fault to send instead of the true state ("nan", "quaternion", "tilt").
    With a sensed stack (sc.stack.estimated), the firmware gets what the vehicle's sensors give
    instead of the true state: every IMU sample of quadsmc.Sensors (the models simulate() uses),
    and each motion-capture sample once its latency has passed; it estimates the state with the
    C API's estimator and controls on that estimate."""
    import quadsmc as q

    answer = link.request(f"C {KIND_NUMBERS[kind]}")
    if answer != "OK":
        raise FirmwareError(f"{link.name}: {answer}")
    sensed = sc.stack.estimated
    if sensed:
        stack = sc.stack
        sensors = q.Sensors(stack, sc.dt, "rigid_body", sc.vehicle.gravity)
        imu_every = round(1.0 / (stack.imu.rate * sc.dt))
        source_every = round(stack.imu.rate / stack.position_sensor.rate)
        latency = round(stack.position_sensor.latency * stack.imu.rate)
        if imu_every != control_every:
            raise SystemExit("the sensed loop runs the IMU at the control rate (--control-every 10 with the 1 kHz IMU)")
        x0 = np.asarray(sc.initial_state, dtype=float)
        start = sensors.initial_estimate(x0)
        answer = link.request("K " + " ".join(hex_float(v) for v in [*start["position"], *start["velocity"], *start["quaternion"]]))
        if answer != "OK":
            raise FirmwareError(f"{link.name}: {answer}")
        in_flight: List = []
        imu_ticks: List[int] = []
    dt, n = sc.dt, sc.steps
    x = np.asarray(sc.initial_state, dtype=float)
    U = np.zeros(4)
    Wr = 0.0
    positions = np.empty((n + 1, 3))
    errors = np.empty((n + 1, 4))
    ticks: List[int] = []
    statuses: Dict[str, int] = {}
    events = []
    for k in range(n + 1):
        t = k * dt
        ref = sc.reference.evaluate(t)
        if k % control_every == 0 and sensed:
            tick = k // control_every
            if tick == 0:
                sensors.start(x)
            else:
                gyro, accel = sensors.imu(tick, x)
                answer = link.request("I " + " ".join(hex_float(v) for v in [*gyro, *accel]))
                if not answer.startswith("I 0 "):
                    raise FirmwareError(f"{link.name}: IMU sample refused: {answer!r} at t = {t:g} s")
                imu_ticks.append(int(answer.split()[2]))
            if tick % source_every == 0:
                in_flight.append((tick, sensors.position(tick, x)["position"]))
            while in_flight and in_flight[0][0] + latency == tick:
                answer = link.request("M " + " ".join(hex_float(v) for v in in_flight.pop(0)[1]))
                if not answer.startswith("M 0 "):
                    raise FirmwareError(f"{link.name}: position sample refused: {answer!r} at t = {t:g} s")
            vals = [*ref["position"], *ref["velocity"], *ref["acceleration"], ref["yaw"], ref["yaw_rate"],
                    ref["yaw_acceleration"], Wr, dt * control_every]
            answer = link.request("P " + " ".join(hex_float(v) for v in vals))
            parts = answer.split()
            if len(parts) != 7 or parts[0] != "R" or parts[1] != "0":
                raise FirmwareError(f"{link.name}: unexpected answer {answer!r} at t = {t:g} s")
            ticks.append(int(parts[6]))
            U = np.array([from_hex(h) for h in parts[2:6]], dtype=float)
            Wr = float(q.omega_r(q.mix(U, sc.vehicle)))
        elif k % control_every == 0:
            quat = q.quaternion_from_euler(*x[3:6])
            state = [*x[0:3], *x[6:9], *quat, *x[9:12]]
            fault = (faults or {}).get(k // control_every)
            if fault == "nan":
                state[0] = math.nan
            elif fault == "quaternion":
                state[6:10] = [1.1 * v for v in quat]
            elif fault == "tilt":
                tilted = q.quaternion_from_euler(x[3], 1.56, x[5])
                state[6:10] = list(tilted)
            vals = state + [*ref["position"], *ref["velocity"], *ref["acceleration"], ref["yaw"], ref["yaw_rate"],
                            ref["yaw_acceleration"], Wr, dt * control_every]
            answer = link.request("S " + " ".join(hex_float(v) for v in vals))
            parts = answer.split()
            if len(parts) != 7 or parts[0] != "R":
                raise FirmwareError(f"{link.name}: unexpected answer {answer!r} at t = {t:g} s")
            status = int(parts[1])
            ticks.append(int(parts[6]))
            if status == 0:
                U = np.array([from_hex(h) for h in parts[2:6]], dtype=float)
                Wr = float(q.omega_r(q.mix(U, sc.vehicle)))
            else:  # the documented reaction: hold the last command
                statuses[STATUS.get(status, str(status))] = statuses.get(STATUS.get(status, str(status)), 0) + 1
                events.append((t, STATUS.get(status, str(status))))
        positions[k] = x[0:3]
        errors[k, :3] = x[0:3] - ref["position"]
        errors[k, 3] = (x[5] - ref["yaw"] + math.pi) % (2 * math.pi) - math.pi
        if k == n:
            break
        x = q.plant_step(x, U, q.omega_r(q.mix(U, sc.vehicle)), sc.disturbance.evaluate(t), sc.vehicle, "rigid_body", dt)
        if not np.all(np.isfinite(x)) or abs(x[4]) > 1.5:
            raise FirmwareError(f"{link.name}: the vehicle left the bounds at t = {t:g} s with law {kind}")
    return {"positions": positions, "errors": errors, "ticks": ticks, "faults": statuses, "events": events,
            "imu_ticks": imu_ticks if sensed else []}


def compare(kind: str, paths: Dict[str, Path], seconds: float, control_every: int, timeout: float, build_dir: Path,
            sensed: bool = False) -> Dict:
    """The firmware, the host float build and quadsmc.simulate (double) on the same run; `sensed`:
    the firmware gets sensor samples and estimates the state (sensed_stack), and simulate flies
    the same stack with the same sensor noise."""
    import quadsmc as q
    from quadsmc.objectives import series_metrics

    sc = scenario(seconds)
    if sensed:
        sc = sc.replace(stack=sensed_stack(control_every, sc.dt))
    t = np.arange(sc.steps + 1) * sc.dt
    ref = q.simulate(sc.replace(control_every=control_every), q.default_controller(kind), log_every=1, engine="scalar")
    double = {"positions": ref.state[:, :3], "errors": ref.error}
    semi = build_dir / f"semihost_{kind}.out"
    target_link = qemu_link(paths["elf"], semi, timeout)
    target = fly(target_link, kind, sc, control_every)
    end = target_link.close()
    host_link = Link([str(paths["host"])], timeout, "host float")
    host = fly(host_link, kind, sc, control_every)
    host_link.close()
    calib = semi.read_text() if semi.exists() else ""
    m = [int(v.split("=")[1]) for v in calib.split() if "=" in v]
    per_tick = m[0] / m[1] if len(m) == 2 and m[1] else float("nan")  # instructions per SysTick tick
    instr = [tk * per_tick for tk in target["ticks"]]
    imu_instr = [tk * per_tick for tk in target["imu_ticks"]]
    stats = dict(p.split("=") for p in end.split()[1:]) if end.startswith("E") else {}
    dist = lambda a, b: float(np.max(np.linalg.norm(a["positions"] - b["positions"], axis=1)))  # noqa: E731
    return {
        "law": kind, "seconds": seconds, "control_rate_hz": 1.0 / (sc.dt * control_every),
        "max_position_difference_m": {"target_vs_double": dist(target, double), "host_float_vs_double": dist(host, double),
                                      "target_vs_host_float": dist(target, host)},
        "metrics": {"target": series_metrics(t, target["errors"], sc.disturbance.t_on),
                    "host_float": series_metrics(t, host["errors"], sc.disturbance.t_on),
                    "double": series_metrics(t, double["errors"], sc.disturbance.t_on)},
        "instructions_per_update": {"median": statistics.median(instr), "worst": max(instr), "updates": len(instr)},
        "worst_time_at_168MHz_us": max(instr) / CLOCK_HZ * 1e6,
        "budget_share_at_control_rate": max(instr) / CLOCK_HZ / (sc.dt * control_every),
        "stack_bytes": int(stats.get("stack", -1)), "heap_bytes": int(stats.get("heap", -1)),
        "faults": target["faults"], "sensed": sensed,
        "instructions_per_imu_update": {"median": statistics.median(imu_instr), "worst": max(imu_instr),
                                        "updates": len(imu_instr)} if imu_instr else None,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build-embedded", help="build folder (default: %(default)s)")
    ap.add_argument("--seconds", type=float, default=10.0, help="length of the run (default: the paper's 10 s)")
    ap.add_argument("--laws", default=",".join(LAWS))
    ap.add_argument("--control-every", type=int, default=10, help="plant steps per control update (default: %(default)s, 1 kHz)")
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for each answer (default: %(default)s)")
    ap.add_argument("--json", help="also write the report as JSON")
    ap.add_argument("--sensors", action="store_true",
                    help="feed the firmware IMU and motion-capture samples (the Crazyflie-like stack) instead of the true state")
    args = ap.parse_args(argv)
    build_dir = Path(args.build).resolve()
    paths = build(build_dir)
    reports = []
    t0 = time.perf_counter()
    for kind in args.laws.split(","):
        r = compare(kind, paths, args.seconds, args.control_every, args.timeout, build_dir, sensed=args.sensors)
        reports.append(r)
        d, mt = r["max_position_difference_m"], r["metrics"]
        ip = r["instructions_per_update"]
        print(f"{kind}: {r['seconds']:g} s at {r['control_rate_hz']:.0f} Hz; largest position difference target-double "
              f"{d['target_vs_double']:.3g} m, host float-double {d['host_float_vs_double']:.3g} m, target-host float "
              f"{d['target_vs_host_float']:.3g} m")
        for who in ("target", "host_float", "double"):
            m = mt[who]
            print(f"  {who:<10} settling x {m['settling_x']:.4g} y {m['settling_y']:.4g} z {m['settling_z']:.4g} "
                  f"yaw {m['settling_yaw']:.4g} s; max error after the wind {m['max_error'] * 1e3:.3f} mm")
        print(f"  on target: {ip['median']:.0f} instructions per update (median), {ip['worst']:.0f} worst, over "
              f"{ip['updates']} updates; >= {r['worst_time_at_168MHz_us']:.1f} us at 168 MHz "
              f"({100 * r['budget_share_at_control_rate']:.1f} % of the {1e3 / r['control_rate_hz']:g} ms period); "
              f"stack {r['stack_bytes']} B, heap {r['heap_bytes']} B; refused updates {r['faults'] or 'none'}")
        if r["instructions_per_imu_update"]:
            ii = r["instructions_per_imu_update"]
            print(f"  estimator on target: {ii['median']:.0f} instructions per IMU update (median), {ii['worst']:.0f} worst")
    print(f"closed loop: {time.perf_counter() - t0:.0f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(reports, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
