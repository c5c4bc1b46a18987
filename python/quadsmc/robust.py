"""The verdict under uncertainty (docs/methods.md#uncertainty): every controller judged on the vehicles and
winds it will meet, keeping the nominal model it was designed with.

* :class:`UncertaintySet` names what the model does not know and its ranges (the plant's mass,
  inertias, rotor inertia, thrust and drag coefficients; the steady wind's magnitude and sign per
  axis; the noise level; the motor time constant; a small initial offset). ``[uncertainty]`` in a
  scenario file states a user's own.
* :func:`robust_scenario` is the scenario the draws perturb: the paper's, with the input limits
  entering as saturation (the rotor model with its speed limits, docs/theory.md#actuators).
* :func:`draws` makes seeded, reproducible draws; the same draws are run for every controller
  (paired), and :func:`held_out` uses a stream of its own that the tuner never sees.
* :func:`verdict` gives, for each metric, the median and 90th percentile over the draws with 95 %
  bootstrap intervals, and for each pair of controllers the share of draws in which one beats the
  other, with its interval. A controller wins a metric only where every such interval against it
  excludes a tie.
* :func:`curves` gives the robustness curves: the maximum error after the wind and the steady z
  offset against the plant's mass error and against the wind magnitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core
from . import objectives as ob

# The uncertainty model lives in quadsmc.uncertainty; named here too, where the verdict's users look.
from .uncertainty import (DEFAULT_RANGES, apply, DESIGNS, FACTORS, HELD_OUT_STREAM, TRAINING_STREAM,  # noqa: F401
                          UNSATURATED_OMEGA_MAX, VALIDATION_STREAM, Draw, Range, UncertaintySet, draws, held_out,
                          nominal_models, robust_scenario, training)


METRICS = {  # name: (description, unit); lower is better for every one
    "settling_x": ("settling time x before the wind", "s"),
    "settling_y": ("settling time y", "s"),
    "settling_z": ("settling time z", "s"),
    "settling_yaw": ("settling time yaw", "s"),
    "max_error": ("maximum position error after the wind (worst of x, y, z)", "m"),
    "z_offset": ("steady z offset after the wind, |mean e_z|", "m"),
    "tv": ("total variation of U2 + U3 (chattering)", "N"),
    "peak_roll_pitch": ("peak |U2|, |U3| applied", "N"),
    # the flight loop's (docs/methods.md#chattering-metrics, theory.md#kalman-filter)
    "saturation_share": ("share of samples at a rotor limit", "1"),
    "high_frequency_share": ("mean share of U2's and U3's power above the chatter frequency", "1"),
    "estimation_error": ("RMS position estimation error (0 on the true state)", "m"),
}


def run_metrics(result: Mapping[str, Any]) -> Dict[str, float]:
    """The verdict's figures of one run; a diverged run is the worst value (inf) on every one."""
    if result["status"] != "ok":
        return {k: math.inf for k in METRICS}
    m = result["metrics"]
    return {"settling_x": m["settling_time"]["x"], "settling_y": m["settling_time"]["y"],
            "settling_z": m["settling_time"]["z"], "settling_yaw": m["settling_time"]["yaw"],
            "max_error": max(m["max_disturbance_error"][c] for c in ("x", "y", "z")),
            "z_offset": abs(m["mean_disturbance_error"]["z"]),
            "tv": ob.effort(m),
            "peak_roll_pitch": max(m["peak_abs_U"]["U2"], m["peak_abs_U"]["U3"]),
            "saturation_share": ob.chattering_figures(m)[0], "high_frequency_share": ob.chattering_figures(m)[1],
            "estimation_error": math.sqrt(sum(m["estimation_rms_position"][c] ** 2 for c in ("x", "y", "z")))}


def evaluate(controllers: Mapping[str, _core.Controller], scenarios: Sequence[_core.Scenario], workers: int = 2,
             engine: str = "auto") -> Dict[str, np.ndarray]:
    """Every controller on every scenario, in one batch: {kind: array (scenarios, metrics)} in
    the order of :data:`METRICS`."""
    return judge(controllers, scenarios, workers, engine)[0]


