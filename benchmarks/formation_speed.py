"""What a formation costs (docs/performance.md, "Formation flight"): GFTSMC vehicles on a circle at
0.5 m spacing following the paper's spiral under the paper's wind, 10 s at dt = 1e-4 with the
safety filter on, for 5, 15 and 100 vehicles; and the crossing swap of 15 vehicles, where the
filter works hardest. Also the cost of the vehicles alone (the same runs as one Monte Carlo batch)
for comparison. Medians of `rounds` runs.

    python benchmarks/formation_speed.py [rounds]
"""

import statistics
import sys
import time

import numpy as np

import quadsmc as q
from quadsmc import swarm

rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3


def timed(f):
    out = []
    for _ in range(rounds):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return statistics.median(out)


grid = swarm.shape("grid", 15, 0.5, columns=5)
hover = q.Scenario.paper().replace(reference=q.Reference(kind="hover", center=[0, 0, 1.0], yaw=0.0),
                                   disturbance=q.Disturbance(enabled=False), initial_state=np.r_[0, 0, 1.0, np.zeros(9)])
print(f"10 s at dt = 1e-4 (100,000 steps), GFTSMC, safety filter on; median of {rounds}")
for n in (5, 15, 100):
    s = timed(lambda: swarm.formation("circle", n, spacing=0.5, graph_kind="ring", log_every=0))
    alone = timed(lambda: q.simulate(q.Scenario.paper(), q.default_controller("gftsmc"), engine="scalar", log_every=100000))
    print(f"circle of {n:>3}: {s:7.2f} s  ({s / n * 1e3:6.1f} ms per vehicle; one vehicle alone {alone * 1e3:.1f} ms)")
s = timed(lambda: swarm.formation(grid * [-1, -1, 1], scenario=hover, initial_positions=grid + [0, 0, 1.0],
                                  graph_kind="complete", coupling=0.0, log_every=0))
print(f"crossing swap of 15: {s:7.2f} s")
