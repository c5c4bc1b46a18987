"""quadsmc benchmark suite: one entry point that prints a table of medians and min-max
over repeated runs, each figure measured in the same run as its baseline, and writes JSON.

    python benchmarks/run.py [--repeat 7] [--json benchmarks-out.json] [--skip-cpp] [--skip-rotorpy] [--mc-draws 1000]

Figures: C++ ns per closed-loop step, portable and AVX2 builds, and the batch engine's ns per
vehicle-step per pack width (Google Benchmark, when libbenchmark-dev and CMake are available),
Python simulate() and compare(), the plain-NumPy per-step baseline
(benchmarks/baselines/numpy_loop.py), RotorPy (optional `bench` extra) at its default rate and
at 1 kHz and in its batched torch mode (with torch, torchdiffeq and roma), the FMU per doStep
under fmpy, the study engines (scalar and each SIMD batch path, in vehicle-steps per second on
one and two workers; and on the Crazyflie-like flight stack against the ideal loop), the wall time of a Monte Carlo of all four controllers, peak resident
memory and result bytes.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import quadsmc as q

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def stats(xs):
    return {"median": statistics.median(xs), "min": min(xs), "max": max(xs), "n": len(xs)}


def timed(fn, repeat):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def row(name, s, unit, scale=1.0):
    print(f"{name:<52} {s['median'] * scale:>11.4g} {s['min'] * scale:>11.4g} {s['max'] * scale:>11.4g}  {unit}")


def cpp_benchmarks(repeat):
    cmake = shutil.which("cmake")
    if not cmake:
        return None, "cmake not found"
    build = Path(tempfile.mkdtemp(prefix="quadsmc-bench-"))
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    cfg = subprocess.run([cmake, "-S", str(HERE / "cpp"), "-B", str(build), *gen, "-DCMAKE_BUILD_TYPE=Release",
                          f"-DCMAKE_PREFIX_PATH={q.cmake_prefix()}"], capture_output=True, text=True)
    if cfg.returncode != 0:
        return None, "Google Benchmark not found (apt-get install libbenchmark-dev)"
    subprocess.run([cmake, "--build", str(build)], check=True, capture_output=True)
    res = {}
    # bench_step: portable build; bench_step_avx2 (where built): AVX2 + libmvec, channel packs
    for exe, tag in (("bench_step", ""), ("bench_step_avx2", " [avx2 packs]")):
        if not (build / exe).exists():
            continue
        out = subprocess.run([str(build / exe), "--benchmark_format=json", f"--benchmark_repetitions={repeat}",
                              "--benchmark_min_time=0.1"], capture_output=True, text=True, check=True)
        for b in json.loads(out.stdout)["benchmarks"]:
            if b.get("run_type") != "iteration":
                continue
            key = b["run_name"] + " " + b.get("label", "") + tag
            res.setdefault(key, []).append(b["cpu_time"])  # ns
    # bench_batch_<isa> (where built): the batch engine, ns per vehicle-step of a pack of paper runs
    for isa in ("sse2", "avx2", "avx512"):
        exe = build / f"bench_batch_{isa}"
        if not exe.exists():
            continue
        out = subprocess.run([str(exe), "--benchmark_format=json", f"--benchmark_repetitions={max(2, repeat // 2)}",
                              "--benchmark_min_time=0.3"], capture_output=True, text=True, check=True)
        for b in json.loads(out.stdout)["benchmarks"]:
            if b.get("run_type") != "iteration":
                continue
            key = f"batch engine {isa}, {b.get('label', '')}, per vehicle-step"
            res.setdefault(key, []).append(b["per_vehicle_step"] * 1e9)  # s -> ns
    return {k: stats(v) for k, v in res.items()}, ""


def numpy_baseline(repeat, steps=2000):
    from baselines import numpy_loop

    ctl = q.default_controller("gftsmc")
    if ctl.position.reaching != "paper" or ctl.attitude.reaching != "paper":
        raise ValueError("the NumPy baseline writes the paper reaching law only")
    pos = {k: np.asarray(v, float) for k, v in ctl.position.to_dict().items() if k != "reaching"}
    att = {k: np.asarray(v, float) for k, v in ctl.attitude.to_dict().items() if k != "reaching"}
    p = q.QuadParams().to_dict()
    sc = q.Scenario.paper()
    dist = sc.disturbance.evaluate
    times = timed(lambda: numpy_loop.run(steps, sc.dt, pos, att, p, dist), repeat)
    x = numpy_loop.run(steps, sc.dt, pos, att, p, dist)
    ref = q.simulate(sc.replace(duration=steps * sc.dt), ctl, log_every=steps).state[-1]
    return stats([t / steps for t in times]), float(np.max(np.abs(x - ref)))


def rotorpy_baseline(repeat, t_final=2.0):
    try:
        from rotorpy.controllers.quadrotor_control import SE3Control
        from rotorpy.environments import Environment
        from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
        from rotorpy.vehicles.crazyflie_params import quad_params
        from rotorpy.vehicles.multirotor import Multirotor
    except Exception as e:  # the optional `bench` extra
        return None, f"RotorPy not installed ({type(e).__name__}); pip install '.[bench]'"
    out = {}
    for label, rate in (("default rate (100 Hz)", 100), ("1 kHz", 1000)):
        def run():
            env = Environment(vehicle=Multirotor(quad_params), controller=SE3Control(quad_params),
                              trajectory=ThreeDCircularTraj(), sim_rate=rate)
            env.run(t_final=t_final, plot=False, animate_bool=False, verbose=False)
        times = timed(run, repeat)
        out[label] = {"per_step": stats([t / (t_final * rate) for t in times]),
                      "per_simulated_second": stats([t / t_final for t in times]), "rate": rate}
    return out, ""


def rotorpy_adapter(repeat, calls=5000, t_final=1.0, rate=1000):
    """Our controllers inside RotorPy (quadsmc.rotorpy) against RotorPy's own SE3Control: one
    controller update alone, and one simulated step of the whole Environment (Hummingbird, aero on)."""
    try:
        from rotorpy.vehicles.hummingbird_params import quad_params

        from quadsmc import rotorpy as qr
    except Exception as e:
        return None, f"RotorPy not installed ({type(e).__name__}); pip install '.[rotorpy]'"
    traj = qr.ReferenceTrajectory()
    state = {"x": np.array([0.01, 0.98, 0.02]), "v": np.array([0.9, -0.1, 0.5]), "q": np.array([0.01, -0.02, 0.24, 0.97]),
             "w": np.array([0.1, -0.2, 0.05]), "wind": np.zeros(3), "rotor_speeds": np.full(4, 470.0)}
    state["q"] /= np.linalg.norm(state["q"])
    flat = traj.update(0.3)
    out = {}
    for name, make in (("quadsmc GFTSMC", lambda: qr.QuadsmcController("gftsmc", quad_params, rate)),
                       ("RotorPy SE3Control", lambda: qr.se3_controller(quad_params))):
        ctl = make()

        def updates():
            for k in range(calls):
                ctl.update(1e-3 * k, state, flat)
        out[f"{name}: update"] = stats([t / calls for t in timed(updates, repeat)])
        kind = "gftsmc" if name.startswith("quadsmc") else "se3"
        out[f"{name}: RotorPy step"] = stats([t / (t_final * rate) for t in timed(
            lambda: qr.run(kind, quad_params, aero=True, t_final=t_final, rate=rate), max(1, repeat // 2))])
    return out, ""


def rotorpy_batched(repeat, n_drones=1000, steps=50, rate=100):
    """RotorPy's batched mode (PyTorch on the CPU, fixed-step RK4): n_drones Crazyflies under its
    batched SE(3) controller on a circle, stepped `steps` times at `rate` Hz. Returns vehicle-steps
    per second. Its model is richer than ours (quaternions, rotor speeds as states, aerodynamic
    drag), so this compares engines, not models. Needs `pip install rotorpy torch torchdiffeq roma`."""
    try:
        import roma  # noqa: F401  (RotorPy's batched classes need these two but do not declare them)
        import torch
        import torchdiffeq  # noqa: F401
        from rotorpy.controllers.quadrotor_control import BatchedSE3Control
        from rotorpy.vehicles.crazyflie_params import quad_params
        from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams
    except Exception as e:  # torch and rotorpy are optional
        return None, f"RotorPy's batched mode needs rotorpy, torch, torchdiffeq and roma ({type(e).__name__}: {e})"
    dev = torch.device("cpu")
    torch.set_num_threads(2)  # the two cores our engines use
    params = BatchedMultirotorParams([quad_params] * n_drones, n_drones, dev)
    hover = 1788.53  # rad/s, RotorPy's Crazyflie hover speed
    z = lambda *shape: torch.zeros(n_drones, *shape, dtype=torch.double, device=dev)
    dt = 1.0 / rate

    def run():
        state = {"x": z(3), "v": z(3), "q": torch.tensor([0, 0, 0, 1], dtype=torch.double).repeat(n_drones, 1),
                 "w": z(3), "wind": z(3), "rotor_speeds": torch.full((n_drones, 4), hover, dtype=torch.double)}
        vehicle = BatchedMultirotor(params, n_drones, state, dev, integrator="rk4")
        controller = BatchedSE3Control(params, n_drones, dev)
        for k in range(steps):
            t = k * dt
            c, s = np.cos(t), np.sin(t)
            rep = lambda v: torch.tensor(v, dtype=torch.double).repeat(n_drones, 1)
            flat = {"x": rep([s, c, 0.5 * t]), "x_dot": rep([c, -s, 0.5]), "x_ddot": rep([-s, -c, 0.0]),
                    "x_dddot": rep([-c, s, 0.0]), "x_ddddot": rep([s, c, 0.0]),
                    "yaw": torch.full((n_drones,), 0.5, dtype=torch.double), "yaw_dot": torch.zeros(n_drones, dtype=torch.double),
                    "yaw_ddot": torch.zeros(n_drones, dtype=torch.double)}
            control = controller.update(t, state, flat)
            state = vehicle.step(state, control, dt)
        return state

    with torch.no_grad():
        final = run()  # warm-up, and a sanity check that it flew
        ok = bool(torch.isfinite(final["x"]).all())
        times = timed(run, repeat)
    return {"vehicle_steps_per_s": stats([n_drones * steps / t / 1e6 for t in times]), "drones": n_drones, "steps": steps,
            "finite": ok, "torch": torch.__version__}, ""


def peak_rss_mb(code):
    """Peak resident memory of a fresh process running `code` (VmHWM: unlike ru_maxrss it is not
    inherited from the parent across fork and exec)."""
    probe = "\nprint([l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1])"
    proc = subprocess.run([sys.executable, "-c", code + probe], capture_output=True, text=True, check=True)
    return int(proc.stdout.strip().splitlines()[-1]) / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json", default="benchmarks-out.json")
    ap.add_argument("--skip-cpp", action="store_true")
    ap.add_argument("--skip-rotorpy", action="store_true")
    ap.add_argument("--mc-draws", type=int, default=1000, help="draws of the timed Monte Carlo (default: %(default)s)")
    args = ap.parse_args()
    report = {"machine": {"python": platform.python_version(), "cpu_count": os.cpu_count(), "platform": platform.platform()}}
    sc = q.Scenario.paper()
    steps = sc.steps
    print(f"quadsmc {q.__version__} benchmarks, {args.repeat} repeats: median, min, max")
    print(f"{'figure':<52} {'median':>11} {'min':>11} {'max':>11}  unit")

    if not args.skip_cpp:
        cpp, why = cpp_benchmarks(args.repeat)
        report["cpp_ns"] = cpp
        if cpp is None:
            print(f"C++ step cost: skipped ({why})")
        else:
            for k, s in cpp.items():
                row("C++ " + k, s, "ns")

    ctl = q.default_controller("gftsmc")
    sim = stats(timed(lambda: q.simulate(sc, ctl), args.repeat))
    sim_metrics = stats(timed(lambda: q.simulate(sc, ctl, log_every=steps), args.repeat))
    sim_scalar = stats(timed(lambda: q.simulate(sc, ctl, log_every=steps, engine="scalar"), args.repeat))
    cmp_ = stats(timed(lambda: q.compare(sc), args.repeat))
    row("simulate() paper scenario, every sample logged", sim, "ms", 1e3)
    row(f"simulate() paper scenario, metrics only ({q.engine(single_run=True)})", sim_metrics, "ms", 1e3)
    row("simulate() paper scenario, metrics only (scalar)", sim_scalar, "ms", 1e3)
    row("compare() four controllers, no figures", cmp_, "ms", 1e3)
    ours_per_step = sim_metrics["median"] / steps
    row("  = per step from Python", {k: v / steps if k != "n" else v for k, v in sim_metrics.items()}, "us", 1e6)
    report["python"] = {"simulate_s": sim, "simulate_metrics_only_s": sim_metrics, "simulate_scalar_s": sim_scalar,
                        "compare_s": cmp_, "engine": q.engine(single_run=True)}

    np_step, np_dev = numpy_baseline(max(3, args.repeat // 2))
    row("NumPy per-step loop baseline, per step", np_step, "us", 1e6)
    print(f"  (baseline follows quadsmc: max state difference after 0.2 s = {np_dev:.2e}; speed-up x{np_step['median'] / ours_per_step:,.0f})")
    report["numpy_baseline"] = {"per_step_s": np_step, "max_state_difference": np_dev,
                                "speedup": np_step["median"] / ours_per_step}

    if not args.skip_rotorpy:
        rp, why = rotorpy_baseline(max(3, args.repeat // 2))
        report["rotorpy"] = rp
        if rp is None:
            print(f"RotorPy: skipped ({why})")
        else:
            ours_per_sim_second = sim_metrics["median"] / sc.duration  # at 10 kHz
            for label, r in rp.items():
                row(f"RotorPy {label}, per step", r["per_step"], "us", 1e6)
                row(f"RotorPy {label}, per simulated second", r["per_simulated_second"], "s")
                ratio_rate = r["per_simulated_second"]["median"] / (ours_per_step * r["rate"])
                print(f"  quadsmc at the same step rate ({r['rate']} Hz) is x{ratio_rate:,.0f} faster per simulated second;"
                      f" at its own 10 kHz x{r['per_simulated_second']['median'] / ours_per_sim_second:,.1f}")
                r["speedup_same_rate"] = ratio_rate

    try:
        import bench_fmu

        total, inside, n = bench_fmu.manual_loop(str(q.fmu.path("closed_loop")), 1e-3, 10.0)
        per = stats([total / n])
        loops = [bench_fmu.manual_loop(str(q.fmu.path("closed_loop")), 1e-3, 10.0) for _ in range(max(2, args.repeat // 3))]
        row("FMU doStep (1 ms, 10 RK4 steps), total per call", stats([l[0] / l[2] for l in loops]), "us", 1e6)
        row("  inside the FMU", stats([l[1] / l[2] for l in loops]), "us", 1e6)
        row("  in the importer (fmpy/ctypes)", stats([(l[0] - l[1]) / l[2] for l in loops]), "us", 1e6)
        report["fmu_per_dostep_s"] = {"total": stats([l[0] / l[2] for l in loops]), "inside": stats([l[1] / l[2] for l in loops])}
    except Exception as e:  # pragma: no cover
        print(f"FMU: skipped ({e})")

    # Study engines: vehicle-steps per second of the scalar engine and of each SIMD batch path,
    # one and two workers, on 32 paper runs (8 per controller kind, each with its own noise seed)
    kinds = ["gftsmc", "ntsmc", "smc", "pid"]
    scs = [sc.replace(disturbance=sc.disturbance.replace(seed=i)) for i in range(8) for _ in kinds]
    ctls = [q.default_controller(k) for _ in range(8) for k in kinds]
    vsteps = len(scs) * (steps + 1)
    engines = [e["name"] for e in q.engines() if e["available"]]
    report["engines"] = {}
    for name in engines:
        for workers in (1, 2):
            r = stats([vsteps / t / 1e6 for t in timed(lambda: q._core._run_batch(scs, ctls, workers, None, name),
                                                         max(2, args.repeat // 3))])
            report["engines"][f"{name}_{workers}"] = r
            row(f"engine {name}, {workers} worker(s), 4-kind mix", r, "M vehicle-steps/s")
    # Each law alone in the batch engine (docs/theory.md#geometric): 16 paper runs of one kind per engine
    # on one worker, interleaved with GFTSMC's so both see the same machine; the baselines' cost
    # per vehicle-step against GFTSMC's (goal <= x1.5)
    report["per_law"] = {}
    for name in engines:
        per = {}
        for kind in ("gftsmc", "stsmc", "mellinger", "se3", "indi", "l1"):
            one = [sc.replace(disturbance=sc.disturbance.replace(seed=i)) for i in range(16)]
            kctl = [q.default_controller(kind)] * len(one)
            per[kind] = timed(lambda: q._core._run_batch(one, kctl, 1, None, name), max(2, args.repeat // 3))
        base = statistics.median(per["gftsmc"])
        report["per_law"][name] = {}
        for kind, times in per.items():
            r = stats([16 * (steps + 1) / t / 1e6 for t in times])
            ratio = statistics.median(times) / base
            report["per_law"][name][kind] = {"vehicle_steps_per_s": r, "cost_vs_gftsmc": ratio}
            row(f"engine {name}, {kind} alone, 1 worker", r, "M vehicle-steps/s")
            if kind in ("mellinger", "se3", "indi", "l1"):
                print(f"  {name} {kind}: x{ratio:.2f} GFTSMC's cost per vehicle-step (goal <= x1.5)")
    # what a study pays per batch call beyond its runs: one 0.05 s run (500 steps) through the
    # batch runner, against the same run by simulate()
    tiny = sc.replace(duration=0.05)
    call = stats(timed(lambda: q._core._run_batch([tiny], [ctl], 2, None, "auto"), max(10, args.repeat)))
    alone = stats(timed(lambda: q.simulate(tiny, ctl, log_every=tiny.steps), max(10, args.repeat)))
    row("batch runner, one 500-step run (call overhead included)", call, "ms", 1e3)
    row("  simulate() of the same run", alone, "ms", 1e3)
    report["batch_call_s"] = {"one_short_run": call, "simulate_same_run": alone}
    for name in engines[1:]:
        per_core = report["engines"][f"{name}_1"]["median"] / report["engines"]["scalar_1"]["median"]
        print(f"  {name}: x{per_core:.2f} per core against the scalar engine (goal >= x3)")
    skipped = [f"{e['name']} ({e['detail']})" for e in q.engines() if not e["available"]]
    if skipped:
        print("  not run here: " + "; ".join(skipped))

    # The flight loop's cost (docs/theory.md#flight-loop): the same mix on the Crazyflie-like stack (loops
    # at 500/100 Hz, BMI088 at 1 kHz, motion capture, the error-state filter with its 10 ms delay
    # line) against the ideal loop, per engine on one worker, in the same run
    stacked = [s.replace(stack=q.FlightStack.preset("crazyflie").replace(seed=i)) for i, s in enumerate(scs)]
    report["flight_loop"] = {}
    for name in engines:
        ideal, flight = [], []
        for _ in range(max(2, args.repeat // 3)):  # interleaved, so both see the same machine
            ideal += timed(lambda: q._core._run_batch(scs, ctls, 1, None, name), 1)
            flight += timed(lambda: q._core._run_batch(stacked, ctls, 1, None, name), 1)
        r = stats([vsteps / t / 1e6 for t in flight])
        ratio = statistics.median(flight) / statistics.median(ideal)
        report["flight_loop"][name] = {"vehicle_steps_per_s": r, "cost_ratio": ratio}
        row(f"engine {name}, crazyflie stack, 1 worker", r, "M vehicle-steps/s")
        print(f"  {name}: x{ratio:.2f} the ideal loop's cost per vehicle-step (goal <= x1.5)")

    if not args.skip_rotorpy:
        ra, why = rotorpy_adapter(max(3, args.repeat // 2))
        report["rotorpy_adapter"] = ra
        if ra is None:
            print(f"RotorPy adapter: skipped ({why})")
        else:
            for label, st in ra.items():
                row(label, st, "us", 1e6)
            ratio = ra["quadsmc GFTSMC: update"]["median"] / ra["RotorPy SE3Control: update"]["median"]
            step = ra["quadsmc GFTSMC: RotorPy step"]["median"] / ra["RotorPy SE3Control: RotorPy step"]["median"]
            print(f"  in RotorPy: a quadsmc update costs x{ratio:.2f} an SE3Control update; a whole step x{step:.2f}")
        rb, why = rotorpy_batched(max(2, args.repeat // 3))
        report["rotorpy_batched"] = rb
        if rb is None:
            print(f"RotorPy batched: skipped ({why})")
        else:
            row(f"RotorPy batched (torch {rb['torch']}, rk4, N={rb['drones']}, 2 threads)", rb["vehicle_steps_per_s"],
                "M vehicle-steps/s")
            best = max(report["engines"][k]["median"] for k in report["engines"] if k.endswith("_2"))
            print(f"  the fastest engine here on 2 workers: x{best / rb['vehicle_steps_per_s']['median']:,.0f} its vehicle-steps/s"
                  f" (a richer model: quaternions, rotor states, drag)")

    # The Monte Carlo of the study-speed goal (docs/performance.md): N draws x 4 controllers, paper scenario, two workers
    t0 = time.perf_counter()
    q.montecarlo(sc, kinds, n=args.mc_draws, workers=2, progress=False)
    wall = time.perf_counter() - t0
    rate = 4 * args.mc_draws / wall
    print(f"{f'Monte Carlo {args.mc_draws} draws x 4 controllers, 2 workers':<52} {wall:>11.1f} {'':>11} {'':>11}  s"
          f"  ({rate:.0f} runs/s, engine {q.engine()}; goal for 1000 draws: <= 20 s)")
    report["montecarlo"] = {"draws": args.mc_draws, "wall_s": wall, "runs_per_s": rate, "engine": q.engine()}

    # Threads and Dask on top of the engine: runs per second, one worker vs two, Dask overhead per run
    n_runs = 64  # chunks of 32 runs = 4 packs of 8, so both workers have a pack to take
    sc10 = q.Scenario.paper()
    def mc(workers, executor=None):
        q.montecarlo(sc10, ["gftsmc"], n=n_runs, workers=workers, executor=executor, progress=False, chunk_size=32)
    one = stats([n_runs / t for t in timed(lambda: mc(1), max(2, args.repeat // 3))])
    two = stats([n_runs / t for t in timed(lambda: mc(2), max(2, args.repeat // 3))])
    row("Monte Carlo throughput, 1 worker", one, "runs/s")
    row("Monte Carlo throughput, 2 workers", two, "runs/s")
    print(f"  two workers: x{two['median'] / one['median']:.2f} (goal >= x1.8)")
    report["batch"] = {"runs_per_s_1": one, "runs_per_s_2": two, "scaling": two["median"] / one["median"]}
    try:
        import distributed

        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
                distributed.Client(cl) as client:
            ex = client.get_executor(pure=False)  # no result cache: every repetition really runs
            mc(1, ex)  # warm the workers up (imports)
            dask_rate = stats([n_runs / t for t in timed(lambda: mc(1, ex), max(2, args.repeat // 3))])
        row("Monte Carlo throughput, Dask LocalCluster (2 processes)", dask_rate, "runs/s")
        overhead = 2.0 / dask_rate["median"] - 1.0 / one["median"]
        print(f"  Dask overhead per run (2 processes x 1 thread vs one in-process worker): {1e3 * overhead:.1f} ms")
        report["batch"]["dask_runs_per_s"] = dask_rate
        report["batch"]["dask_overhead_per_run_s"] = overhead
    except ImportError:
        print("Dask: skipped (pip install distributed)")

    base = peak_rss_mb("import quadsmc")
    full = peak_rss_mb("import quadsmc as q\nr = q.simulate()")
    thin = peak_rss_mb("import quadsmc as q\nr = q.simulate(log_every=100)")
    r1, r100 = q.simulate(), q.simulate(log_every=100)
    nbytes = lambda r: sum(getattr(r, f).nbytes for f in ("t", "state", "reference", "error", "U", "omega", "s_position",
                                                          "s_attitude", "attitude_command", "virtual_control"))
    print(f"{'peak RSS: import only / simulate() / log_every=100':<52} {base:>11.1f} {full:>11.1f} {thin:>11.1f}  MB")
    print(f"{'result arrays: log_every=1 / log_every=100':<52} {nbytes(r1) / 1e6:>11.2f} {nbytes(r100) / 1e6:>11.3f} {'':>11}  MB")
    report["memory_mb"] = {"import": base, "simulate": full, "simulate_log_every_100": thin,
                           "result_bytes": nbytes(r1), "result_bytes_log_every_100": nbytes(r100)}
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