def judge(controllers: Mapping[str, _core.Controller], scenarios: Sequence[_core.Scenario], workers: int = 2,
          engine: str = "auto", limits: str = "saturation", per_run: bool = False, cost: str = "tv"):
    """:func:`evaluate`'s metrics and, from the same runs, each controller's robust cost on these
    scenarios: J = mean + CVaR10 of the per-run tuning cost (docs/methods.md#robust-tuning; ``limits`` as
    there, "penalty" adds the peak-input penalty). J is what a robust tuner minimises, so on
    held-out draws it measures how well a tuning generalises (FAILED if any run diverged); ``cost``
    as the tuner's (``"chattering"``: docs/methods.md#chattering-in-the-cost).
    ``per_run=True`` also returns each controller's per-run costs (for :func:`cost_change`)."""
    from .study import _run_chunk

    kinds = list(controllers)
    pairs = [(k, s) for k in kinds for s in scenarios]
    runs = _run_chunk([s for _, s in pairs], [controllers[k] for k, _ in pairs], workers, engine)  # the one batch runner
    out: Dict[str, list] = {k: [] for k in kinds}
    by_kind: Dict[str, list] = {k: [] for k in kinds}
    for (k, _), r in zip(pairs, runs):
        rm = run_metrics(r)
        out[k].append([rm[name] for name in METRICS])
        by_kind[k].append(r)
    each = {k: np.array(ob.scenario_costs([r.get("metrics") for r in rs], [r["status"] for r in rs], limits, cost))
            for k, rs in by_kind.items()}
    costs = {k: ob.aggregate(c, "cvar") for k, c in each.items()}
    metrics = {k: np.array(v, dtype=float) for k, v in out.items()}
    return (metrics, costs, each) if per_run else (metrics, costs)


