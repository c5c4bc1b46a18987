"""Pareto fronts of tracking against control effort (``quadsmc pareto``; docs/methods.md#pareto-ablation).

Each controller variant of :data:`quadsmc.tune.VARIANTS` is tuned for three objectives at once,
all to be minimised, under the same hard limits on the inputs (:data:`quadsmc.tune.LIMITS`):

* ``settling``: Σ settling time of x, y, z and ψ before the wind (s; a channel that never
  settles counts the whole window up to t_on);
* ``wind_error``: the largest of the x, y, z maximum errors after the wind starts (m);
* ``effort``: total variation of U2 plus U3 over the run (N), the chattering index.

Each is the mean over the tuning scenarios (the paper scenario with noise seeds 0 and 1). The
search space is the one of the single-objective tuner; the optimiser is Optuna's NSGA-II with
the limits as constraints. A front for a pair of objectives is the set of feasible evaluated
points that no other feasible point of the same variant beats on both.

(Over 500 lines on purpose: the nominal NSGA-II fronts and the robust fronts of
docs/methods.md#robust-fronts share the objectives, the dominance and hypervolume code and the
figures' axes; the study's entry point is ``quadsmc.pareto(...)``.)
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from . import _core
from . import objectives as ob
from . import report as rep
from . import tune as tn

OBJECTIVES = ("settling", "wind_error", "effort")
UNITS = {"settling": "s", "wind_error": "m", "effort": "N"}
LABELS = {"settling": "Σ settling time x, y, z, ψ (s)", "wind_error": "max error under wind (m)",
          "effort": "TV(U2) + TV(U3) (N)"}


def objectives_of(runs: Sequence[dict], t_on: float) -> Tuple[Tuple[float, float, float], List[float]]:
    """The three objectives (means over the runs) and the constraint values (feasible when every
    one is <= 0: each input's peak relative to its limit, and 1 for a diverged run)."""
    if any(r["status"] != "ok" for r in runs):
        return (math.inf, math.inf, math.inf), [1.0] * (len(tn.LIMITS) + 1)
    settle, wind, effort = [], [], []
    peaks = {u: 0.0 for u in tn.LIMITS}
    for r in runs:
        m = r["metrics"]
        settle.append(sum(min(m["settling_time"][c], t_on) for c in ("x", "y", "z", "yaw")))
        wind.append(max(m["max_disturbance_error"][c] for c in ("x", "y", "z")))
        effort.append(ob.effort(m))
        for u in tn.LIMITS:
            peaks[u] = max(peaks[u], m["peak_abs_U"][u])
    mean = lambda xs: sum(xs) / len(xs)  # noqa: E731
    return (mean(settle), mean(wind), mean(effort)), [peaks[u] / lim - 1.0 for u, lim in tn.LIMITS.items()] + [0.0]


@dataclass
class Point:
    variant: str
    trial: int
    values: Tuple[float, float, float]
    feasible: bool
    params: Dict[str, float]


@dataclass
class ParetoResult:
    variant: str
    points: List[Point]
    default: Optional[Point] = None  # the shipped default controller of this kind, evaluated alike
    seconds: float = 0.0

    def front(self, i: int, j: int) -> List[Point]:
        """Feasible points not dominated on objectives i and j, sorted by objective i."""
        return front_2d([p for p in self.points if p.feasible], i, j)

    def summary(self) -> Dict[str, object]:
        """Points evaluated and feasible, each pair's front size, and the best feasible value of
        each objective (a flat dict)."""
        feasible = [p for p in self.points if p.feasible]
        out: Dict[str, object] = {"variant": self.variant, "points": len(self.points), "feasible": len(feasible),
                                  "seconds": self.seconds}
        for i, j in PAIRS:
            out[f"front_{OBJECTIVES[i]}_{OBJECTIVES[j]}"] = len(self.front(i, j))
        for i, name in enumerate(OBJECTIVES):
            out[f"best_{name}"] = min((p.values[i] for p in feasible), default=math.nan)
        return out

    def to_frame(self):
        """One row per evaluated point: trial, the three objectives, feasibility, whether it is on
        each pair's front, and its parameters (the default controller, when evaluated, as trial -1)."""
        import pandas as pd

        on = {(i, j): {id(p) for p in self.front(i, j)} for i, j in PAIRS}
        pts = self.points + ([self.default] if self.default is not None else [])
        return pd.DataFrame([dict(trial=p.trial if p is not self.default else -1,
                                  **dict(zip(OBJECTIVES, p.values)), feasible=p.feasible,
                                  **{f"front_{OBJECTIVES[i]}_{OBJECTIVES[j]}": id(p) in on[(i, j)] for i, j in PAIRS},
                                  **p.params) for p in pts])


def front_2d(points: Sequence[Point], i: int, j: int) -> List[Point]:
    pts = sorted(points, key=lambda p: (p.values[i], p.values[j]))
    out, best_j = [], math.inf
    for p in pts:
        if p.values[j] < best_j:
            out.append(p)
            best_j = p.values[j]
    return out


def start_points(variant: str, count: int, seed: int, spread: float = 0.02) -> List[Dict[str, float]]:
    """The first members of the first generation: the shipped default controller of the
    variant's law (for an ablation, with its fixed parameter or reaching form applied), then
    ``count − 1`` perturbations of it (log-normal with σ = ``spread`` for gains, normal with
    ``spread`` × a quarter of the range for exponents; clipped to the box). The tuned defaults
    ride the input limits, so a wider spread starts mostly infeasible: at 0.02 a third of the
    GFTSMC start points are feasible, at 0.1 one in 24."""
    import numpy as np

    base = _default_values(variant)
    rng = np.random.default_rng(seed)
    space = {n: (lo, hi, log) for n, lo, hi, log in tn.search_space(variant)}
    points = [dict(base)]
    for _ in range(count - 1):
        p = {}
        for n, v in base.items():
            lo, hi, log = space[n]
            x = v * float(np.exp(spread * rng.standard_normal())) if log else \
                v + spread * (hi - lo) / 4 * float(rng.standard_normal())
            p[n] = min(max(x, lo), hi)
        points.append(p)
    return points


def _default_values(variant: str) -> Dict[str, float]:
    """The nominal default controller of the variant's kind (these fronts are the paper's
    setting: the exact scenario, the limits as a penalty; docs/methods.md#tuning), read on the
    variant's own search space (clipped to its box)."""
    values = tn.values_from(variant, _core.default_controller(tn.VARIANTS[variant].kind, "nominal"))
    return {n: min(max(values[n], lo), hi) for n, lo, hi, _ in tn.search_space(variant)}


def pareto(variant: str, generations: int = 40, population: int = 24, seed: int = 0, workers: int = 2,
           scenarios: Optional[Sequence[_core.Scenario]] = None, storage=None,
           progress: Optional[Callable[[str, int, int], None]] = None, warm_start: Optional[int] = None) -> ParetoResult:
    """NSGA-II over the variant's search space; deterministic for a given seed. The first
    generation is ``warm_start`` points around the shipped defaults (see :func:`start_points`;
    default: the whole population) and random points for the rest (0: a random start)."""
    warm_start = population if warm_start is None else warm_start
    import time

    tn._variant(variant)
    for name, val, lo in (("generations", generations, 1), ("population", population, 4), ("workers", workers, 1),
                          ("seed", seed, 0)):
        if isinstance(val, bool) or not isinstance(val, int) or val < lo:
            raise ValueError(f"{name} must be an integer >= {lo} (got {val!r})")
    optuna = tn._optuna()
    scenarios = tn.tuning_scenarios() if scenarios is None else list(scenarios)
    t_on = scenarios[0].disturbance.t_on
    dists = {n: optuna.distributions.FloatDistribution(lo, hi, log=log) for n, lo, hi, log in tn.search_space(variant)}

    # Optuna >= 5 takes the constraints from the trial; older releases from a callback
    per_trial = hasattr(optuna.trial.Trial, "set_constraint")
    extra = {} if per_trial else {"constraints_func": lambda trial: trial.user_attrs["constraints"]}
    sampler = optuna.samplers.NSGAIISampler(population_size=population, seed=seed, **extra)
    definition = {"variant": variant, "seed": seed, "population": population, "warm_start": warm_start,
                  "space": [list(s) for s in tn.search_space(variant)], "scenarios": [repr(s) for s in scenarios]}
    mirrored = tn.MirroredStudy(sampler, ["minimize"] * 3, storage, f"pareto-{variant}-seed{seed}", definition)
    study = mirrored.study
    complete = optuna.trial.TrialState.COMPLETE
    total = generations * population
    t0 = time.perf_counter()
    if warm_start and not study.trials:
        for point in start_points(variant, min(warm_start, population), seed):
            study.enqueue_trial(point)
    while (n_done := len(study.get_trials(deepcopy=False, states=(complete,)))) < total:
        batch = [study.ask(dists) for _ in range(min(population, total - n_done))]
        ctls: List[Optional[_core.Controller]] = []
        for trial in batch:
            try:
                ctls.append(tn.controller_from(variant, trial.params))
            except ValueError:
                ctls.append(None)
        for trial, runs in zip(batch, tn.run_many(ctls, scenarios, workers)):
            values, cons = ((math.inf,) * 3, [1.0] * (len(tn.LIMITS) + 1)) if runs is None else objectives_of(runs, t_on)
            trial.set_user_attr("constraints", cons)
            if per_trial:
                for name, c in zip([*tn.LIMITS, "diverged"], cons):
                    trial.set_constraint(name, c)
            study.tell(trial, [v if math.isfinite(v) else 1e6 for v in values])
        mirrored.save(batch)
        if progress:
            progress(variant, n_done + len(batch), total)
    points = [Point(variant, t.number, tuple(t.values), all(c <= 0 for c in t.user_attrs["constraints"]), dict(t.params))
              for t in study.get_trials(deepcopy=False, states=(complete,))]
    default_ctl = _core.default_controller(tn.VARIANTS[variant].kind, "nominal")
    values, cons = objectives_of(tn.run_many([default_ctl], scenarios, workers)[0], t_on)
    default = Point(variant, -1, values, all(c <= 0 for c in cons), {})
    return ParetoResult(variant, points, default, time.perf_counter() - t0)


# ------------------------------------------------------------------------------------------------
# Output

PAIRS = ((0, 2), (1, 2), (0, 1))


def write_csv(path: Path, results: Mapping[str, ParetoResult]) -> None:
    """Every evaluated point with its objectives, feasibility, front membership and parameters."""
    names = sorted({k for r in results.values() for p in r.points for k in p.params})
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["variant", "trial", *OBJECTIVES, "feasible",
                    *[f"front_{OBJECTIVES[i]}_{OBJECTIVES[j]}" for i, j in PAIRS], *names])
        for v, r in results.items():
            fronts = [{p.trial for p in r.front(i, j)} for i, j in PAIRS]
            rows = list(r.points) + ([r.default] if r.default else [])
            for p in rows:
                w.writerow([v, "default" if p.trial < 0 else p.trial, *(f"{x:.6g}" for x in p.values), int(p.feasible),
                            *(int(p.trial in fr) for fr in fronts), *(f"{p.params[n]:.6g}" if n in p.params else ""
                                                                      for n in names)])


