"""Wind as physics (docs/theory.md#air-drag, theory.md#wind): the paper's four laws on its spiral, the vehicle
with air drag its controllers do not know, under Dryden turbulence (light, moderate, severe) and a
discrete 1 − cos gust. Prints, per condition and controller, the median and the 90th percentile
over turbulence seeds of the largest position error after 5 s (the worst of x, y, z), in mm, and
draws docs/wind_study.png.

    python docs/wind_study.py [--seeds 32] [--figure docs/wind_study.png]

The paper's acceleration disturbance is off; its onset time (5 s) stays as the start of the
window the error is measured in, after the start-up transient. The standard pairs each
turbulence level with a mean wind W20 at 6 m (7.7, 15.4, 23.2 m/s); that mean wind is left out:
with the drag below it would be a steady push of 2.7, 6.8 and 15.4 N on a 6.4 N vehicle, which a
small quadrotor holds (light, moderate: a tilt of 23° and 47°) or cannot (severe), and which tests
the tilt limit, not the disturbance rejection. The vehicle moves through still air at its own
speed, which carries the turbulence past it (with the floor of theory.md#wind near hover).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import quadsmc as q

# the sets this study was written for: those tuned for the uncertainty set in the ideal loop (the library's
# default before the flight-loop study, docs/methods.md#flight-loop-study); `robust`, by name
PRESET = "robust"
from quadsmc.report import plain_log_ticks, save

DRAG = dict(air_drag_linear=0.2, air_drag_quadratic=0.02)  # kg/s, kg/m: theory.md#air-drag's estimate for this vehicle
GUST = dict(gust=True, gust_amplitude=[0.0, 4.0, 0.0], gust_length=10.0, gust_start=6.0, gust_speed=5.0)
CONDITIONS = {  # name: the Wind of the condition
    "light": dict(turbulence="light"),
    "moderate": dict(turbulence="moderate"),
    "severe": dict(turbulence="severe"),
    "gust": dict(turbulence="light", **GUST),  # a 4 m/s lateral gust over 2 s, on light turbulence
}


def scenario(condition: str) -> q.Scenario:
    sc = q.Scenario.paper()
    return sc.replace(vehicle=sc.vehicle.replace(**DRAG),
                      disturbance=sc.disturbance.replace(steady_position=[0.0, 0.0, 0.0], sigma_position=0.0),
                      wind=q.Wind(**CONDITIONS[condition]))


def study(seeds: int = 32, kinds=q.PAPER_KINDS, workers: int = 2):
    """One row per (condition, seed, controller): the largest error after 5 s, per axis and overall.
    Every controller keeps the paper's vehicle as its model (no drag) and meets the same turbulence."""
    import pandas as pd

    model = q.Scenario.paper().vehicle
    ctls = {k: q.default_controller(k, PRESET).replace(model=model) for k in kinds}
    parts = []
    for i, cond in enumerate(CONDITIONS):
        t = q.montecarlo(scenario(cond), controllers=ctls, n=seeds, perturb={}, seed=i, workers=workers, progress=False)
        t.insert(0, "condition", cond)
        t["max_error"] = t[[f"max_disturbance_error_{c}" for c in "xyz"]].max(axis=1)
        parts.append(t)
    return pd.concat(parts, ignore_index=True)


def table(rows) -> "pd.DataFrame":
    """Median and 90th percentile (mm) per condition and controller; a diverged run counts as inf."""
    ok = rows.assign(max_error=np.where(rows["status"] == "ok", rows["max_error"], np.inf))
    g = ok.groupby(["condition", "controller"], sort=False)["max_error"]
    out = g.median().to_frame("median_mm").join(g.quantile(0.9, interpolation="higher").rename("p90_mm")) * 1e3
    return out.join((rows["status"] != "ok").groupby([rows["condition"], rows["controller"]]).sum().rename("diverged"))


def gust_runs(kinds=q.PAPER_KINDS):
    """The gust condition's first seed, logged: the y error against time, per controller."""
    model = q.Scenario.paper().vehicle
    sc = scenario("gust")
    t = q.montecarlo(sc, controllers=[kinds[0]], n=1, perturb={}, seed=list(CONDITIONS).index("gust"), progress=False)
    sc = sc.replace(wind=sc.wind.replace(seed=int(t["wind_seed"].iloc[0])),
                    disturbance=sc.disturbance.replace(seed=int(t["seed"].iloc[0])))
    return {k: q.simulate(sc, q.default_controller(k, PRESET).replace(model=model), log_every=20) for k in kinds}


def draw(rows, runs, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from quadsmc.report import COLORS, LABELS

    tab = table(rows)
    kinds = list(dict.fromkeys(rows["controller"]))
    conds = list(CONDITIONS)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.6), gridspec_kw={"width_ratios": [1.1, 1]})
    width = 0.8 / len(kinds)
    for j, k in enumerate(kinds):
        x = np.arange(len(conds)) + (j - (len(kinds) - 1) / 2) * width
        med = [tab.loc[(c, k), "median_mm"] for c in conds]
        p90 = [tab.loc[(c, k), "p90_mm"] for c in conds]
        ax.bar(x, med, width, color=COLORS.get(k), label=LABELS.get(k, k), alpha=0.85)
        ax.plot(x, p90, "v", color="black", ms=5, label="90th percentile" if j == 0 else None)
    ax.set_xticks(np.arange(len(conds)), conds)
    ax.set_yscale("log")
    plain_log_ticks(ax.yaxis)
    ax.set_ylabel("largest error after 5 s (mm): median (bar), 90th pct (▼)")
    ax.set_title(f"Dryden turbulence and a gust, {rows['run'].nunique()} seeds each")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.legend(fontsize=8)
    for k, r in runs.items():
        bx.plot(r.t, 1e3 * r.error[:, 1], color=COLORS.get(k), label=LABELS.get(k, k), lw=1.1)
    g0 = GUST["gust_start"]
    bx.axvspan(g0, g0 + GUST["gust_length"] / GUST["gust_speed"], color="0.85", label="gust ramps up (4 m/s on y)")
    late = next(iter(runs.values())).t >= 5.0
    span = max(np.abs(r.error[late, 1]).max() for r in runs.values()) * 1e3
    bx.set_xlim(5.0, q.Scenario.paper().duration)
    bx.set_ylim(-1.15 * span, 1.15 * span)
    bx.set_xlabel("t (s)")
    bx.set_ylabel("e_y (mm)")
    bx.set_title("The gust on light turbulence (one seed)")
    bx.grid(True, alpha=0.3)
    bx.legend(fontsize=8)
    return save(fig, out, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=32)
    ap.add_argument("--figure", default=None, help="draw the figure here (e.g. docs/wind_study.png)")
    a = ap.parse_args()
    rows = study(a.seeds)
    tab = table(rows)
    print("largest position error after 5 s (mm), paper spiral, drag c1 = 0.2 kg/s, c2 = 0.02 kg/m unknown to the controllers")
    print(f"{'condition':<10}{'controller':<10}{'median':>9}{'p90':>9}{'diverged':>10}")
    for (c, k), r in tab.iterrows():
        print(f"{c:<10}{k:<10}{r['median_mm']:>9.2f}{r['p90_mm']:>9.2f}{int(r['diverged']):>10}")
    if a.figure:
        print(f"wrote {draw(rows, gust_runs(), Path(a.figure))}")


if __name__ == "__main__":
    main()