def cost_change(before: Sequence[float], after: Sequence[float], resamples: int = 2000, seed: int = 0,
                level: float = 0.95) -> "Statistic":
    """The relative change of the robust cost J (mean + CVaR10, docs/methods.md#robust-tuning) from
    ``before`` to ``after``, two controllers' per-run costs on the same draws, with a paired
    percentile-bootstrap interval: the draws are resampled together, so the interval is that of
    the difference, not of either J. J leans on its worst tenth, a few draws; a change inside
    the interval is not one the draws can tell from their own sampling."""
    a, b = np.asarray(before, dtype=float), np.asarray(after, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or len(a) < 2:
        raise ValueError(f"before and after must be per-run costs on the same draws, at least 2 (got {a.shape}, {b.shape})")
    if not (0 < level < 1):
        raise ValueError(f"level must be in (0, 1) (got {level!r})")

    def j(c):  # rows: resamples
        k = max(1, int(math.ceil(ob.CVAR_SHARE * c.shape[-1])))
        return c.mean(axis=-1) + np.sort(c, axis=-1)[..., -k:].mean(axis=-1)

    idx = np.random.default_rng(seed).integers(0, len(a), size=(resamples, len(a)))
    ratio = j(b[idx]) / j(a[idx]) - 1.0
    lo, hi = np.quantile(ratio, [(1 - level) / 2, (1 + level) / 2])
    return Statistic(float(j(b[None, :])[0] / j(a[None, :])[0] - 1.0), float(lo), float(hi))


# ------------------------------------------------------------------------------------------------
# The verdict

@dataclass
class Statistic:
    value: float
    low: float
    high: float


@dataclass
class Verdict:
    """Per metric: each controller's median and 90th percentile with 95 % intervals; per pair the
    share of draws in which the first beats the second, with its interval; the winner or 'tie'."""

    controllers: List[str]
    draws: int
    median: Dict[str, Dict[str, Statistic]]
    p90: Dict[str, Dict[str, Statistic]]
    beats: Dict[str, Dict[Tuple[str, str], Statistic]]
    winner: Dict[str, str]  # metric -> controller, or "tie (a, b)"
    diverged: Dict[str, int] = None  # controller -> draws in which its run diverged

    def to_dict(self) -> dict:
        st = lambda s: {"value": s.value, "low": s.low, "high": s.high}  # noqa: E731
        return {"controllers": self.controllers, "draws": self.draws, "diverged": self.diverged,
                "metrics": {m: {"description": METRICS[m][0], "unit": METRICS[m][1],
                                "median": {k: st(v) for k, v in self.median[m].items()},
                                "p90": {k: st(v) for k, v in self.p90[m].items()},
                                "beats": {f"{a} vs {b}": st(v) for (a, b), v in self.beats[m].items()},
                                "winner": self.winner[m]} for m in METRICS}}


def _share_better(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per draw: 1 where a is lower (better), 0.5 for a tie (equal, both inf included), 0 otherwise."""
    return np.where(a < b, 1.0, np.where(a == b, 0.5, 0.0))


def verdict(results: Mapping[str, np.ndarray], resamples: int = 2000, seed: int = 0, level: float = 0.95) -> Verdict:
    """The verdict of :func:`evaluate`'s paired results (docs/methods.md#verdict): percentile-bootstrap
    intervals over the draws, the same resampled draws for every controller and statistic."""
    kinds = list(results)
    n = next(iter(results.values())).shape[0]
    if n < 2:
        raise ValueError(f"a verdict needs at least 2 draws (got {n})")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(resamples, n))
    lo_q, hi_q = 100 * (1 - level) / 2, 100 * (1 + level) / 2

    # Quantiles as order statistics (no interpolation), so that a never-settled (inf) run counts
    # as the worst value instead of turning the statistic into NaN.
    def q(a, p):
        return np.quantile(a, p, axis=-1, method="inverted_cdf")

    def interval(stat_of, x):
        boot = stat_of(x[idx])  # (resamples,)
        return Statistic(float(stat_of(x[None, :])[0]), float(q(boot, lo_q / 100)), float(q(boot, hi_q / 100)))

    med = lambda a: q(a, 0.5)  # noqa: E731
    p90 = lambda a: q(a, 0.9)  # noqa: E731
    mean = lambda a: np.mean(a, axis=-1)  # noqa: E731
    median, perc, beats, winner = {}, {}, {}, {}
    for j, m in enumerate(METRICS):
        median[m] = {k: interval(med, results[k][:, j]) for k in kinds}
        perc[m] = {k: interval(p90, results[k][:, j]) for k in kinds}
        beats[m] = {}
        for a in kinds:
            for b in kinds:
                if a < b:
                    beats[m][(a, b)] = interval(mean, _share_better(results[a][:, j], results[b][:, j]))
        best = min(kinds, key=lambda k: (median[m][k].value, perc[m][k].value))
        tied = []
        for other in kinds:
            if other == best:
                continue
            s = beats[m][(best, other)] if (best, other) in beats[m] else None
            low = s.low if s else 1 - beats[m][(other, best)].high
            if not low > 0.5:  # the interval of "best beats other" does not exclude a tie
                tied.append(other)
        winner[m] = best if not tied else "tie (" + ", ".join([best] + tied) + ")"
    j_err = list(METRICS).index("max_error")  # inf only for a run that diverged
    diverged = {k: int(np.count_nonzero(np.isinf(results[k][:, j_err]))) for k in kinds}
    return Verdict(kinds, n, median, perc, beats, winner, diverged)


def _fmt(v: float) -> str:
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:.4g}"


def verdict_text(v: Verdict) -> str:
    """The verdict as plain text: per metric the winner, then each controller's median and 90th
    percentile with their 95 % intervals, then the pairwise shares."""
    ci = lambda s: f"{_fmt(s.value)} [{_fmt(s.low)}, {_fmt(s.high)}]"  # noqa: E731
    lines = [f"Verdict over {v.draws} held-out draws: median and 90th percentile [95 % bootstrap interval]; a "
             "controller wins a metric only where its pairwise interval against every other excludes a tie; inf: never "
             "settled, or the run diverged (a diverged run is inf on every metric)",
             "diverged: " + ", ".join(f"{k} {v.diverged[k]} of {v.draws}" for k in v.controllers)]
    name = max([10, *(len(k) for k in v.controllers)])  # the columns stay aligned for any name
    for m in METRICS:
        desc, unit = METRICS[m]
        lines += ["", f"{m} ({unit}): {desc} -- winner: {v.winner[m]}"]
        for k in v.controllers:
            lines.append(f"  {k:<{name}} median {ci(v.median[m][k]):<34} p90 {ci(v.p90[m][k])}")
        pairs = ", ".join(f"{a} beats {b} in {s.value:.0%} [{s.low:.0%}, {s.high:.0%}]" for (a, b), s in v.beats[m].items())
        lines.append(f"  {pairs}")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------------
# Robustness curves

def curves(controllers: Mapping[str, _core.Controller], base: Optional[_core.Scenario] = None,
           mass_errors: Sequence[float] = (-0.2, -0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2),
           wind_magnitudes: Sequence[float] = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0), seeds: Sequence[int] = (0, 1, 2, 3),
           workers: int = 2, engine: str = "auto", rate_factors: Sequence[float] = (0.25, 0.5, 1.0, 2.0, 4.0),
           noise_factors: Sequence[float] = (0.5, 1.0, 2.0, 4.0), latency_factors: Sequence[float] = (0.0, 1.0, 2.0, 4.0)):
    """Maximum error after the wind and steady z offset against the plant's mass error (wind as in
    ``base``) and against the wind magnitude (the same on every axis, nominal plant), averaged over
    noise ``seeds``; every controller keeps the nominal model. In a flight loop (``base`` with a sensed
    stack) also against the loop rates, the sensors' noise and the position sensor's latency, each as a
    factor on the stack's own (curves ``rate``, ``noise``, ``latency``; a rate is snapped to what the
    schedule runs, docs/theory.md#loop-rates). A DataFrame with columns curve, x (the mass error, the wind
    magnitude or the factor), controller, max_error, z_offset, diverged."""
    import pandas as pd

    base = robust_scenario() if base is None else base
    ctls = nominal_models(controllers, base)
    v = base.vehicle
    cases = []
    if base.stack.estimated:  # the flight loop's own axes (docs/methods.md#flight-loop-uncertainty)
        st = base.stack
        axes = (("rate", rate_factors, lambda f: {"attitude_rate": st.attitude_rate * f, "position_rate": st.position_rate * f}),
                ("noise", noise_factors, lambda f: {"imu_noise": f, "position_noise": f}),
                ("latency", latency_factors, lambda f: {"latency": st.position_sensor.latency * f}))
        for curve, factors, values in axes:
            for f in factors:
                for s in seeds:
                    cases.append((curve, f, apply(base, values(f), s)))
    for me in mass_errors:
        for s in seeds:
            cases.append(("mass", me, base.replace(vehicle=v.replace(mass=v.mass * (1 + me)),
                                                  disturbance=base.disturbance.replace(seed=s))))
    for wm in wind_magnitudes:
        for s in seeds:
            cases.append(("wind", wm, base.replace(disturbance=base.disturbance.replace(steady_position=[wm] * 3, seed=s))))
    res = evaluate(ctls, [c[2] for c in cases], workers, engine)
    cols = list(METRICS)
    rows = []
    for kind, arr in res.items():
        for (curve, x, _), r in zip(cases, arr):
            rows.append({"curve": curve, "x": x, "controller": kind, "max_error": r[cols.index("max_error")],
                         "z_offset": r[cols.index("z_offset")]})
    df = pd.DataFrame(rows)
    df["diverged"] = ~np.isfinite(df["max_error"])
    return df.groupby(["curve", "x", "controller"], as_index=False, sort=False).agg(
        max_error=("max_error", "mean"), z_offset=("z_offset", "mean"), diverged=("diverged", "sum"))


# ------------------------------------------------------------------------------------------------
# The study as one call: quadsmc.robust(...)

@dataclass
class RobustStudy:
    """What :func:`run` (``quadsmc.robust(...)``) found: the verdict over the held-out draws, each
    controller's robust cost J on them, and every draw's metrics."""

    verdict: Verdict
    robust_cost: Dict[str, float]  # J = mean + CVaR10 of the tuning cost (docs/methods.md#robust-tuning)
    draws: List[Draw]
    results: Dict[str, np.ndarray]  # controller -> (draws, METRICS)
    uncertainty: UncertaintySet
    scenario: _core.Scenario  # the scenario the draws perturb
    limits: str
    seed: int
    seconds: float
    cost: str = "tv"  # the per-run cost J is made of (objectives.COSTS)

    def summary(self) -> Dict[str, Any]:
        """Per controller its median of each metric, its robust cost and its diverged draws; per
        metric the winner (a flat dict keyed ``"<controller>.<metric>"``, ``"winner.<metric>"``)."""
        out: Dict[str, Any] = {"draws": len(self.draws)}
        for k in self.verdict.controllers:
            out[f"{k}.robust_cost"] = self.robust_cost[k]
            out[f"{k}.diverged"] = self.verdict.diverged[k]
            for m in METRICS:
                out[f"{k}.{m}"] = self.verdict.median[m][k].value
        out.update({f"winner.{m}": w for m, w in self.verdict.winner.items()})
        return out

    def text(self) -> str:
        """The verdict as the CLI prints it, with the robust cost line."""
        return verdict_text(self.verdict) + "\n\nrobust cost J = mean + CVaR10 of the tuning cost over these draws " + (
            "(docs/methods.md#robust-tuning" + (", with the peak-input penalty" if self.limits == "penalty" else "")
            + (", chattering priced" if self.cost == "chattering" else "")
            + "): " + ", ".join(f"{k} {c:.3f}" for k, c in self.robust_cost.items()))

    def to_frame(self):
        """One row per (draw, controller): the draw's perturbed values and the metrics of its run."""
        import pandas as pd

        return pd.DataFrame([dict(d.values, draw=d.index, controller=k,
                                  **{m: self.results[k][d.index, j] for j, m in enumerate(METRICS)})
                             for k in self.results for d in self.draws])

    def to_dict(self) -> dict:
        return dict(self.verdict.to_dict(), uncertainty=self.uncertainty.to_dict(), seed=self.seed, limits=self.limits,
                    robust_cost=self.robust_cost, omega_max=self.scenario.actuators.omega_max, cost=self.cost)


