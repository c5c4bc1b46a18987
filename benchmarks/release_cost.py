"""What a release costs against another, in the same session: run this script alternately under
two installs (e.g. two virtual environments, one with each release) and compare the medians.

    /path/to/old-venv/bin/python benchmarks/release_cost.py 3
    /path/to/new-venv/bin/python benchmarks/release_cost.py 3      # and again, alternating

Prints the median, over the rounds given, of a 100-draw Monte Carlo of the paper's four laws on
the avx512 and avx2 paths, and of simulate() of each law (metrics only) on the scalar engine and
the AVX2 kernel (docs/performance.md, "The composable laws and the observer").
"""

import statistics
import sys
import time

import quadsmc

sc = quadsmc.Scenario.paper()
ctl = {k: quadsmc.default_controller(k) for k in ("gftsmc", "ntsmc", "smc", "pid")}
available = {e["name"] for e in quadsmc.engines() if e["available"]}


def mc(eng):
    t = time.perf_counter()
    quadsmc.montecarlo(sc, ctl, n=100, seed=1, progress=False, engine=eng)
    return time.perf_counter() - t


def single(kind, eng):
    t = time.perf_counter()
    quadsmc.simulate(sc, ctl[kind], engine=eng)
    return time.perf_counter() - t


res = {}
for rep in range(int(sys.argv[1]) if len(sys.argv) > 1 else 3):
    for eng in ("avx512", "avx2"):
        if eng in available:
            res.setdefault(f"mc400 {eng}", []).append(mc(eng))
    for kind in ctl:
        for eng in ("scalar", "avx2"):
            if eng == "scalar" or eng in available:
                res.setdefault(f"single {kind} {eng}", []).append(single(kind, eng))
for k, v in res.items():
    print(f"{k:<28} {statistics.median(v) * 1e3:9.1f} ms")
