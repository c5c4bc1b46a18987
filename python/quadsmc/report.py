"""The paper comparison as tables, figures, CSV, JSON and a Markdown report (issue 3).

Tables follow the paper: Table 2 is the settling time ("steady-state convergence time") per
channel before the wind, Table 3 the maximum error after the wind starts; each with the paper's
improvement percentage of GFTSMC over every other controller, 100 (1 - m_GFTSMC / m_other).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Sequence

import numpy as np

from ._simulate import Result

COLORS = {"gftsmc": "#d62728", "ntsmc": "#1f77b4", "smc": "#2ca02c", "pid": "#9467bd"}
LABELS = {"gftsmc": "GFTSMC", "ntsmc": "NTSMC", "smc": "SMC", "pid": "PID"}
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
    if reference in metrics:
        for k in kinds:
            if k == reference:
                continue
            row = [improvement(metrics[reference][key][c], metrics[k][key][c]) for c in channels]
            lines.append(f"{'vs ' + LABELS.get(k, k) + ' (%)':<16}" + "".join(f"{_fmt(v, 1):>14}" for v in row))
    return "\n".join(lines)


def tables(metrics: Mapping[str, Mapping]) -> str:
    t2 = table(metrics, "settling_time", SETTLING_CHANNELS, "s",
               "Table 2 - settling time before the wind (|e| <= tol until t_on); GFTSMC improvement below")
    t3 = table(metrics, "max_disturbance_error", DISTURBANCE_CHANNELS, "m",
               "Table 3 - maximum error after the wind starts; GFTSMC improvement below")
    return t2 + "\n\n" + t3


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
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_safe(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


def write_json(path: Path, payload: dict) -> None:
    path.write_text(json.dumps(_json_safe(payload), indent=2) + "\n")


# ------------------------------------------------------------------------------------------------
# Figures


def _mark_onset(ax, t_on: Optional[float]) -> None:
    if t_on is not None and math.isfinite(t_on):
        ax.axvline(t_on, color="0.4", ls=":", lw=1.0)


def _legend(fig, kinds: Iterable[str], with_reference: bool = False, t_on: Optional[float] = None) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=COLORS.get(k, "k"), lw=1.6, label=LABELS.get(k, k)) for k in kinds]
    if with_reference:
        handles.insert(0, Line2D([], [], color="k", ls="--", lw=1.2, label="reference"))
    if t_on is not None and math.isfinite(t_on):
        handles.append(Line2D([], [], color="0.4", ls=":", lw=1.0, label=f"wind on ({t_on:g} s)"))
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), frameon=False, bbox_to_anchor=(0.5, 0.0))


def figures(results: Mapping[str, Result], out: Path, t_on: Optional[float], tol: float = 0.01) -> List[Path]:
    """Writes the paper's Figures 3–8 and the sliding variables as PNG; returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = list(results)
    paths: List[Path] = []

    def save(fig, name: str) -> None:
        p = out / name
        fig.savefig(p, dpi=110, bbox_inches="tight")
        plt.close(fig)
        paths.append(p)

    first = results[kinds[0]]

    # Fig. 3 - 3D trajectory with the reference
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(first.reference[:, 0], first.reference[:, 1], first.reference[:, 2], "k--", lw=1.2)
    for k, r in results.items():
        ax.plot(r.state[:, 0], r.state[:, 1], r.state[:, 2], color=COLORS.get(k), lw=1.2)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("3D trajectory (paper Fig. 3)", pad=18)
    _legend(fig, kinds, with_reference=True)
    save(fig, "fig3_trajectory_3d.png")

    # Fig. 4 - x/y/z tracking errors, with a zoom on the transient beside each
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex="col", gridspec_kw={"width_ratios": [2.2, 1]})
    for i, name in enumerate(("x", "y", "z")):
        ax, zoom = axes[i]
        for k, r in results.items():
            ax.plot(r.t, r.error[:, i], color=COLORS.get(k), lw=1.1)
            w = r.t <= 3.0
            zoom.plot(r.t[w], r.error[w, i], color=COLORS.get(k), lw=1.1)
        _mark_onset(ax, t_on)
        ax.set_ylabel(f"e_{name} (m)")
        ax.grid(alpha=0.3)
        zoom.axhspan(-tol, tol, color="0.85", lw=0)
        zoom.set_ylim(-5 * tol, 5 * tol)
        zoom.set_xlim(0, 3)
        zoom.grid(alpha=0.3)
        if i == 0:
            zoom.set_title(f"zoom: 0-3 s, settling band ±{tol:g} m (grey)", fontsize=9)
    axes[-1, 0].set_xlabel("t (s)")
    axes[-1, 1].set_xlabel("t (s)")
    fig.suptitle("Position tracking errors (paper Fig. 4)", y=0.98)
    _legend(fig, kinds, t_on=t_on)
    save(fig, "fig4_position_errors.png")

    # Fig. 5 - yaw error
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for k, r in results.items():
        ax.plot(r.t, r.error[:, 3], color=COLORS.get(k), lw=1.2)
    _mark_onset(ax, t_on)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("e_ψ (rad)")
    ax.grid(alpha=0.3)
    inset = ax.inset_axes([0.55, 0.35, 0.42, 0.55])
    for k, r in results.items():
        w = r.t <= 2.0
        inset.plot(r.t[w], r.error[w, 3], color=COLORS.get(k), lw=1.0)
    inset.axhspan(-tol, tol, color="0.85", lw=0)
    inset.set_ylim(-0.1, 0.55)
    inset.set_title("zoom 0-2 s", fontsize=7)
    inset.tick_params(labelsize=7)
    ax.set_title("Yaw tracking error (paper Fig. 5)", pad=22)
    _legend(fig, kinds, t_on=t_on)
    save(fig, "fig5_yaw_error.png")

    # Fig. 6 - virtual control inputs u = p_dd_d + v_p (position loop)
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, ("x", "y", "z"))):
        for k, r in results.items():
            ax.plot(r.t, r.virtual_control[:, i], color=COLORS.get(k), lw=1.0)
        _mark_onset(ax, t_on)
        ax.set_ylabel(f"u_{name} (m/s²)")
        ax.grid(alpha=0.3)
        lim = max(np.percentile(np.abs(r.virtual_control[r.t > 0.5, i]), 99.5) for r in results.values())
        ax.set_ylim(-1.3 * lim - 0.1, 1.3 * lim + 0.1)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Virtual control inputs of the position loop (paper Fig. 6), t > 0.5 s scale", y=0.98)
    _legend(fig, kinds, t_on=t_on)
    save(fig, "fig6_virtual_controls.png")

    # Roll and pitch inputs U2, U3 (the chattering index is their total variation)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, ("U2 roll", "U3 pitch"))):
        for k, r in results.items():
            ax.plot(r.t, r.U[:, 1 + i], color=COLORS.get(k), lw=0.9)
        _mark_onset(ax, t_on)
        ax.set_ylabel(f"{name} (N)")
        ax.grid(alpha=0.3)
        lim = max(np.percentile(np.abs(r.U[r.t > 0.5, 1 + i]), 99.5) for r in results.values())
        ax.set_ylim(-1.3 * lim - 0.05, 1.3 * lim + 0.05)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("Roll and pitch inputs (lift differences), t > 0.5 s scale", y=0.98)
    _legend(fig, kinds, t_on=t_on)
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

    # Fig. 8 - total lift U1
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for k, r in results.items():
        ax.plot(r.t, r.U[:, 0], color=COLORS.get(k), lw=1.1)
    _mark_onset(ax, t_on)
    hover = float(np.median(first.U[first.t > 2.0, 0])) if np.any(first.t > 2.0) else float(first.U[-1, 0])
    lim = max(np.percentile(np.abs(r.U[r.t > 0.5, 0] - hover), 99.5) for r in results.values())
    ax.set_ylim(hover - 1.5 * lim - 0.2, hover + 1.5 * lim + 0.2)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("U1 (N)")
    ax.grid(alpha=0.3)
    ax.set_title("Total lift (paper Fig. 8), t > 0.5 s scale", pad=22)
    _legend(fig, kinds, t_on=t_on)
    save(fig, "fig8_total_lift.png")

    # Sliding variables (symmetric log scale: they span many decades)
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.5), sharex=True)
    names = [("s_x", "m/s"), ("s_y", "m/s"), ("s_z", "m/s"), ("s_φ", "rad/s"), ("s_θ", "rad/s"), ("s_ψ", "rad/s")]
    for j, ax in enumerate(axes.flat):
        for k, r in results.items():
            if k == "pid":
                continue  # the PID's 's' is its integrator, not a sliding variable
            data = r.s_position[:, j] if j < 3 else r.s_attitude[:, j - 3]
            ax.plot(r.t, data, color=COLORS.get(k), lw=0.9)
        _mark_onset(ax, t_on)
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.set_title(f"{names[j][0]} ({names[j][1]})", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle("Sliding variables (symlog, linear within ±1e-3); units m/s and rad/s (NTSMC: m and rad)", y=0.98)
    _legend(fig, [k for k in kinds if k != "pid"], t_on=t_on)
    save(fig, "fig9_sliding_variables.png")
    return paths


def report_markdown(metrics: Mapping[str, Mapping], figure_paths: Sequence[Path], scenario_text: str,
                    header: str) -> str:
    lines = ["# quadsmc comparison report", "", header, "",
             "## Table 2 - settling time before the wind (s)", "",
             markdown_table(metrics, "settling_time", SETTLING_CHANNELS, "s"), "",
             "## Table 3 - maximum error after the wind starts", "",
             markdown_table(metrics, "max_disturbance_error", DISTURBANCE_CHANNELS, "m"), "",
             "## Chattering index and peaks", "",
             "| controller | TV U2 (N) | TV U3 (N) | peak U1 (N) | peak rotor speed (rad/s) | status |", "|---|---:|---:|---:|---:|---|"]
    for k, m in metrics.items():
        lines.append(f"| {LABELS.get(k, k)} | {_fmt(m['control_variation']['U2'], 3)} | {_fmt(m['control_variation']['U3'], 3)} "
                     f"| {_fmt(m['peak_abs_U']['U1'], 2)} | {_fmt(m['peak_rotor_speed'], 1)} | {m.get('status', '')} |")
    lines += ["", "## Figures", ""]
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
        fig, axes = plt.subplots(1, len(chans), figsize=(3.2 * len(chans), 3.8), sharey=False)
        for ax, ch in zip(np.atleast_1d(axes), chans):
            data = [table[table["controller"] == k][f"{key}_{ch}"].replace([np.inf], np.nan).dropna().to_numpy() for k in kinds]
            bp = ax.boxplot(data, patch_artist=True, widths=0.6)
            for patch, k in zip(bp["boxes"], kinds):
                patch.set_facecolor(COLORS.get(k, "0.7"))
                patch.set_alpha(0.7)
            ax.set_xticks(range(1, len(kinds) + 1), [LABELS.get(k, k) for k in kinds], rotation=30)
            ax.set_title(f"{ch}", fontsize=10)
            ax.set_ylabel(f"{key.replace('_', ' ')} ({unit})" if ch == chans[0] else "")
            ax.grid(alpha=0.3, axis="y")
        fig.suptitle(f"{title} over {table['run'].nunique()} Monte Carlo runs (never-settled runs left out)")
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
        ax.set_xlabel(f"{best} (drawn)")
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
