"""Formation flight (docs/methods.md#formation; docs/formation.md): the paper's four laws in formation.

(a) 5 vehicles in a V (0.5 m spacing) on the paper's spiral under the paper's wind, each its own
    noise seed, consensus over the nearest-two graph, safety filter on; the same with vehicle 0
    10 % heavier than every controller's model.
(b) The crossing swap: 15 vehicles on a 3 x 5 grid at 0.5 m swap to the point-mirrored positions
    (every straight path crosses the centre), with and without the safety filter.
(c) 100 vehicles on a circle (0.5 m apart along it) on the spiral under the wind.

Prints the tables and draws docs/formation.png (the V: trajectories with the slots; the minimum
distance against time with d_min for the V and the swap; the V's formation error against time).

    python docs/formation_study.py [--figure docs/formation.png] [--skip-100]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import quadsmc as q

# the sets this study was written for: those tuned for the uncertainty set in the ideal loop (the library's
# default before the flight-loop study, docs/methods.md#flight-loop-study); `robust`, by name
PRESET = "robust"
from quadsmc import swarm

D_MIN = 0.3


def v_runs(kinds=q.PAPER_KINDS, heavy=False, log_every=100):
    base = q.Scenario.paper()
    vehicles = None
    if heavy:
        vehicles = [base.vehicle.replace(mass=base.vehicle.mass * 1.1)] + [base.vehicle] * 4
    return {k: swarm.formation("v", 5, spacing=0.5, controllers=q.default_controller(k, PRESET), vehicles=vehicles, d_min=D_MIN, log_every=log_every)
            for k in kinds}


def swap(safety_filter=True, log_every=100):
    grid = swarm.shape("grid", 15, 0.5, columns=5)
    sc = q.Scenario.paper().replace(reference=q.Reference(kind="hover", center=[0, 0, 1.0], yaw=0.0),
                                    disturbance=q.Disturbance(enabled=False), duration=6.0,
                                    initial_state=np.r_[0, 0, 1.0, np.zeros(9)])
    return swarm.formation(grid * [-1, -1, 1], scenario=sc, initial_positions=grid + [0, 0, 1.0], graph_kind="complete",
                           coupling=0.0, d_min=D_MIN, safety_filter=safety_filter, metrics_from=5.0, log_every=log_every,
                           controllers=q.default_controller("gftsmc", PRESET))


def row(name, r):
    s = r.summary()
    return (f"{name:<22}{1e3 * s['rms_error_mean']:>9.2f}{1e3 * s['max_error']:>9.2f}{s['formation_time']:>9.2f}"
            f"{s['min_distance']:>9.3f}{s['violations']:>6d}{s['infeasible_samples']:>8d}{s['tv_u2_u3_mean']:>9.2f}")


HEADER = (f"{'':<22}{'RMS mm':>9}{'max mm':>9}{'t_form s':>9}{'d_min m':>9}{'viol':>6}{'infeas':>8}{'TV U2+U3':>9}\n"
          "(RMS and max of the distance from the slot after 5 s, mean over vehicles; t_form: all within 5 cm from then on;\n"
          " d_min: the closest pair over the run; viol: entries below 0.3 m; infeas: vehicle-samples with the filter relaxed)")


def draw(runs, swapped, out: Path) -> Path:
    """The V's laws and the swap's closest pair on the figure `quadsmc formation` draws."""
    from quadsmc.report import formation_figure

    return formation_figure(runs, out, others=swapped, t_on=q.Scenario.paper().disturbance.t_on)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--figure", default=None)
    ap.add_argument("--skip-100", action="store_true")
    a = ap.parse_args()
    runs = v_runs()
    print("(a) V of 5 on the paper's spiral under the paper's wind, consensus, safety filter on\n" + HEADER)
    for k, r in runs.items():
        print(row(k, r))
    print("(a') the same, vehicle 0 10 % heavier than every model")
    for k, r in v_runs(heavy=True, log_every=0).items():
        print(row(k, r))
    print("(b) crossing swap of 15 (GFTSMC)")
    on, off = swap(True), swap(False)
    print(row("safety filter on", on))
    print(row("safety filter off", off))
    print("   " + on.message())
    print("   " + off.message())
    if not a.skip_100:
        t0 = time.perf_counter()
        big = swarm.formation("circle", 100, spacing=0.5, graph_kind="ring", d_min=D_MIN, log_every=0)
        print(f"(c) circle of 100 (GFTSMC), {time.perf_counter() - t0:.1f} s")
        print(row("circle of 100", big))
    if a.figure:
        print(f"wrote {draw(runs, [(on, '-', 'swap, filter on'), (off, '--', 'swap, filter off')], Path(a.figure))}")


if __name__ == "__main__":
    main()
