"""What wind as physics costs in the batch engine (docs/performance.md, "Wind as physics"): a Monte Carlo
of the paper's four laws on the paper scenario, and on the same scenario with air drag, a steady wind,
moderate Dryden turbulence and a 1 - cos gust (docs/theory.md#air-drag, theory.md#wind), alternately.

    python benchmarks/wind_cost.py [rounds] [draws]
"""

import statistics
import sys
import time

import quadsmc as q

rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
draws = int(sys.argv[2]) if len(sys.argv) > 2 else 50
sc = q.Scenario.paper()
windy = sc.replace(vehicle=sc.vehicle.replace(air_drag_linear=0.15, air_drag_quadratic=0.02),
                   wind=q.Wind(steady=[1.0, 0.5, 0.0], turbulence="moderate", gust=True, gust_amplitude=[0, 2.0, 0]))
ctl = {k: q.default_controller(k).replace(model=sc.vehicle) for k in ("gftsmc", "ntsmc", "smc", "pid")}
times = {"paper disturbance only": [], "+ drag, steady wind, Dryden, gust": []}
for _ in range(rounds):
    for name, s in zip(times, (sc, windy)):
        t = time.perf_counter()
        q.montecarlo(s, ctl, n=draws, seed=1, progress=False, perturb={"mass": q.Uniform(0.05)})
        times[name].append(time.perf_counter() - t)
base = statistics.median(times["paper disturbance only"])
print(f"{draws} draws x 4 laws, engine {q.engine()}, median of {rounds}")
for name, v in times.items():
    m = statistics.median(v)
    print(f"{name:<36} {m:7.3f} s  x{m / base:.3f}")