# the laws in the colours of every other figure (report.COLORS); GFTSMC's two ablations each a
# colour of their own, dashed, so that neither hides under GFTSMC's front
STYLE = {"gftsmc": ("#d62728", "-", "o"), "ntsmc": ("#1f77b4", "-", "s"), "smc": ("#2ca02c", "-", "^"),
         "pid": ("#9467bd", "-", "D"), "stsmc": ("#ff7f0e", "-", "v"), "gftsmc_eps_fixed": ("#8c564b", "--", "x"),
         "gftsmc_saturated": ("#e377c2", ":", "+"), "gftsmc_observer": ("#7f7f7f", "-.", "*"),
         "smc_observer": ("#bcbd22", "-.", "P")}


def figures(results: Mapping[str, ParetoResult], out: Path) -> List[Path]:
    """One figure per pair of objectives: every variant's front on shared axes, defaults marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for i, j in PAIRS:
        fig, ax = plt.subplots(figsize=(7.5, 5.2))
        for v, r in results.items():
            color, ls, marker = STYLE.get(v, ("k", "-", "."))
            fr = r.front(i, j)
            if fr:
                ax.step([p.values[i] for p in fr], [p.values[j] for p in fr], where="post", color=color, ls=ls, lw=1.6,
                        label=f"{v} ({len(fr)} points)")
                ax.plot([p.values[i] for p in fr], [p.values[j] for p in fr], marker, color=color, ms=3.5)
            if r.default and tn.VARIANTS[v].kind == v:  # the shipped defaults (tuned with a soft limit penalty)
                ax.plot(r.default.values[i], r.default.values[j], marker, color=color, ms=11, mfc="none", mew=2,
                        label=f"{v} default gains" + ("" if r.default.feasible else " (over a limit)"))
        ax.set_xscale("log")
        ax.set_yscale("log")
        rep.plain_log_ticks(ax.xaxis, ax.yaxis)
        ax.relim()
        ax.autoscale()  # every front inside the axes, the worst ablation included
        ax.set_xlabel(LABELS[OBJECTIVES[i]])
        ax.set_ylabel(LABELS[OBJECTIVES[j]])
        ax.set_title(f"Pareto fronts: {OBJECTIVES[i]} vs {OBJECTIVES[j]} (lower-left is better)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
        fig.tight_layout()
        p = out / f"pareto_{OBJECTIVES[i]}_{OBJECTIVES[j]}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths


def effort_at(result: ParetoResult, objective: int, budget: float) -> float:
    """The best value of ``objective`` among feasible points whose effort is at most ``budget``."""
    vals = [p.values[objective] for p in result.points if p.feasible and p.values[2] <= budget]
    return min(vals) if vals else math.inf


# ------------------------------------------------------------------------------------------------
# Robust fronts of tracking cost against effort (docs/methods.md#robust-fronts)

WEIGHTS = (0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0)  # N⁻¹: the effort weights of the scalarised sweep


def robust_objectives(runs: Sequence[dict]) -> Tuple[float, float]:
    """(T, E) of one candidate over the scenarios: T = mean + CVaR10 of Σ ITAE(x, y, z, ψ) (the
    robust tuning's aggregate, docs/methods.md#robust-tuning), E = mean TV(U2) + TV(U3) (N); both inf when a
    run diverged."""
    if any(r["status"] != "ok" for r in runs):
        return math.inf, math.inf
    itae = [sum(r["metrics"]["itae"][c] for c in ("x", "y", "z", "yaw")) for r in runs]
    tv = [ob.effort(r["metrics"]) for r in runs]
    return tn.aggregate(itae, "cvar"), float(sum(tv) / len(tv))


@dataclass
class FrontPoint:
    """One evaluated candidate of a robust front: where it came from, its (T, E) on the training
    scenarios, its parameters (names of quadsmc.tune.search_space) and, once scored, its (T, E)
    on held-out draws."""

    source: str  # "sweep w=...", "cold w=...", "nsga2", "default"
    values: Tuple[float, float]  # (T, E) on the training scenarios
    params: Dict[str, float]
    held_out: Optional[Tuple[float, float]] = None  # (T, E) on the held-out draws, for front points


@dataclass
class RobustFront:
    """Every candidate one law's robust front search evaluated (docs/methods.md#robust-fronts), with the
    sweep's optimum per weight, the cold starts' and the independent searches' points, and the
    shipped default evaluated alike; :meth:`front` is the non-dominated set."""

    variant: str
    points: List[FrontPoint]
    sweep: Dict[float, FrontPoint]  # the scalarised optimum of each weight (warm-started)
    cold: Dict[float, FrontPoint]  # the same weight's optimum from the box centre, another seed
    default: Optional[FrontPoint] = None
    independent: Dict[str, FrontPoint] = field(default_factory=dict)  # complete searches of their own, as a check
    seconds: float = 0.0
    evaluations: int = 0
    # more warm sweeps over the same weights, each begun at one independent point: {label: {w: optimum}}
    sweeps_from: Dict[str, Dict[float, FrontPoint]] = field(default_factory=dict)

    def front(self, sources: Optional[Sequence[str]] = None) -> List[FrontPoint]:
        """The training points no other beats on both T and E (of the given sources' prefixes)."""
        return _nondominated([p for p in self.points if sources is None or any(p.source.startswith(s) for s in sources)],
                             lambda p: p.values)

    def hypervolume(self, sources: Optional[Sequence[str]] = None, reference: Optional[Tuple[float, float]] = None) -> float:
        """The area the front dominates up to ``reference`` (default: 1.1 × the worst T and E of the
        whole front), in the logarithms of T and E (the objectives span decades)."""
        ref = reference or self.reference()
        area, prev_e = 0.0, math.log(ref[1])
        for p in self.front(sources):
            t, e = math.log(p.values[0]), math.log(p.values[1])
            if t >= math.log(ref[0]) or e >= prev_e:
                continue
            area += (math.log(ref[0]) - t) * (prev_e - e)
            prev_e = e
        return area

    def reference(self) -> Tuple[float, float]:
        fr = self.front()
        return (1.1 * max(p.values[0] for p in fr), 1.1 * max(p.values[1] for p in fr)) if fr else (1.0, 1.0)


def _nondominated(points: Sequence[FrontPoint], objectives: Callable[[FrontPoint], Optional[Tuple[float, float]]]):
    """The points with finite objectives that no other beats on both, sorted by the first."""
    pts = sorted((p for p in points if objectives(p) is not None and all(map(math.isfinite, objectives(p)))),
                 key=objectives)
    out, best = [], math.inf
    for p in pts:
        if objectives(p)[1] < best:
            out.append(p)
            best = objectives(p)[1]
    return out


def _sweep_order(weights: Sequence[float]) -> List[Tuple[float, Optional[float]]]:
    """(weight, the neighbour it warm-starts from): first the weight nearest the tuner's
    TV_WEIGHT, from the shipped defaults (None), then outward one neighbour at a time."""
    w = sorted(weights)
    i0 = min(range(len(w)), key=lambda i: abs(math.log(w[i] / tn.TV_WEIGHT)))
    order = [(w[i0], None)]
    order += [(w[i], w[i - 1]) for i in range(i0 + 1, len(w))]
    order += [(w[i], w[i + 1]) for i in range(i0 - 1, -1, -1)]
    return order


def robust_front(variant: str, scenarios: Sequence[_core.Scenario], model: _core.QuadParams,
                 weights: Sequence[float] = WEIGHTS, budget_per_parameter: int = 20, seed: int = 0, workers: int = 2,
                 cold_weights: Sequence[float] = (), nsga_generations: int = 10, population: int = 24,
                 storage=None, progress: Optional[Callable[[str], None]] = None, sigma0: float = 0.03,
                 independent: Optional[Mapping[str, Mapping[str, float]]] = None,
                 sweep_from_independent: bool = False) -> RobustFront:
    """The robust front of one variant (docs/methods.md#robust-fronts): for every effort weight w a CMA-ES
    run on T + w E, warm-started at its neighbour's optimum (the first at the shipped robust
    defaults); for each of ``cold_weights`` the same scalarised problem from the box centre with
    another tuner seed (the check that the sweep is not stuck); then ``nsga_generations`` of
    NSGA-II on (T, E) whose first generation holds the sweep's optima. Every evaluated candidate is
    kept; the front is the non-dominated set of all of them. Candidates assume ``model``.

    ``sigma0`` is the warm starts' CMA-ES step in the box scaled to [0, 1]: small, because a
    tuned point sits in a narrow valley (at 0.1 the median GFTSMC candidate around the defaults
    cost three times as much). ``independent`` ({label: parameters}) adds points found by
    other, complete searches — every tuner seed of ``quadsmc tune --robust``, each started at the
    box centre — evaluated alike: a check that the front was not found only near its start.
    ``sweep_from_independent`` also runs the whole warm sweep again from each independent point
    (sources ``"sweep from <label> w=..."``): sweeps from different starts that dominate the same
    area (RobustFront.hypervolume of each) are the evidence that the front does not depend on
    where the search began."""
    import time

    tn._variant(variant)
    for name, val, lo in (("budget_per_parameter", budget_per_parameter, 1), ("nsga_generations", nsga_generations, 0),
                          ("population", population, 4), ("workers", workers, 1), ("seed", seed, 0)):
        if isinstance(val, bool) or not isinstance(val, int) or val < lo:
            raise ValueError(f"{name} must be an integer >= {lo} (got {val!r})")
    if not weights or any(not (math.isfinite(w) and w > 0) for w in weights):
        raise ValueError(f"weights must be finite and > 0 (got {list(weights)!r})")
    if any(w not in weights for w in cold_weights):
        raise ValueError(f"cold_weights must be among the weights {list(weights)!r} (got {list(cold_weights)!r})")
    optuna = tn._optuna()
    scenarios = list(scenarios)
    t0 = time.perf_counter()
    space = tn.search_space(variant)
    start = tn.values_from(variant, _core.default_controller(tn.VARIANTS[variant].kind, "robust"))
    start = {n: min(max(start[n], lo), hi) for n, lo, hi, _ in space}
    st = tn.storage_from(storage) if isinstance(storage, (str, Path)) else storage
    points: List[FrontPoint] = []
    sweep: Dict[float, FrontPoint] = {}
    cold: Dict[float, FrontPoint] = {}
    evaluations = 0

    def objective(w):
        def f(runs):
            t, e = robust_objectives(runs)
            return (t + w * e if math.isfinite(t) else tn.FAILED), {"T": t, "E": e}
        return (f"T+{w:g}E", f)

    def collect(result, source):
        best = None
        for params, cost, fig in result.trials:
            if "T" not in fig:
                continue
            p = FrontPoint(source, (fig["T"], fig["E"]), params)
            points.append(p)
            if best is None or cost < best[0]:
                best = (cost, p)
        return best[1] if best else None

    for w, neighbour in _sweep_order(weights):
        x0 = start if neighbour is None else sweep[neighbour].params
        r = tn.tune(variant, budget_per_parameter, seed, workers, scenarios, st, f"front-{variant}-w{w:g}-seed{seed}",
                    model=model, objective=objective(w), x0=x0, sigma0=sigma0)
        evaluations += r.evaluations
        sweep[w] = collect(r, f"sweep w={w:g}")
        if progress:
            progress(f"  {variant} w={w:g}: T {sweep[w].values[0]:.4g}, E {sweep[w].values[1]:.4g} ({r.seconds:.0f} s)")
    sweeps_from: Dict[str, Dict[float, FrontPoint]] = {}
    for label in (independent or {}) if sweep_from_independent else ():
        slug = re.sub(r"[^A-Za-z0-9]+", "-", label).strip("-")
        first = {n: min(max(float(independent[label][n]), lo), hi) for n, lo, hi, _ in space}
        if first == start:  # the sweep above began here: the same run again
            sweeps_from[label] = sweep
            continue
        found = sweeps_from[label] = {}
        for w, neighbour in _sweep_order(weights):
            x0 = first if neighbour is None else found[neighbour].params
            r = tn.tune(variant, budget_per_parameter, seed, workers, scenarios, st,
                        f"front-{variant}-w{w:g}-from-{slug}-seed{seed}", model=model, objective=objective(w), x0=x0,
                        sigma0=sigma0)
            evaluations += r.evaluations
            found[w] = collect(r, f"sweep from {label} w={w:g}")
            if progress:
                progress(f"  {variant} from {label} w={w:g}: T {found[w].values[0]:.4g}, E {found[w].values[1]:.4g}")
    for w in cold_weights:
        r = tn.tune(variant, budget_per_parameter, seed + 100, workers, scenarios, st,
                    f"front-{variant}-w{w:g}-cold-seed{seed + 100}", model=model, objective=objective(w))
        evaluations += r.evaluations
        cold[w] = collect(r, f"cold w={w:g}")
        if progress:
            progress(f"  {variant} cold w={w:g}: T {cold[w].values[0]:.4g}, E {cold[w].values[1]:.4g}")
    if nsga_generations:
        dists = {n: optuna.distributions.FloatDistribution(lo, hi, log=log) for n, lo, hi, log in space}
        sampler = optuna.samplers.NSGAIISampler(population_size=population, seed=seed)
        definition = {"variant": variant, "seed": seed, "population": population, "space": [list(s) for s in space],
                      "scenarios": [repr(s) for s in scenarios], "model": repr(model), "weights": list(weights),
                      "budget_per_parameter": budget_per_parameter}
        mirrored = tn.MirroredStudy(sampler, ["minimize", "minimize"], st, f"front-{variant}-nsga2-seed{seed}", definition)
        study = mirrored.study
        complete = optuna.trial.TrialState.COMPLETE
        if not study.trials:
            firsts = [sweep[w].params for w in sorted(sweep)]
            firsts += [f[w].params for f in sweeps_from.values() for w in sorted(f)]
            for p in firsts[:population]:
                study.enqueue_trial(p)
        total = nsga_generations * population
        while (n_done := len(study.get_trials(deepcopy=False, states=(complete,)))) < total:
            batch = [study.ask(dists) for _ in range(min(population, total - n_done))]
            ctls = []
            for trial in batch:
                try:
                    ctls.append(tn.controller_from(variant, trial.params).replace(model=model))
                except ValueError:
                    ctls.append(None)
            for trial, runs in zip(batch, tn.run_many(ctls, scenarios, workers)):
                t, e = (math.inf, math.inf) if runs is None else robust_objectives(runs)
                trial.set_user_attr("figures", {"T": t, "E": e})
                study.tell(trial, [t if math.isfinite(t) else tn.FAILED, e if math.isfinite(e) else tn.FAILED])
            mirrored.save(batch)
        for t in study.get_trials(deepcopy=False, states=(complete,)):
            fig = t.user_attrs["figures"]
            points.append(FrontPoint("nsga2", (fig["T"], fig["E"]), dict(t.params)))
            evaluations += 1
        if progress:
            progress(f"  {variant} NSGA-II: {nsga_generations} generations of {population}")
    labels = list(independent or {})
    extra = [tn.controller_from(variant, dict(independent[k])).replace(model=model) for k in labels]
    dflt_ctl = _core.default_controller(tn.VARIANTS[variant].kind, "robust").replace(model=model)
    runs = tn.run_many(extra + [dflt_ctl], scenarios, workers)
    found = {}
    for k, r in zip(labels, runs):
        found[k] = FrontPoint(f"independent {k}", robust_objectives(r), dict(independent[k]))
        points.append(found[k])
    default = FrontPoint("default", robust_objectives(runs[-1]), start) if tn.VARIANTS[variant].kind == variant else None
    return RobustFront(variant, points, sweep, cold, default, independent=found, seconds=time.perf_counter() - t0,
                       evaluations=evaluations, sweeps_from=sweeps_from)


def robust_front_summary(f: RobustFront, weights: Sequence[float]) -> dict:
    """A robust front's figures (what robust_fronts.json holds per variant): evaluations, time,
    points on the front and where they came from; the hypervolume of the defaults' sweep, of each
    other sweep start, of all sweeps together and of everything, against one reference point; and
    for each cold start and independent tuning, T + w E against the warm sweep's at the same w."""
    ref = f.reference()
    hv_sweep, hv_all = f.hypervolume(["sweep w="], ref), f.hypervolume(None, ref)
    hv_each = {"defaults": hv_sweep, **{k: f.hypervolume(["sweep w="] if sw is f.sweep else [f"sweep from {k} w="], ref)
                                        for k, sw in f.sweeps_from.items()}}  # a seed the defaults came from: their sweep
    hv_sweeps = f.hypervolume(["sweep w=", "sweep from"], ref)  # every sweep together, without NSGA-II
    checks = {f"cold w={w:g}": {"weight": w, "warm": f.sweep[w].values[0] + w * f.sweep[w].values[1],
                                "other": c.values[0] + w * c.values[1]} for w, c in f.cold.items()}
    w0 = _sweep_order(weights)[0][0]  # the independent tunings' own weight, nearest the tuner's
    for label, c in f.independent.items():
        checks[label] = {"weight": w0, "warm": f.sweep[w0].values[0] + w0 * f.sweep[w0].values[1],
                         "other": c.values[0] + w0 * c.values[1], "on_front": any(p is c for p in f.front())}
    front = f.front()
    return {"evaluations": f.evaluations, "seconds": f.seconds, "front_points": len(front),
            "hypervolume_sweep": hv_sweep, "hypervolume_all": hv_all, "cold_vs_warm": checks,
            "hypervolume_per_sweep_start": hv_each, "hypervolume_all_sweeps": hv_sweeps,
            "front_sources": {src: sum(p.source.startswith(src + (" w=" if src == "sweep" else "")) for p in front)
                              for src in ("sweep", "sweep from", "cold", "nsga2", "independent")}}


def score_held_out(front: RobustFront, scenarios: Sequence[_core.Scenario], model: _core.QuadParams,
                   workers: int = 2) -> List[FrontPoint]:
    """The training front's points (and the default) evaluated on held-out draws: their (T, E)
    there, in ``held_out``. Returns the scored points."""
    pts = front.front() + ([front.default] if front.default else [])
    ctls = [tn.controller_from(front.variant, p.params).replace(model=model) if p.source != "default" else
            _core.default_controller(tn.VARIANTS[front.variant].kind, "robust").replace(model=model) for p in pts]
    for p, runs in zip(pts, tn.run_many(ctls, scenarios, workers)):
        p.held_out = robust_objectives(runs)
    return pts


def robust_front_figure(fronts: Mapping[str, RobustFront], out: Path) -> Path:
    """Left: each variant's front on the training scenarios (every source merged), the sweep's
    optima and the cold starts marked. Right: the same points scored on the held-out draws,
    the robust defaults as open markers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 5))
    for v, f in fronts.items():
        color, ls, marker = STYLE.get(v, ("k", "-", "."))
        fr = f.front()
        if fr:
            a.step([p.values[0] for p in fr], [p.values[1] for p in fr], where="post", color=color, ls=ls, lw=1.4,
                   label=f"{v} ({len(fr)} points)")
            a.plot([p.values[0] for p in f.sweep.values()], [p.values[1] for p in f.sweep.values()], marker,
                   color=color, ms=5)
            for sw in f.sweeps_from.values():
                if sw is not f.sweep:
                    a.plot([p.values[0] for p in sw.values()], [p.values[1] for p in sw.values()], marker, color=color,
                           ms=5, mfc="none")
            for p in list(f.cold.values()) + list(f.independent.values()):
                a.plot(*p.values, "x", color=color, ms=9, mew=2)
        kept = _nondominated(fr, lambda p: p.held_out)
        if kept:
            b.step([p.held_out[0] for p in kept], [p.held_out[1] for p in kept], where="post", color=color, ls=ls, lw=1.4,
                   label=v)
            b.plot([p.held_out[0] for p in kept], [p.held_out[1] for p in kept], marker, color=color, ms=3.5)
        if f.default and f.default.held_out and all(map(math.isfinite, f.default.held_out)):
            b.plot(*f.default.held_out, marker, color=color, ms=11, mfc="none", mew=2)
    for ax, title in ((a, "training scenarios (markers: sweep optima, open from the tuner seeds;\n"
                          "x: cold starts, tuner seeds)"),
                      (b, "held-out draws (open markers: the robust defaults)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        rep.plain_log_ticks(ax.xaxis, ax.yaxis)
        ax.set_xlabel("robust tracking cost T = mean + CVaR10 of Σ ITAE")
        ax.set_ylabel("mean TV(U2) + TV(U3) (N)")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=8)
    fig.suptitle("Robust fronts: tracking cost against effort (lower-left is better)")
    return rep.save(fig, out, dpi=110)


def robust_front_rows(fronts: Mapping[str, RobustFront]) -> List[dict]:
    """Every evaluated point, one row each, with its front membership and held-out values."""
    rows = []
    for v, f in fronts.items():
        on = {id(p) for p in f.front()}
        for p in f.points + ([f.default] if f.default else []):
            rows.append({"variant": v, "source": p.source, "T": p.values[0], "E": p.values[1], "front": int(id(p) in on),
                         "T_held_out": p.held_out[0] if p.held_out else math.nan,
                         "E_held_out": p.held_out[1] if p.held_out else math.nan, **p.params})
    return rows


from ._entry import make_callable  # noqa: E402 - after the entry point it exposes

make_callable(__name__, pareto)
