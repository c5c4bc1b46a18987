"""python -m quadsmc: prints the paper scenario's metrics per controller (until the `quadsmc`
command arrives), or --cmake-prefix for C++ builds against this installation."""

from __future__ import annotations

import argparse
import math

from . import CONTROLLER_KINDS, Scenario, cmake_prefix, compare


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m quadsmc", description=__doc__)
    parser.add_argument("--cmake-prefix", action="store_true", help="print a CMAKE_PREFIX_PATH for find_package(quadsmc)")
    parser.add_argument("--plant", choices=["paper", "rigid_body"], default="paper")
    args = parser.parse_args(argv)
    if args.cmake_prefix:
        print(cmake_prefix())
        return 0
    scenario = Scenario.paper().replace(plant=args.plant)
    table = compare(scenario, CONTROLLER_KINDS)
    print(f"paper scenario, plant {args.plant}: settling time (s) before the wind, max error after it (m, rad)")
    print(f"{'controller':<10} {'status':<8} " + " ".join(f"{'ts_' + c:>8}" for c in ("x", "y", "z", "yaw"))
          + " " + " ".join(f"{'emax_' + c:>9}" for c in ("x", "y", "z")))
    for kind, m in table.items():
        ts = " ".join(f"{m['settling_time'][c]:8.4f}" if math.isfinite(m['settling_time'][c]) else f"{'never':>8}"
                      for c in ("x", "y", "z", "yaw"))
        ed = " ".join(f"{m['max_disturbance_error'][c]:9.5f}" for c in ("x", "y", "z"))
        print(f"{kind:<10} {m['status']:<8} {ts} {ed}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
