"""The objectives every study shares (docs/methods.md#tuned-parameters, methods.md#robust-tuning): the per-run tuning cost, its
aggregation over scenarios (the mean, or mean + CVaR of the worst tenth), the chattering-priced
variant of methods.md#chattering-metrics, the control effort TV(U2) + TV(U3), and the metrics of a time
series another simulator produced (series_metrics: RotorPy, the firmware in the loop). The tuner, the verdict under
uncertainty, the Pareto fronts and the formation summary read them here, so that a cost is
written once."""

from __future__ import annotations

import math
from typing import Callable, Dict, List, Mapping, Sequence, Tuple

import numpy as np

# The same limits for every controller.
LIMITS = {"U1": 2.0 * 0.65 * 9.81, "U2": 5.0, "U3": 5.0, "U4": 0.3}  # N, N, N, N m
TV_WEIGHT = 0.01  # cost per newton of total variation of U2 and U3 (chattering)
FAILED = 1e6  # the cost of a diverged run or an invalid parameter set


def effort(metrics: Mapping) -> float:
    """The control effort of one run: the total variation of U2 plus U3 over the metric window
    (N; docs/methods.md#metrics), the chattering index every study reports."""
    return metrics["control_variation"]["U2"] + metrics["control_variation"]["U3"]


RISKS = ("mean", "cvar")
LIMIT_MODES = ("penalty", "saturation")
CVAR_SHARE = 0.1  # the worst tenth of the scenarios (docs/methods.md#robust-tuning)


COSTS = ("tv", "chattering")
# The chattering-priced cost (docs/methods.md#chattering-in-the-cost): per unit share of samples at a
# rotor limit, and per unit share of U2's and U3's power above the chatter frequency.
SATURATION_WEIGHT = 10.0
HIGH_FREQUENCY_WEIGHT = 10.0


def chattering_figures(m: Mapping) -> Tuple[float, float]:
    """A run's saturation share and the mean high-frequency share of U2 and U3
    (docs/methods.md#chattering-metrics; a NaN share, a constant command, counts as 0)."""
    hf = 0.5 * (m["high_frequency_share"]["U2"] + m["high_frequency_share"]["U3"])
    return float(m["saturation_share"]), float(hf) if math.isfinite(hf) else 0.0


def scenario_costs(metrics_list: Sequence[dict], statuses: Sequence[str], limits: str = "penalty",
                   cost: str = "tv", saturation_weight: float = SATURATION_WEIGHT,
                   high_frequency_weight: float = HIGH_FREQUENCY_WEIGHT) -> List[float]:
    """The cost of each run: Σ ITAE(x, y, z, ψ) + w_tv (TV(U2) + TV(U3)), plus, with
    ``limits="penalty"``, 10 × the relative excess of each peak input over LIMITS; FAILED for a
    diverged run. With ``limits="saturation"`` the limits act in the loop (the rotor model's speed
    limits, docs/methods.md#input-limits) and are not penalised again. ``cost="chattering"`` adds
    ``saturation_weight`` × the run's share of samples at a rotor limit and ``high_frequency_weight``
    × the mean share of U2's and U3's power above the chatter frequency (docs/methods.md#chattering-in-the-cost):
    dimensionless, so they price chattering alike on a 32 g and a 650 g vehicle, where TV in newtons does not."""
    if cost not in COSTS:
        raise ValueError(f"cost must be one of {', '.join(COSTS)} (got {cost!r})")
    out = []
    for m, status in zip(metrics_list, statuses):
        if status != "ok":
            out.append(FAILED)
            continue
        itae = sum(m["itae"][c] for c in ("x", "y", "z", "yaw"))
        tv = effort(m)
        over = sum(max(0.0, m["peak_abs_U"][u] / lim - 1.0) for u, lim in LIMITS.items()) if limits == "penalty" else 0.0
        c = itae + TV_WEIGHT * tv + 10.0 * over
        if cost == "chattering":
            sat, hf = chattering_figures(m)
            c += saturation_weight * sat + high_frequency_weight * hf
        out.append(c)
    return out


