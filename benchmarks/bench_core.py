"""Core speed figures (issue 2): cost of one closed-loop step and of the paper scenario from
Python. Prints medians and min-max over repeated runs; never part of the test suite.

    python benchmarks/bench_core.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import statistics
import time

import quadsmc as q


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), max(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    s = q.Scenario.paper()
    steps = s.steps
    print(f"paper scenario: {steps} RK4 steps of {s.dt} s, {args.repeat} repeats, median [min-max]")
    print(f"{'what':<46} {'median':>10} {'min':>10} {'max':>10}")
    for kind in q.CONTROLLER_KINDS:
        for plant in ("paper", "rigid_body"):
            sc = s.replace(plant=plant)
            ctl = q.default_controller(kind)
            # metrics only (one logged sample): the loop itself
            med, lo, hi = timed(lambda: q.simulate(sc, ctl, log_every=steps), args.repeat)
            print(f"{'step ' + kind + ' / ' + plant + ' (ns/step)':<46} {1e9 * med / steps:10.1f} "
                  f"{1e9 * lo / steps:10.1f} {1e9 * hi / steps:10.1f}")
    ctl = q.default_controller("gftsmc")
    med, lo, hi = timed(lambda: q.simulate(s, ctl), args.repeat)
    print(f"{'simulate() paper scenario, every sample (ms)':<46} {1e3 * med:10.1f} {1e3 * lo:10.1f} {1e3 * hi:10.1f}")
    med, lo, hi = timed(lambda: q.simulate(s, ctl, log_every=10), args.repeat)
    print(f"{'simulate() paper scenario, log_every=10 (ms)':<46} {1e3 * med:10.1f} {1e3 * lo:10.1f} {1e3 * hi:10.1f}")
    med, lo, hi = timed(lambda: q.compare(s), args.repeat)
    print(f"{'compare() four controllers, metrics only (ms)':<46} {1e3 * med:10.1f} {1e3 * lo:10.1f} {1e3 * hi:10.1f}")


if __name__ == "__main__":
    main()
