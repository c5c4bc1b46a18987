"""The paper comparison as tables, figures, CSV, JSON and a Markdown report.

Tables follow the paper: Table 2 is the settling time ("steady-state convergence time") per
channel before the wind, Table 3 the maximum error after the wind starts; each with the paper's
improvement percentage of GFTSMC over every other controller, 100 (1 - m_GFTSMC / m_other).

(Over 500 lines on purpose: every output of a comparison — tables, figures, animations,
report.md — shares the labels, colours and metric windows defined at the top; split, those would
need a third module that both halves import, for no reader's benefit.)
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ._simulate import Result
from .objectives import series_metrics  # noqa: F401 - its earlier home; the metric lives with the objectives

COLORS = {"gftsmc": "#d62728", "ntsmc": "#1f77b4", "smc": "#2ca02c", "pid": "#9467bd", "stsmc": "#ff7f0e"}
LABELS = {"gftsmc": "GFTSMC", "ntsmc": "NTSMC", "smc": "SMC", "pid": "PID", "stsmc": "STSMC"}
SETTLING_CHANNELS = ("x", "y", "z", "yaw")
DISTURBANCE_CHANNELS = ("x", "y", "z")


def improvement(ours: float, other: float) -> float:
    """100 (1 - ours / other), the paper's improvement percentage; a controller that never
    settles (inf) is improved on by 100 %; undefined cases are NaN."""
    if math.isnan(ours) or math.isnan(other):
        return math.nan
    if math.isinf(other):
        return 100.0 if math.isfinite(ours) else math.nan
    if other == 0.0:
        return 0.0 if ours == 0.0 else -math.inf
    return 100.0 * (1.0 - ours / other)


def save(fig, path: Path, dpi: int = 110) -> Path:
    """Every figure's last step: laid out, written at ``dpi``, closed (matplotlib keeps open
    figures alive); returns the path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _fmt(v: float, digits: int = 4) -> str:
    if math.isnan(v):
        return "n/a"
    if math.isinf(v):
        return "never" if v > 0 else "-inf"
    return f"{v:.{digits}f}"


def table(metrics: Mapping[str, Mapping], key: str, channels: Sequence[str], unit: str, title: str,
          reference: str = "gftsmc") -> str:
    """A plain-text table of metrics[kind][key][channel], with improvement rows."""
    kinds = list(metrics)
    head = f"{'':<16}" + "".join(f"{c + ' (' + unit + ')':>14}" for c in channels)
    lines = [title, head]
    for k in kinds:
        lines.append(f"{LABELS.get(k, k):<16}" + "".join(f"{_fmt(metrics[k][key][c]):>14}" for c in channels))
    diverged = lambda k: metrics[k].get("status", "ok") != "ok"  # noqa: E731
    if reference in metrics:
        for k in kinds:
            if k == reference:
                continue
            if diverged(k) or diverged(reference):  # a diverged run's figures stop early: no comparison
                lines.append(f"{'vs ' + LABELS.get(k, k) + ' (%)':<16}" + f"{'(diverged: not compared)':>{14 * len(channels)}}")
                continue
            row = [improvement(metrics[reference][key][c], metrics[k][key][c]) for c in channels]
            lines.append(f"{'vs ' + LABELS.get(k, k) + ' (%)':<16}" + "".join(f"{_fmt(v, 1):>14}" for v in row))
    return "\n".join(lines)


def tables(metrics: Mapping[str, Mapping]) -> str:
    below = "; GFTSMC improvement below" if "gftsmc" in metrics and len(metrics) > 1 else ""
    t2 = table(metrics, "settling_time", SETTLING_CHANNELS, "s",
               "Table 2 - settling time before the wind (|e| <= tol until t_on)" + below)
    t3 = table(metrics, "max_disturbance_error", DISTURBANCE_CHANNELS, "m",
               "Table 3 - maximum error after the wind starts" + below)
    # the signed mean keeps its sign, so no improvement rows: the offset a boundary layer leaves
    if not all("mean_disturbance_error" in m for m in metrics.values()):  # e.g. the firmware's own metrics
        return t2 + "\n\n" + t3
    offset = table(metrics, "mean_disturbance_error", DISTURBANCE_CHANNELS, "m",
                   "Steady offset - signed mean error after the wind starts (ours, docs/methods.md#metrics)", reference="")
    return t2 + "\n\n" + t3 + "\n\n" + offset