def chattering_objective(saturation_weight: float = SATURATION_WEIGHT, high_frequency_weight: float = HIGH_FREQUENCY_WEIGHT,
                         risk: str = "mean",
                         limits: str = "saturation") -> Tuple[str, Callable[[Sequence[dict]], Tuple[float, dict]]]:
    """An ``objective`` for ``tune`` with chattering priced by weights of one's own (the robust fronts of
    quadsmc.pareto sweep them): each run's ``scenario_costs(cost="chattering")`` with these weights,
    aggregated by ``risk``; the two chattering figures are kept with each trial."""
    for name, w in (("saturation_weight", saturation_weight), ("high_frequency_weight", high_frequency_weight)):
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w < 0:
            raise ValueError(f"{name} must be a finite number >= 0 (got {w!r})")
    if risk not in RISKS:
        raise ValueError(f"risk must be one of {', '.join(RISKS)} (got {risk!r})")
    if limits not in LIMIT_MODES:
        raise ValueError(f"limits must be one of {', '.join(LIMIT_MODES)} (got {limits!r})")

    def f(runs: Sequence[dict]):
        ms, sts = [r["metrics"] for r in runs], [r["status"] for r in runs]
        costs = scenario_costs(ms, sts, limits, "chattering", saturation_weight, high_frequency_weight)
        ok = [chattering_figures(m) for m, st in zip(ms, sts) if st == "ok"]
        figures = {"saturation_share": float(np.mean([s for s, _ in ok])) if ok else float("nan"),
                   "high_frequency_share": float(np.mean([h for _, h in ok])) if ok else float("nan")}
        return aggregate(costs, risk), figures

    return (f"chattering(sat={saturation_weight:g},hf={high_frequency_weight:g},{risk},{limits})", f)


def aggregate(costs: Sequence[float], risk: str = "mean") -> float:
    """``mean``: the mean cost (a diverged run makes it FAILED). ``cvar``: the mean plus the mean
    of the worst CVAR_SHARE of the scenarios (at least one), docs/methods.md#robust-tuning: a controller
    that is good on average but fails on a tenth of the vehicles pays for that tenth twice."""
    c = np.asarray(costs, dtype=float)
    if np.any(c >= FAILED):
        return FAILED
    if risk == "mean":
        return float(c.mean())
    k = max(1, int(math.ceil(CVAR_SHARE * len(c))))
    return float(c.mean() + np.sort(c)[-k:].mean())


def cost_of(metrics_list: Sequence[dict], statuses: Sequence[str], risk: str = "mean", limits: str = "penalty",
            cost: str = "tv") -> float:
    """The tuning cost of one controller over the tuning scenarios (see the module docstring)."""
    return aggregate(scenario_costs(metrics_list, statuses, limits, cost), risk)


def series_metrics(t, errors, t_on: float, tol: float = 0.01) -> Dict[str, float]:
    """docs/methods.md#metrics on a time series a simulator other than quadsmc's produced (RotorPy, the
    firmware in the loop): settling per channel (the columns of ``errors``: x, y, z and, if given,
    yaw) before ``t_on``, and the largest position error after it (the worst of x, y, z). The C++
    metrics compute the same from every step of quadsmc's own runs."""
    t, errors = np.asarray(t, dtype=float), np.asarray(errors, dtype=float)
    before, after = t < t_on, t >= t_on
    out: Dict[str, float] = {}
    for i, ch in enumerate(("x", "y", "z", "yaw")[:errors.shape[1]]):
        bad = np.nonzero(np.abs(errors[before, i]) > tol)[0]  # |e| = tol counts as settled
        out[f"settling_{ch}"] = 0.0 if len(bad) == 0 else (math.inf if bad[-1] == before.sum() - 1 else float(t[bad[-1] + 1]))
    out["max_error"] = float(np.max(np.abs(errors[after, :3]))) if after.any() else math.nan
    return out