def run(controllers: Optional[Mapping[str, _core.Controller]] = None, scenario: Optional[_core.Scenario] = None,
        uncertainty: Optional[UncertaintySet] = None, draws: int = 256, seed: int = 0, workers: int = 2,
        engine: str = "auto", limits: str = "saturation", omega_max: Optional[float] = None, resamples: int = 2000,
        preset: str = _core.DEFAULT_PRESET, cost: str = "tv") -> RobustStudy:
    """The verdict under uncertainty (docs/methods.md#verdict), as ``quadsmc robust`` runs it.

    ``controllers``: name -> Controller (default: the four paper kinds' ``preset`` defaults);
    each keeps its nominal model. ``scenario`` (default: the paper's) gets the rotor model of
    :func:`robust_scenario`; ``uncertainty`` (default: :class:`UncertaintySet()`) is drawn
    ``draws`` times from the held-out stream of ``seed``, the same draws for every controller; ``cost``
    is the per-run cost of the robust cost J (``"chattering"`` prices chattering, docs/methods.md#chattering-in-the-cost)."""
    import time

    for name, val, lo in (("draws", draws, 2), ("workers", workers, 1), ("resamples", resamples, 100)):
        if isinstance(val, bool) or not isinstance(val, int) or val < lo:
            raise ValueError(f"{name} must be an integer >= {lo} (got {val!r})")
    if controllers is None:
        from ._simulate import PAPER_KINDS

        controllers = {k: _core.default_controller(k, preset) for k in PAPER_KINDS}
    if not controllers:
        raise ValueError("controllers: give at least one (name -> Controller)")
    uncertainty = UncertaintySet() if uncertainty is None else uncertainty
    base = robust_scenario(scenario, omega_max=omega_max, limits=limits)
    ctls = nominal_models(dict(controllers), base)
    t0 = time.perf_counter()
    chosen = held_out(uncertainty, draws, seed, base)
    results, costs = judge(ctls, [d.scenario for d in chosen], workers, engine, limits, cost=cost)
    elapsed = time.perf_counter() - t0
    return RobustStudy(verdict(results, resamples=resamples, seed=seed), costs, chosen, results, uncertainty, base,
                       limits, seed, elapsed, cost)


from ._entry import make_callable  # noqa: E402 - after the entry point it exposes

make_callable(__name__, run)