def epsilon_share(controller, result: Result) -> Dict[str, Dict[str, float]]:
    """For a GFTSMC controller: per channel x, y, z, ψ its ε and the share of logged samples with
    |e| <= ε over the logged run, where its surface is the linear continuation rather than
    |e|^γ2 (docs/theory.md#gftsmc). Empty for other laws."""
    from . import _core

    out: Dict[str, Dict[str, float]] = {}
    for i, ch in enumerate(SETTLING_CHANNELS):
        law = controller.position if i < 3 else controller.attitude
        if not isinstance(law, _core.GFTSMC):
            continue
        eps = float(law.eps[i if i < 3 else 2])
        inside = np.abs(result.error[:, i]) <= eps
        out[ch] = {"eps": eps, "share": float(np.mean(inside)) if inside.size else math.nan}
    return out


def epsilon_share_text(controllers: Mapping, results: Mapping[str, Result]) -> str:
    lines = []
    for k, r in results.items():
        share = epsilon_share(controllers[k], r)
        if share:
            lines.append(f"{LABELS.get(k, k)}: share of the run with |e| <= eps (the surface's linear part): " +
                         ", ".join(f"{c} {100 * v['share']:.0f} % (eps {v['eps']:.3g})" for c, v in share.items()))
    return "\n".join(lines)


def markdown_table(metrics: Mapping[str, Mapping], key: str, channels: Sequence[str], unit: str,
                   reference: str = "gftsmc") -> str:
    kinds = list(metrics)
    lines = ["| controller | " + " | ".join(f"{c} ({unit})" for c in channels) + " |",
             "|---|" + "---:|" * len(channels)]
    for k in kinds:
        lines.append(f"| {LABELS.get(k, k)} | " + " | ".join(_fmt(metrics[k][key][c]) for c in channels) + " |")
    if reference in metrics:
        for k in kinds:
            if k != reference:
                row = [improvement(metrics[reference][key][c], metrics[k][key][c]) for c in channels]
                lines.append(f"| GFTSMC vs {LABELS.get(k, k)} (%) | " + " | ".join(_fmt(v, 1) for v in row) + " |")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------------
# Files


