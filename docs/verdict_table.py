"""The verdict tables of docs/studies.md#the-verdict-in-the-flight-loop from the verdict.json files that
``quadsmc robust`` writes: one row per controller, the median of each metric with its 95 % bootstrap
interval (inf: the median draw never settled or was lost), the lost draws, and the metric's winner (or "tie") under the table.

    python docs/verdict_table.py quadsmc-robust/verdict.json [--metrics max_error,z_offset,...]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

UNITS = {"m": (1e3, "mm"), "N": (1.0, "N"), "s": (1.0, "s"), "1": (100.0, "%")}
DEFAULT = ("max_error", "z_offset", "settling_z", "tv", "high_frequency_share", "saturation_share", "estimation_error")


def cell(stat, scale: float) -> str:
    # the JSON writes an infinite statistic (a draw that never settled or was lost) as null
    v, lo, hi = (math.inf if stat[k] is None else stat[k] * scale for k in ("value", "low", "high"))
    if not math.isfinite(v):
        return "inf" if not math.isfinite(lo) else f"inf [{lo:.3g}, inf]"  # never settled, or lost
    return f"{v:.3g} [{lo:.3g}, {hi:.3g}]" if math.isfinite(hi) else f"{v:.3g} [{lo:.3g}, inf]"


def markdown(verdict: dict, metrics=DEFAULT) -> str:
    metrics = [m for m in metrics if m in verdict["metrics"]]
    heads = []
    for m in metrics:
        unit = UNITS.get(verdict["metrics"][m]["unit"], (1.0, verdict["metrics"][m]["unit"]))[1]
        heads.append(f"{m} ({unit})")
    lines = ["| controller | lost of " + str(verdict["draws"]) + " | " + " | ".join(heads) + " |",
             "|---|---:|" + "---:|" * len(metrics)]
    for c in verdict["controllers"]:
        cells = [cell(verdict["metrics"][m]["median"][c], UNITS.get(verdict["metrics"][m]["unit"], (1.0, ""))[0])
                 for m in metrics]
        lines.append(f"| {c} | {verdict['diverged'][c]} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("Winners (a tie where an interval cannot tell them apart): " +
                 "; ".join(f"{m} {verdict['metrics'][m]['winner']}" for m in metrics) + ".")
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("verdict", nargs="+", help="verdict.json files of quadsmc robust")
    ap.add_argument("--metrics", default=",".join(DEFAULT))
    a = ap.parse_args()
    for path in a.verdict:
        print(f"\n{path}: medians [95 % bootstrap interval]\n")
        print(markdown(json.loads(Path(path).read_text()), a.metrics.split(",")))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
