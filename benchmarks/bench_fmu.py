"""FMU speed: the closed-loop FMU under fmpy on the paper scenario at a 1 ms
communication step — wall time of fmpy.simulate_fmu, and of a plain doStep loop split into time
inside the FMU's doStep and time in the importer (Python/ctypes). Prints medians [min-max].

    python benchmarks/bench_fmu.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

import quadsmc


def manual_loop(path: str, h: float, stop: float):
    md = read_model_description(path)
    with tempfile.TemporaryDirectory() as d:
        unzip = extract(path, d)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="bench")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        vr = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        n = int(round(stop / h))
        inside = 0.0
        t0 = time.perf_counter()
        t = 0.0
        for _ in range(n):
            a = time.perf_counter()
            fmu.doStep(t, h)
            inside += time.perf_counter() - a
            fmu.getReal(vr)
            t += h
        total = time.perf_counter() - t0
        fmu.terminate()
        fmu.freeInstance()
    return total, inside, n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    path = str(quadsmc.fmu.path("closed_loop"))
    h, stop = 1e-3, 10.0
    sims = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        simulate_fmu(path, stop_time=stop, output_interval=h)
        sims.append(time.perf_counter() - t0)
    loops = [manual_loop(path, h, stop) for _ in range(args.repeat)]
    n = loops[0][2]
    fmt = lambda xs: f"{statistics.median(xs):9.3f} [{min(xs):.3f}-{max(xs):.3f}]"
    print(f"closed-loop FMU, paper scenario, {stop:g} s at h = {h:g} s ({n} doSteps of 10 RK4 steps), {args.repeat} repeats")
    print(f"fmpy.simulate_fmu wall time (s)        {fmt(sims)}")
    print(f"doStep loop wall time (s)              {fmt([l[0] for l in loops])}")
    print(f"  inside doStep (s)                    {fmt([l[1] for l in loops])}")
    print(f"  in the importer (s)                  {fmt([l[0] - l[1] for l in loops])}")
    per = [1e6 * l[1] / n for l in loops]
    print(f"  per doStep inside the FMU (us)       {fmt(per)}")
    native = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        quadsmc.simulate(quadsmc.Scenario.paper(), quadsmc.default_controller("gftsmc"), log_every=10)
        native.append(time.perf_counter() - t0)
    print(f"quadsmc.simulate, same run (s)         {fmt(native)}")


if __name__ == "__main__":
    main()