STATE_NAMES = ["x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "r1", "r2", "r3"]
COLUMNS = (["t"] + STATE_NAMES + ["x_d", "y_d", "z_d", "psi_d", "ex", "ey", "ez", "epsi", "U1", "U2", "U3", "U4",
           "omega1", "omega2", "omega3", "omega4", "s_x", "s_y", "s_z", "s_phi", "s_theta", "s_psi",
           "phi_c", "theta_c", "psi_c", "u_x", "u_y", "u_z"])


def write_csv(path: Path, r: Result) -> None:
    data = np.column_stack([r.t, r.state, r.reference, r.error, r.U, r.omega, r.s_position, r.s_attitude,
                            r.attitude_command, r.virtual_control])
    np.savetxt(path, data, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.10g")


def _json_safe(v):
    """JSON has no NaN or infinity: both become null (a never-settled time, a metric without a
    sample in its window); report.md and the tables say which it was."""
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_safe(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def write_json(path: Path, payload: dict) -> None:
    path.write_text(json.dumps(_json_safe(payload), indent=2) + "\n")


# ------------------------------------------------------------------------------------------------
# Figures


def _mark_onset(ax, t_on: Optional[float]) -> None:
    if t_on is not None and math.isfinite(t_on):
        ax.axvline(t_on, color="0.4", ls=":", lw=1.0)


def _legend(fig, kinds: Iterable[str], with_reference: bool = False, t_on: Optional[float] = None,
            dashed: bool = False) -> None:
    """One legend under the figure. ``dashed``: each law's entry shows the dash pattern it has in
    the panels where the laws nearly coincide (``DASHES``, by its place in ``kinds``); solid panels
    tell the laws apart by colour alone."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=COLORS.get(k, "k"), lw=1.6, ls=DASHES[n % len(DASHES)] if dashed else "-",
                      label=LABELS.get(k, k)) for n, k in enumerate(kinds)]
    if with_reference:
        handles.insert(0, Line2D([], [], color="k", ls="--", lw=1.2, label="reference"))
    if t_on is not None and math.isfinite(t_on):
        handles.append(Line2D([], [], color="0.4", ls=":", lw=1.0, label=f"wind on ({t_on:g} s)"))
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), frameon=False, bbox_to_anchor=(0.5, 0.0))


def plain_log_ticks(*axes) -> None:
    """Log-axis tick labels as plain numbers (0.3, 3, 30), not 3×10⁰; minor ticks are labelled only
    where the axis spans under about two decades, as matplotlib's own rule has it."""
    from matplotlib.ticker import LogFormatter

    class Plain(LogFormatter):
        def __call__(self, x, pos=None):  # matplotlib chooses which ticks get a label; we write it
            return f"{x:g}" if super().__call__(x, pos) else ""

    for axis in axes:
        axis.set_major_formatter(Plain(labelOnlyBase=False))
        axis.set_minor_formatter(Plain(labelOnlyBase=False, minor_thresholds=(2, 0.4)))


def tidy_3d(ax, ticks: int = 4, size: int = 7) -> None:
    """A 3-D axes' ticks thinned to ``ticks`` per axis in small type, the labels clear of them, so
    that neighbouring tick labels do not run into each other."""
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(ticks))
    ax.tick_params(labelsize=size, pad=1)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.labelpad = 4


INPUT_LIMITS = {"U2": 5.0, "U3": 5.0}  # N, the roll/pitch limits every controller is tuned under (docs/methods.md#tuning-procedure)


DASHES = ["-", (0, (4, 2)), (0, (1, 1.5)), (0, (6, 2, 1, 2)), (0, (2, 3))]  # one per law where lines coincide


def figures(results: Mapping[str, Result], out: Path, t_on: Optional[float], tol: float = 0.01,
            max_thrust: Optional[float] = None) -> List[Path]:
    """Writes the paper's Figures 3–8, the roll/pitch inputs and the sliding variables as PNG;
    returns the paths. Every controller stays visible in every figure, and no figure clips a
    signal without saying so."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    kinds = list(results)
    paths: List[Path] = []

    def save(fig, name: str) -> None:
        p = out / name
        fig.savefig(p, dpi=110, bbox_inches="tight")
        plt.close(fig)
        paths.append(p)

    first = results[kinds[0]]

    # Fig. 3 - 3D trajectory with the reference
    fig = plt.figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(first.reference[:, 0], first.reference[:, 1], first.reference[:, 2], "k--", lw=1.2)
    for k, r in results.items():
        ax.plot(r.state[:, 0], r.state[:, 1], r.state[:, 2], color=COLORS.get(k), lw=1.2)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize=8)
    ax.set_xlabel("x (m)", labelpad=6)
    ax.set_ylabel("y (m)", labelpad=6)
    ax.set_zlabel("z (m)", labelpad=6)
    ax.set_title("3D trajectory (paper Fig. 3)", pad=18)
    _legend(fig, kinds, with_reference=True)
    save(fig, "fig3_trajectory_3d.png")

    # Fig. 4 - x/y/z tracking errors, with a zoom on the transient (Table 2) and, when there is
    # wind, one on the time after it starts (Table 3) beside each
    after_wind = t_on is not None and any(np.any(r.t >= t_on) for r in results.values())
    ncol = 3 if after_wind else 2
    fig, axes = plt.subplots(3, ncol, figsize=(13 if after_wind else 10, 8), sharex="col",
                             gridspec_kw={"width_ratios": [2.2, 1, 1][:ncol]})
    for i, name in enumerate(("x", "y", "z")):
        ax, zoom = axes[i][0], axes[i][1]
        peak = 0.0
        for n, (k, r) in reversed(list(enumerate(results.items()))):  # the first law on top
            ax.plot(r.t, r.error[:, i], color=COLORS.get(k), lw=1.1)
            w = r.t <= 3.0
            zoom.plot(r.t[w], r.error[w, i], color=COLORS.get(k), lw=1.1)
            if after_wind:  # where the laws' errors nearly coincide: each its own dashes
                a = r.t >= t_on
                axes[i][2].plot(r.t[a], r.error[a, i], color=COLORS.get(k), lw=1.0, ls=DASHES[n % len(DASHES)])
                if a.any():
                    peak = max(peak, float(np.max(np.abs(r.error[a, i]))))
        _mark_onset(ax, t_on)
        ax.set_ylabel(f"e_{name} (m)")
        ax.grid(alpha=0.3)
        zoom.axhspan(-tol, tol, color="0.85", lw=0)
        zoom.set_ylim(-5 * tol, 5 * tol)
        zoom.set_xlim(0, 3)
        zoom.grid(alpha=0.3)
        if after_wind:
            axes[i][2].set_ylim(-1.15 * peak, 1.15 * peak)
            axes[i][2].grid(alpha=0.3)
        if i == 0:
            ax.set_title("full run", fontsize=9)
            zoom.set_title(f"0-3 s: Table 2, settling band ±{tol:g} m (grey)", fontsize=9)
            if after_wind:
                axes[i][2].set_title(f"after the wind (t >= {t_on:g} s): Table 3", fontsize=9)
    for j in range(ncol):
        axes[-1][j].set_xlabel("t (s)")
    fig.suptitle("Position tracking errors (paper Fig. 4)", y=0.98)
    _legend(fig, kinds, t_on=t_on, dashed=after_wind)
    save(fig, "fig4_position_errors.png")

    # Fig. 5 - yaw error: the full run and, beside it, a zoom on the transient
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(10, 3.6), gridspec_kw={"width_ratios": [2.2, 1]})
    for k, r in results.items():
        ax.plot(r.t, r.error[:, 3], color=COLORS.get(k), lw=1.2)
        w = r.t <= 2.0
        zoom.plot(r.t[w], r.error[w, 3], color=COLORS.get(k), lw=1.1)
    _mark_onset(ax, t_on)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("e_ψ (rad)")
    ax.set_title("full run", fontsize=9)
    ax.grid(alpha=0.3)
    zoom.axhspan(-tol, tol, color="0.85", lw=0)
    zoom.set_xlim(0, 2)
    zoom.set_ylim(-5 * tol, 5 * tol)
    zoom.set_xlabel("t (s)")
    zoom.set_title(f"zoom: 0-2 s, ±{5 * tol:g} rad; settling band ±{tol:g} rad (grey)", fontsize=9)
    zoom.grid(alpha=0.3)
    fig.suptitle("Yaw tracking error (paper Fig. 5)", y=1.0)
    _legend(fig, kinds, t_on=t_on)
    save(fig, "fig5_yaw_error.png")

    # Fig. 6 - virtual control inputs u = p_dd_d + v_p (position loop): the full range, and a
    # panel scaled to t > 0.5 s where the start-up peaks are marked where they leave the scale
    fig, axes = plt.subplots(3, 2, figsize=(11, 7.5), sharex="col", gridspec_kw={"width_ratios": [1, 2.2]})
    for i, name in enumerate(("x", "y", "z")):
        full, ax = axes[i]
        lim = max(np.percentile(np.abs(r.virtual_control[r.t > 0.5, i]), 99.5) for r in results.values())
        lo, hi = -1.3 * lim - 0.1, 1.3 * lim + 0.1
        for k, r in results.items():
            w = r.t <= 0.5
            full.plot(r.t[w], r.virtual_control[w, i], color=COLORS.get(k), lw=1.0)
            ax.plot(r.t, r.virtual_control[:, i], color=COLORS.get(k), lw=1.0)
            out_of_scale = (r.virtual_control[:, i] > hi) | (r.virtual_control[:, i] < lo)
            if np.any(out_of_scale):
                j = int(np.argmax(np.abs(r.virtual_control[:, i])))
                y = hi if r.virtual_control[j, i] > 0 else lo
                ax.plot(r.t[j], y, "^" if y > 0 else "v", color=COLORS.get(k), ms=7, clip_on=False)
        _mark_onset(ax, t_on)
        ax.set_ylim(lo, hi)
        full.set_ylabel(f"u_{name} (m/s²)")
        full.grid(alpha=0.3)
        ax.grid(alpha=0.3)
        if i == 0:
            full.set_title("start-up, 0-0.5 s, full range", fontsize=9)
            ax.set_title("whole run, scaled to t > 0.5 s (▲▼: a start-up peak beyond the scale)", fontsize=9)
    axes[-1, 0].set_xlabel("t (s)")
    axes[-1, 1].set_xlabel("t (s)")
    fig.suptitle("Virtual control inputs of the position loop (paper Fig. 6)", y=0.99)
    _legend(fig, kinds, t_on=t_on)
    save(fig, "fig6_virtual_controls.png")

    # Roll and pitch inputs U2, U3: one row per controller, so none hides another, with the limits
    fig, axes = plt.subplots(len(kinds), 2, figsize=(11, 1.9 * len(kinds) + 1.2), sharex=True, sharey=True, squeeze=False)
    for row, k in enumerate(kinds):
        r = results[k]
        for col, (u, name) in enumerate((("U2", "U2 roll"), ("U3", "U3 pitch"))):
            ax = axes[row, col]
            ax.plot(r.t, r.U[:, 1 + col], color=COLORS.get(k), lw=0.7)
            for sign in (1, -1):
                ax.axhline(sign * INPUT_LIMITS[u], color="k", ls="--", lw=0.8)
            _mark_onset(ax, t_on)
            ax.grid(alpha=0.3)
            late = r.t > (t_on if t_on is not None and math.isfinite(t_on) else 0.0)
            sd = float(np.std(r.U[late, 1 + col])) if np.any(late) else math.nan
            after = f"t >= {t_on:g} s" if t_on is not None and math.isfinite(t_on) else "the whole run"
            ax.text(0.99, 0.95, f"{LABELS.get(k, k)}: σ over {after} {sd:.2f} N", transform=ax.transAxes, ha="right",
                    va="top", fontsize=8, bbox=dict(fc="white", ec="none", alpha=0.8))
            if row == 0:
                ax.set_title(f"{name} (N)", fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    # the ±5 N lines are the limits the tuning cost penalises (methods.md#tuning-procedure), not an actuator's:
    # nothing in the loop clips U2, U3 there, so a law may pass them, and the title says so
    fig.suptitle(f"Roll and pitch inputs (lift differences), one row per controller; dashed: ±{INPUT_LIMITS['U2']:g} N, "
                 "the limit the tuning penalises (not enforced in the loop)", y=1.0)
    fig.tight_layout()
    save(fig, "fig6b_roll_pitch_inputs.png")

    # Fig. 7 - yaw moment U4
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for k, r in results.items():
        ax.plot(r.t, r.U[:, 3], color=COLORS.get(k), lw=1.1)
    _mark_onset(ax, t_on)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("U4 (N m)")
    ax.grid(alpha=0.3)
    ax.set_title("Yaw moment (paper Fig. 7)", pad=22)
    _legend(fig, kinds, t_on=t_on)
    save(fig, "fig7_yaw_moment.png")

    # Fig. 8 - total lift U1, full range (it is never negative), hover thrust and thrust limit marked,
    # and beside it the time after the wind's onset on its own scale
    fig, axes8 = plt.subplots(1, 2 if after_wind else 1, figsize=(11 if after_wind else 8, 3.6), squeeze=False,
                              gridspec_kw={"width_ratios": [2.2, 1] if after_wind else [1]})
    ax = axes8[0, 0]
    for n, (k, r) in reversed(list(enumerate(results.items()))):
        ax.plot(r.t, r.U[:, 0], color=COLORS.get(k), lw=1.1)
        if after_wind:  # the laws' thrusts nearly coincide here: the first on top, each its own dashes
            a = r.t >= t_on
            axes8[0, 1].plot(r.t[a], r.U[a, 0], color=COLORS.get(k), lw=1.0, ls=DASHES[n % len(DASHES)])
    if after_wind:
        axes8[0, 1].set_title(f"after the wind (t >= {t_on:g} s)", fontsize=9)
        axes8[0, 1].set_xlabel("t (s)")
        axes8[0, 1].grid(alpha=0.3)
    _mark_onset(ax, t_on)
    # hover thrust m g: half the 2 m g limit when it is given, else the thrust before the wind
    before = (first.t > 2.0) & (first.t < (t_on if t_on is not None and math.isfinite(t_on) else math.inf))
    hover = max_thrust / 2 if max_thrust is not None and math.isfinite(max_thrust) else \
        float(np.median(first.U[before, 0])) if np.any(before) else float(first.U[-1, 0])
    ax.axhline(hover, color="0.5", ls="-.", lw=0.8)
    ax.text(0.01, hover, " hover", va="bottom", fontsize=8, color="0.3", transform=ax.get_yaxis_transform())
    top = max(float(np.max(r.U[:, 0])) for r in results.values())
    if max_thrust is not None and math.isfinite(max_thrust):
        ax.axhline(max_thrust, color="k", ls="--", lw=0.8)
        ax.text(0.01, max_thrust, " 2 m g: the tuning's thrust limit (not enforced in the loop)", va="bottom", fontsize=8,
                transform=ax.get_yaxis_transform())
        top = max(top, max_thrust)
    ax.set_ylim(0, 1.08 * top)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("U1 (N)")
    ax.grid(alpha=0.3)
    ax.set_title("Total lift (paper Fig. 8)", pad=22)
    _legend(fig, kinds, t_on=t_on, dashed=after_wind)
    save(fig, "fig8_total_lift.png")

    # Sliding variables |s| on a log axis (they span many decades); PID has none
    smk = [k for k in kinds if k != "pid"]
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.8), sharex=True)
    names = ["s_x", "s_y", "s_z", "s_φ", "s_θ", "s_ψ"]
    # drawn in reverse so that the first law (GFTSMC in the paper's order) lies on top, each with its
    # own dash pattern: where two laws' |s| coincide, both stay visible
    for j, ax in enumerate(axes.flat):
        for n, k in reversed(list(enumerate(smk))):
            r = results[k]
            data = r.s_position[:, j] if j < 3 else r.s_attitude[:, j - 3]
            ax.semilogy(r.t, np.maximum(np.abs(data), 1e-9), color=COLORS.get(k), lw=0.9 if n == 0 else 0.8,
                        ls=DASHES[n % len(DASHES)], zorder=3 + len(smk) - n)
        _mark_onset(ax, t_on)
        ax.set_ylim(1e-9, None)
        ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(numticks=6))
        ax.set_title(f"|{names[j]}|", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    unit = ("units: GFTSMC and SMC s = ė + ..., m/s (top) and rad/s (bottom); NTSMC s = e + ..., m and rad"
            + ("; PID has no sliding variable and is not shown" if "pid" in kinds else ""))
    fig.suptitle("Sliding variables |s| (log scale, floored at 1e-9)\n" + unit, y=1.02, fontsize=10)
    _legend(fig, smk, t_on=t_on, dashed=True)
    save(fig, "fig9_sliding_variables.png")
    return paths


def animate(results: Mapping[str, Result], path: Path, fps: int = 20, trail: float = 1.5,
            progress: bool = False) -> Path:
    """An animated GIF of every vehicle flying its run, with a fading trail of ``trail`` seconds
    and the reference dashed; one frame per 1/fps s of simulated time (matplotlib's Pillow
    writer, no external program). ``progress``: a bar of the frames drawn (it takes a while)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    kinds = list(results)
    first = results[kinds[0]]
    t_end = min(float(r.t[-1]) for r in results.values())
    times = np.arange(0.0, t_end + 1e-12, 1.0 / fps)
    fig = plt.figure(figsize=(5.6, 4.8), dpi=80)
    ax = fig.add_subplot(projection="3d")
    allpos = np.vstack([r.state[:, :3] for r in results.values()] + [first.reference[:, :3]])
    lo, hi = allpos.min(axis=0), allpos.max(axis=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.set_zlabel("z (m)", fontsize=8)
    tidy_3d(ax)
    ax.plot(first.reference[:, 0], first.reference[:, 1], first.reference[:, 2], "k--", lw=0.8, alpha=0.5)
    trails = {k: ax.plot([], [], [], color=COLORS.get(k), lw=1.6, label=LABELS.get(k, k))[0] for k in kinds}
    heads = {k: ax.plot([], [], [], "o", color=COLORS.get(k), ms=6)[0] for k in kinds}
    title = ax.set_title("")
    ax.legend(loc="upper left", fontsize=8, frameon=False)

    def frame(i: int):
        t = times[i]
        for k, r in results.items():
            j = int(np.searchsorted(r.t, t, side="right")) - 1
            j0 = int(np.searchsorted(r.t, t - trail))
            p = r.state[j0:j + 1, :3]
            trails[k].set_data_3d(p[:, 0], p[:, 1], p[:, 2])
            heads[k].set_data_3d(p[-1:, 0], p[-1:, 1], p[-1:, 2])
        title.set_text(f"t = {t:4.1f} s")
        return [*trails.values(), *heads.values(), title]

    anim = FuncAnimation(fig, frame, frames=len(times), blit=False)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(times), unit="frame", desc="flight.gif")
    try:
        anim.save(str(path), writer=PillowWriter(fps=fps),
                  progress_callback=(lambda i, n: bar.update(1)) if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    plt.close(fig)
    return path


def report_markdown(metrics: Mapping[str, Mapping], figure_paths: Sequence[Path], scenario_text: str,
                    header: str, variation_window: Tuple[float, float] = (1.0, 5.0)) -> str:
    """report.md; ``variation_window`` (s) is the scenario's MetricSettings window of the total
    variation, said in the table's header (the peaks are over the whole run)."""
    w = f"{variation_window[0]:g}-{variation_window[1]:g} s"
    lines = ["# quadsmc comparison report", "", header, "",
             "## Table 2 - settling time before the wind (s)", "",
             markdown_table(metrics, "settling_time", SETTLING_CHANNELS, "s"), "",
             "## Table 3 - maximum error after the wind starts", "",
             markdown_table(metrics, "max_disturbance_error", DISTURBANCE_CHANNELS, "m"), "",
             "## Steady offset - signed mean error after the wind starts (m)", "",
             markdown_table(metrics, "mean_disturbance_error", DISTURBANCE_CHANNELS, "m", reference=""), "",
             "## Chattering index and peaks", "",
             f"| controller | TV U2 over {w} (N) | TV U3 over {w} (N) | peak U1 over the run (N) "
             "| peak rotor speed over the run (rad/s) | status |", "|---|---:|---:|---:|---:|---|"]
    for k, m in metrics.items():
        lines.append(f"| {LABELS.get(k, k)} | {_fmt(m['control_variation']['U2'], 3)} | {_fmt(m['control_variation']['U3'], 3)} "
                     f"| {_fmt(m['peak_abs_U']['U1'], 2)} | {_fmt(m['peak_rotor_speed'], 1)} | {m.get('status', '')} |")
    lines.append("")
    if figure_paths:  # no empty heading when the figures were not written
        lines += ["## Figures", ""]
    for p in figure_paths:
        lines += [f"![{p.stem}]({p.name})", ""]
    lines += ["## Scenario", "", "```toml", scenario_text.strip(), "```", ""]
    return "\n".join(lines)


def montecarlo_figures(table, out: Path, drawn: Sequence[str]) -> List[Path]:
    """Box plots of settling time and disturbance error per controller and channel, and a scatter
    of the disturbance error against the drawn parameter it depends on most (|Spearman rho|)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths: List[Path] = []
    kinds = list(dict.fromkeys(table["controller"]))
    for key, chans, unit, title, name in (
            ("settling_time", SETTLING_CHANNELS, "s", "Settling time before the wind", "mc_settling_time.png"),
            ("max_disturbance_error", DISTURBANCE_CHANNELS, "m", "Maximum error after the wind starts", "mc_disturbance_error.png")):
        fig, axes = plt.subplots(1, len(chans), figsize=(3.6 * len(chans), 3.9), sharey=False)
        for ax, ch in zip(np.atleast_1d(axes), chans):
            cols = [table[table["controller"] == k][f"{key}_{ch}"].to_numpy(dtype=float) for k in kinds]
            data = [c[np.isfinite(c)] for c in cols]
            # an empty box cannot be drawn: a controller that never settled gets a label instead
            bp = ax.boxplot([d if d.size else [np.nan] for d in data], patch_artist=True, widths=0.6)
            for patch, k in zip(bp["boxes"], kinds):
                patch.set_facecolor(COLORS.get(k, "0.7"))
                patch.set_alpha(0.7)
            labels = [LABELS.get(k, k) for k in kinds]
            if key == "settling_time":
                labels = [f"{lab}\n{d.size}/{c.size}" for lab, d, c in zip(labels, data, cols)]
                for i, d in enumerate(data):
                    if d.size == 0:
                        ax.text(i + 1, 0.5, "never\nsettled", ha="center", va="center", fontsize=8,
                                transform=ax.get_xaxis_transform())
            ax.set_xticks(range(1, len(kinds) + 1), labels, rotation=0 if key == "settling_time" else 30,
                          fontsize=7 if key == "settling_time" else 9)
            ax.set_title(f"{ch}", fontsize=10)
            finite = np.concatenate([d for d in data if d.size]) if any(d.size for d in data) else np.array([])
            if finite.size and finite.min() > 0 and finite.max() / finite.min() > 3:
                ax.set_yscale("log")  # one slow controller would squash the others' boxes
                plain_log_ticks(ax.yaxis)
            ax.set_ylabel(f"{key.replace('_', ' ')} ({unit})" if ch == chans[0] else "")
            ax.grid(alpha=0.3, axis="y")
        note = ("; boxes cover the settled runs only, settled/all under each name" if key == "settling_time" else "")
        fig.suptitle(f"{title} over {table['run'].nunique()} Monte Carlo runs{note}", fontsize=10)
        fig.tight_layout()
        p = out / name
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)

    target = "max_disturbance_error_x"
    best, best_rho = None, -1.0
    for col in drawn:
        if table[col].nunique() < 2:
            continue
        rho = abs(table[[col, target]].rank().corr().iloc[0, 1])
        if np.isfinite(rho) and rho > best_rho:
            best, best_rho = col, rho
    if best is not None:
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        for k in kinds:
            g = table[table["controller"] == k]
            ax.scatter(g[best], g[target], s=10, alpha=0.6, color=COLORS.get(k), label=LABELS.get(k, k))
        units = {"mass": "kg", "Ixx": "kg m²", "Iyy": "kg m²", "Izz": "kg m²", "arm_length": "m", "thrust_coeff": "N s²",
                 "drag_coeff": "N m s²", "rotor_inertia": "kg m²", "motor_time_constant": "s", "wind_sigma": "m/s²",
                 "t_on": "s"}
        ax.set_xlabel(f"{best} drawn (factor on the nominal steady wind)" if best == "steady_wind"
                      else f"{best} drawn ({units.get(best, '')})")
        ax.set_ylabel("max error after the wind, x (m)")
        ax.set_title(f"Disturbance error vs the most influential drawn parameter (|Spearman ρ| = {best_rho:.2f})", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(frameon=False)
        fig.tight_layout()
        p = out / "mc_scatter.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
    return paths


def robustness_figure(curves, path: Path) -> Path:
    """The robustness curves of quadsmc.robust.curves: maximum error after the wind and steady z
    offset against the plant's mass error and against the wind magnitude and, in a flight loop, against
    the loop rate, the sensor noise and the latency (factors on the stack's own), one line per
    controller (log scale: the controllers differ by orders of magnitude)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [("mass", "plant mass error (%), controllers keep the nominal model", 100.0),
              ("wind", "steady wind per axis (m/s²)", 1.0),
              ("rate", "loop rates (x the stack's)", 1.0), ("noise", "sensor noise (x the stack's)", 1.0),
              ("latency", "position latency (x the stack's)", 1.0)]
    panels = [p for p in panels if (curves["curve"] == p[0]).any()]
    fig, axes = plt.subplots(2, len(panels), figsize=(5 * len(panels), 7), sharex="col", squeeze=False)
    for col, (curve, xlabel, scale) in enumerate(panels):
        part = curves[curves["curve"] == curve]
        for row, (metric, ylabel) in enumerate((("max_error", "max error after the wind (m)"),
                                                ("z_offset", "steady z offset |mean e_z| (m)"))):
            ax = axes[row, col]
            for k in dict.fromkeys(part["controller"]):
                c = part[part["controller"] == k].sort_values("x")
                y = c[metric].to_numpy(dtype=float)
                ax.plot(scale * c["x"].to_numpy(dtype=float), np.where(np.isfinite(y), y, np.nan), "o-", ms=3,
                        color=COLORS.get(k), label=LABELS.get(k, k))
            ax.set_yscale("log")
            if curve == "rate":
                ax.set_xscale("log", base=2)
            plain_log_ticks(ax.yaxis)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_ylabel(ylabel)
            if row == 1:
                ax.set_xlabel(xlabel)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Robustness curves (mean over noise seeds; a missing point: every seed diverged)")
    return save(fig, path, dpi=110)


def formation_figure(results, path: Path, others=(), t_on: Optional[float] = None) -> Path:
    """A formation run per controller (quadsmc.formation): the first one's trajectories with the
    slots (3-D), the closest pair against time with d_min, and the largest distance from a slot.
    ``others``: more (result, line style, label) curves for the closest-pair panel, in black;
    ``t_on``: the wind's onset, marked on the formation error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 4.4))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    first_kind, first = next(iter(results.items()))
    n = first.positions.shape[1]
    for i in range(n):
        ax.plot(*first.positions[:, i].T, lw=0.7, color=f"C{i % 10}")
        ax.plot(*first.slot_positions[:, i].T, lw=0.5, ls="--", color="0.6")
    ax.set_title(f"{LABELS.get(first_kind, first_kind)}: {n} vehicles (dashed: slots)", fontsize=9)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)  # z (m) on the vertical axis: its label would overlap the next panel
    tidy_3d(ax)
    bx = fig.add_subplot(1, 3, 2)
    cx = fig.add_subplot(1, 3, 3)
    for kind, r in results.items():
        bx.plot(r.t, r.min_distance_log, color=COLORS.get(kind), lw=1.0, label=LABELS.get(kind, kind))
        e = np.linalg.norm(r.positions - r.slot_positions, axis=2).max(axis=1)
        cx.semilogy(r.t, np.maximum(e, 1e-5), color=COLORS.get(kind), lw=1.0, label=LABELS.get(kind, kind))
    plain_log_ticks(cx.yaxis)
    for r, style, label in others:
        bx.plot(r.t, r.min_distance_log, color="black", ls=style, lw=1.0, label=label)
    bx.axhline(first.d_min, color="red", ls=":", lw=0.9, label=f"d_min = {first.d_min:g} m")
    bx.set_ylim(0, None)
    bx.set_xlabel("t (s)")
    bx.set_ylabel("closest pair (m)")
    bx.set_title("Minimum inter-vehicle distance", fontsize=9)
    if t_on is not None and math.isfinite(t_on):
        cx.axvline(t_on, color="0.4", ls=":", lw=0.8)
    cx.set_xlabel("t (s)")
    cx.set_ylabel("largest distance from a slot (m)")
    cx.set_title("Formation error" + (f" (wind from {t_on:g} s)" if t_on is not None and math.isfinite(t_on) else ""),
                 fontsize=9)
    for a in (bx, cx):
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=7)
    return save(fig, path, dpi=110)


def formation_animation(result, path: Path, fps: int = 20, frames: int = 200) -> Path:
    """The formation seen from above (x-y), vehicles as dots and slots as rings, d_min drawn round
    each vehicle; a GIF of at most `frames` frames."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    p, s = result.positions, result.slot_positions
    idx = np.unique(np.linspace(0, len(result.t) - 1, min(frames, len(result.t))).astype(int))
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    lo = np.minimum(p[..., :2].min(axis=(0, 1)), s[..., :2].min(axis=(0, 1))) - 0.3
    hi = np.maximum(p[..., :2].max(axis=(0, 1)), s[..., :2].max(axis=(0, 1))) + 0.3
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    slots = ax.scatter(s[0, :, 0], s[0, :, 1], s=60, facecolors="none", edgecolors="0.6")
    dots = ax.scatter(p[0, :, 0], p[0, :, 1], s=12, color="C0")
    title = ax.set_title("")

    def frame(k):
        i = idx[k]
        dots.set_offsets(p[i, :, :2])
        slots.set_offsets(s[i, :, :2])
        title.set_text(f"t = {result.t[i]:.2f} s, closest pair {result.min_distance_log[i]:.3f} m (d_min {result.d_min:g})")
        return dots, slots, title

    FuncAnimation(fig, frame, frames=len(idx), blit=False).save(str(path), writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path
