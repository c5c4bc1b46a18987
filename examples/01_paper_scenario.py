"""Runs the paper scenario (docs/design.md#simulation) with one controller kind and prints its metrics;
the Python twin of 01_paper_scenario.cpp, printing the same lines.

Usage: python examples/01_paper_scenario.py [gftsmc|ntsmc|smc|pid] [paper|rigid_body]
"""

import sys

import quadsmc


def main(kind: str = "gftsmc", plant: str = "paper") -> int:
    scenario = quadsmc.Scenario.paper().replace(plant=plant)
    result = quadsmc.simulate(scenario, quadsmc.default_controller(kind), log_every=scenario.steps)
    m = quadsmc.metrics(result)
    print(f"controller {kind} plant {plant} status {result.status} stop_time {result.stop_time:.17g}")
    for ch in ("x", "y", "z", "yaw"):
        print(f"{ch} settling_time {m['settling_time'][ch]:.17g} max_disturbance_error "
              f"{m['max_disturbance_error'][ch]:.17g} rmse {m['rmse'][ch]:.17g}")
    for i, u in enumerate(("U1", "U2", "U3", "U4")):
        print(f"U{i + 1} control_variation {m['control_variation'][u]:.17g} peak {m['peak_abs_U'][u]:.17g}")
    print(f"peak_rotor_speed {m['peak_rotor_speed']:.17g}")
    return 0 if result.status == "ok" else 1


if __name__ == "__main__":
    raise SystemExit(main(*sys.argv[1:3]))
