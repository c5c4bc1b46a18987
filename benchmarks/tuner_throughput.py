"""The tuner's throughput against the batch engine's (docs/performance.md, "The tuner"):
for each built-in law, a robust tuning generation loop (CMA-ES over the training scenarios of
`quadsmc tune --robust`: the nominal scenario and 16 draws of the uncertainty set) against a
Monte Carlo of the same number of runs on the same scenarios, in one process, one after the other.

    python benchmarks/tuner_throughput.py [--budget 4] [--workers 2] [--kinds gftsmc,ntsmc,smc,pid,stsmc]

Prints evaluations/s and runs/s of the tuner, runs/s of the batch engine on the same runs, and
their ratio (the tuner's share of the engine's throughput).
"""

from __future__ import annotations

import argparse
import time

import quadsmc as q
from quadsmc import _core, robust, tune


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--budget", type=int, default=4, help="evaluations per tuned parameter (default %(default)s)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--kinds", default=",".join(tune.KINDS))
    a = ap.parse_args()
    rb = robust.robust_scenario(q.Scenario.paper())
    scenarios = robust.training(robust.UncertaintySet(), 16, 0, rb)
    print(f"{len(scenarios)} scenarios per evaluation (nominal + 16 training draws), {a.workers} workers, "
          f"engine {q.engine()}")
    print(f"{'law':<8}{'evals':>7}{'tuner s':>9}{'evals/s':>9}{'runs/s':>9}{'engine runs/s':>15}{'ratio':>8}")
    for kind in a.kinds.split(","):
        t0 = time.perf_counter()
        res = tune.tune(kind, budget_per_parameter=a.budget, seed=0, workers=a.workers, scenarios=scenarios,
                        risk="cvar", limits="saturation", model=rb.vehicle)
        t_tune = time.perf_counter() - t0
        runs = res.evaluations * len(scenarios)
        ctl = q.default_controller(kind).replace(model=rb.vehicle)
        t0 = time.perf_counter()
        _core._run_batch(list(scenarios) * res.evaluations, [ctl] * runs, a.workers, None, "auto")
        t_mc = time.perf_counter() - t0
        print(f"{kind:<8}{res.evaluations:>7}{t_tune:>9.1f}{res.evaluations / t_tune:>9.1f}{runs / t_tune:>9.0f}"
              f"{runs / t_mc:>15.0f}{t_mc / t_tune:>8.2f}")


if __name__ == "__main__":
    main()
