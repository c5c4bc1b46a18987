"""The flight loop's cost (docs/theory.md#flight-loop): each law, with both tuned sets, on the paper's spiral
with rotors that lag (20 ms) and saturate, against the control rate, against the position
source's noise (the true state; motion capture; GNSS with RTK; plain GNSS, each through the
BMI088 and the error-state filter) and against the computation delay. No tuning: the shipped sets
as they are. Prints one table per sweep (largest position error after the wind, share of samples
at a rotor limit, high-frequency share of U2 and U3, rotor command variation, TV(U2 + U3)) and
draws docs/flight_loop.png.

    python docs/flight_loop_study.py [--figure docs/flight_loop.png] [--duration 10] [--markdown]
                                     [--kinds gftsmc,...] [--presets robust,paper_flight_robust]

``--presets robust,paper_flight_robust`` sets the ideal-loop robust sets beside those tuned in the flight
loop (docs/methods.md#flight-loop-study).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import quadsmc as q
from quadsmc.report import plain_log_ticks, save

KINDS = ("gftsmc", "ntsmc", "smc", "stsmc", "pid")
PRESETS = ("robust", "nominal")
RATES = (10000.0, 2000.0, 1000.0, 500.0, 250.0, 100.0)  # Hz, both loops
DELAYS = (0.0, 0.001, 0.002, 0.005, 0.01, 0.02)          # s, at 1 kHz
MOTOR_LAG = 0.02                                          # s


def base(duration: float = 10.0) -> q.Scenario:
    sc = q.Scenario.paper().replace(duration=duration)
    return sc.replace(actuators=q.Actuators(model="rotors", motor_time_constant=MOTOR_LAG))


def sensing_levels():
    """The position sources from the true state to plain GNSS, each with the BMI088 at 1 kHz and
    the error-state filter, both loops at 1 kHz and no computation delay."""
    loop = dict(attitude_rate=1000.0, position_rate=1000.0)
    fused = lambda ps: q.FlightStack(**loop, imu=q.Imu.bmi088(), position_sensor=ps, estimator=q.Estimator(kind="eskf",  # noqa: E731
                                     initial_position_sigma=max(0.01, ps.position_noise)))
    return {"true state": q.FlightStack(**loop), "motion capture": fused(q.PositionSensor.motion_capture()),
            "GNSS RTK": fused(q.PositionSensor.gnss_rtk()), "GNSS": fused(q.PositionSensor.gnss())}


def sweeps():
    """{sweep: {label: FlightStack}}."""
    return {"control rate": {f"{r:g} Hz": q.FlightStack(attitude_rate=r, position_rate=r) for r in RATES},
            "sensing": sensing_levels(),
            "computation delay": {f"{1e3 * d:g} ms": q.FlightStack(attitude_rate=1000.0, position_rate=1000.0, computation_delay=d)
                                  for d in DELAYS}}


def study(duration: float = 10.0, workers: int = 2, engine: str = "baseline", kinds=KINDS, presets=PRESETS):
    """One row per (sweep, level, controller): the figures of the tables. On one engine by default
    (the baseline kernel, which every x86-64 runs): several of these runs sit at the edge of
    stability, where the engines' last-bit differences grow to visible ones (ntsmc/nominal at
    20 ms delay: 164 mm with AVX2, 310 mm with AVX-512), so the tables and the figure's record are
    the same on every machine only when the engine is fixed."""
    import pandas as pd

    ctls = {f"{k}/{p}": q.default_controller(k, p) for k in kinds for p in presets}
    parts = []
    for name, levels in sweeps().items():
        t = q.sweep(base(duration), grid={"stack": list(levels.values())}, controllers=ctls, workers=workers, progress=False,
                    engine=engine)
        labels = list(levels)
        t.insert(0, "level", [labels[i // len(ctls)] for i in range(len(t))])
        t.insert(0, "sweep", name)
        parts.append(t.drop(columns=["stack"]))
    rows = pd.concat(parts, ignore_index=True)
    rows["max_error"] = rows[[f"max_disturbance_error_{c}" for c in "xyz"]].max(axis=1)
    rows["hf_share"] = rows[["high_frequency_share_U2", "high_frequency_share_U3"]].mean(axis=1)
    rows["tv_U2_U3"] = rows["control_variation_U2"] + rows["control_variation_U3"]
    return rows


FIGURES = [("max_error", "largest error after the wind (m)", True), ("saturation_share", "share of samples at a rotor limit", False),
           ("hf_share", "share of U2, U3 power above 20 Hz", False)]


def table(rows, sweep: str) -> "pd.DataFrame":
    """The sweep's figures per level (rows) and controller; a diverged run shows its status."""
    sub = rows[rows["sweep"] == sweep]
    keep = ["max_error", "saturation_share", "hf_share", "rotor_command_variation", "tv_U2_U3", "status"]
    return sub.set_index(["level", "controller"])[keep]


def markdown(rows) -> str:
    """The docs' summary: per sweep level, each controller's largest error after the wind (mm) and
    its share of samples at a rotor limit (%); 'lost' for a run that diverged."""
    lines = []
    ctls = list(dict.fromkeys(rows["controller"]))
    for sweep in dict.fromkeys(rows["sweep"]):
        sub = rows[rows["sweep"] == sweep]
        lines += [f"\n**Against the {sweep}** — largest error after the wind (mm) / share of samples at a rotor limit (%)\n",
                  "| " + sweep + " | " + " | ".join(ctls) + " |", "|---|" + "---:|" * len(ctls)]
        for level in dict.fromkeys(sub["level"]):
            cells = []
            for c in ctls:
                r = sub[(sub["level"] == level) & (sub["controller"] == c)].iloc[0]
                cells.append("lost" if r["status"] != "ok" else f"{1e3 * r['max_error']:.3g} / {100 * r['saturation_share']:.2g}")
            lines.append(f"| {level} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def draw(rows, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from quadsmc.report import COLORS, LABELS

    names = list(dict.fromkeys(rows["sweep"]))
    first = rows["controller"].iloc[0].split("/")[1]
    fig, axes = plt.subplots(len(names), len(FIGURES), figsize=(14, 3.4 * len(names)), squeeze=False)
    for i, sweep in enumerate(names):
        sub = rows[rows["sweep"] == sweep]
        levels = list(dict.fromkeys(sub["level"]))
        for j, (col, label, log) in enumerate(FIGURES):
            ax = axes[i, j]
            for ctl in dict.fromkeys(sub["controller"]):
                kind, preset = ctl.split("/")
                s = sub[sub["controller"] == ctl].set_index("level").loc[levels]
                y = np.where(s["status"] == "ok", s[col].to_numpy(dtype=float), np.nan)
                ax.plot(range(len(levels)), y, marker="o", ms=3.5, lw=1.3, color=COLORS.get(kind, "k"),
                        ls="-" if preset == first else "--", label=f"{LABELS.get(kind, kind)} ({preset})")
                lost = (s["status"] != "ok").to_numpy()
                if lost.any():  # at the top edge of the axes, whatever its scale
                    ax.plot(np.flatnonzero(lost), np.full(int(lost.sum()), 0.97), "x", color=COLORS.get(kind, "k"), ms=6,
                            transform=ax.get_xaxis_transform(), clip_on=False)
            ax.set_xticks(range(len(levels)), levels, fontsize=8)
            if log:
                ax.set_yscale("log")
                plain_log_ticks(ax.yaxis)
            ax.set_title(f"{label}\nagainst the {sweep}", fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(f"The shipped sets in the flight loop: rotors with a {1e3 * MOTOR_LAG:g} ms lag, paper spiral and wind "
                 f"(solid: the {first} set, dashed: the other; x: the run diverged)", fontsize=10)
    return save(fig, out, dpi=100)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--figure", default=None, help="draw the figure here (e.g. docs/flight_loop.png)")
    ap.add_argument("--duration", type=float, default=10.0, help="s per run (the wind starts at 5 s)")
    ap.add_argument("--markdown", action="store_true", help="print the summary tables of docs/studies.md instead")
    ap.add_argument("--kinds", default=",".join(KINDS), help="law kinds (default: %(default)s)")
    ap.add_argument("--presets", default=",".join(PRESETS), help=f"tuned sets, any of {', '.join(q.PRESETS)} (default: %(default)s)")
    a = ap.parse_args()
    rows = study(a.duration, kinds=a.kinds.split(","), presets=a.presets.split(","))
    if a.markdown:
        print(markdown(rows))
        return
    import pandas as pd

    with pd.option_context("display.width", 200, "display.max_rows", 500, "display.float_format", "{:.4g}".format):
        for sweep in dict.fromkeys(rows["sweep"]):
            print(f"\n== against the {sweep}: largest error after the wind (m), share at a rotor limit, high-frequency share of "
                  f"U2/U3, rotor command variation (rad/s per s), TV(U2 + U3) over 1-5 s (N)")
            print(table(rows, sweep).to_string())
    if a.figure:
        print("figure:", draw(rows, Path(a.figure)))


if __name__ == "__main__":
    main()
