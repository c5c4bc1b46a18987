"""The fair tuning procedure behind the default gains (``quadsmc tune``).

One procedure is applied equally to every controller kind (SPEC §7 laws in the SPEC §6 loop):

* the same optimiser: a seeded cross-entropy search in the logarithm of the gains, starting from
  the geometric middle of each gain's bounds (no controller starts from hand-picked values);
* the same budget: ``generations × population`` evaluations per controller;
* the same cost on the same seeded scenarios (the paper scenario with noise seeds 0 and 1):
  ``Σ ITAE(x, y, z, ψ) + w_tv (TV(U2) + TV(U3))`` over the run, plus a penalty for exceeding the
  same limits on peak thrust, peak roll/pitch input, peak yaw moment, and for divergence;
* fixed for everyone: the exponents (γ1 = ρ1 = 1.4 as in the paper, γ2 = ρ2 = 0.6, NTSMC p/q =
  5/3), the boundary layer Φ = 0.1 (the paper uses one Φ for all laws), GFTSMC ε = 0.01, PID's
  integrator clamp and feed-forward (0, SPEC §6.1), and the inversion and command filter.

Tuned per controller: the gains of the position loop (one set for x, y, z), of roll and pitch
(one set) and of yaw. The result is written into ``cpp/include/quadsmc/defaults.hpp`` between
its TUNED markers with ``--write``, so the C++ header stays the one place the numbers live.
"""

from __future__ import annotations

import math
import re
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core

# Per law: the tuned gain names and their (lower, upper) bounds, for the position loop and for
# the attitude loop (the attitude bounds apply to roll/pitch and to yaw alike).
TUNED = {
    "gftsmc": (("alpha", "beta", "k1", "k2", "eta"),
               [(0.1, 20.0)] * 5, [(0.5, 200.0)] * 5),
    "ntsmc": (("beta", "k", "eta"), [(0.1, 20.0)] * 3, [(0.5, 200.0)] * 3),
    "smc": (("c", "k", "eta"), [(0.1, 20.0)] * 3, [(0.5, 200.0)] * 3),
    "pid": (("kp", "ki", "kd"), [(0.1, 50.0)] * 3, [(0.5, 2000.0)] * 3),
}

# The same limits for every controller.
LIMITS = {"U1": 2.0 * 0.65 * 9.81, "U2": 5.0, "U3": 5.0, "U4": 0.3}  # N, N, N, N m
TV_WEIGHT = 0.01  # cost per newton of total variation of U2 and U3 (chattering)
SEEDS = (0, 1)


@dataclass
class TuneResult:
    kind: str
    controller: _core.Controller
    cost: float
    evaluations: int
    history: List[float]


def gains_from_vector(kind: str, x: Sequence[float]) -> _core.Controller:
    """The controller of ``kind`` whose tuned gains are ``x`` (natural units, not logs):
    first the position gains, then roll/pitch, then yaw, in the order of TUNED[kind]."""
    names = TUNED[kind][0]
    n = len(names)
    base = _core.default_controller(kind)
    pos = {name: float(x[i]) for i, name in enumerate(names)}
    att = {name: [float(x[n + i]), float(x[n + i]), float(x[2 * n + i])] for i, name in enumerate(names)}
    return base.replace(position=base.position.replace(**pos), attitude=base.attitude.replace(**att))


def vector_from_gains(kind: str, ctl: _core.Controller) -> np.ndarray:
    names = TUNED[kind][0]
    pos = [float(getattr(ctl.position, n)[0]) for n in names]
    rp = [float(getattr(ctl.attitude, n)[0]) for n in names]
    yaw = [float(getattr(ctl.attitude, n)[2]) for n in names]
    return np.array(pos + rp + yaw)


def bounds(kind: str) -> Tuple[np.ndarray, np.ndarray]:
    _, pos, att = TUNED[kind]
    b = np.array(pos + att + att, dtype=float)
    return b[:, 0], b[:, 1]


def cost_of(metrics_list: Sequence[dict], statuses: Sequence[str]) -> float:
    """The tuning cost of one controller over the tuning scenarios (see the module docstring)."""
    total = 0.0
    for m, status in zip(metrics_list, statuses):
        if status != "ok":
            return 1e6
        itae = sum(m["itae"][c] for c in ("x", "y", "z", "yaw"))
        tv = m["control_variation"]["U2"] + m["control_variation"]["U3"]
        over = sum(max(0.0, m["peak_abs_U"][u] / lim - 1.0) for u, lim in LIMITS.items())
        total += itae + TV_WEIGHT * tv + 10.0 * over
    return total / len(metrics_list)


def tuning_scenarios(base: Optional[_core.Scenario] = None) -> List[_core.Scenario]:
    base = _core.Scenario.paper() if base is None else base
    return [base.replace(disturbance=base.disturbance.replace(seed=s)) for s in SEEDS]


def evaluate(ctl: _core.Controller, scenarios: Sequence[_core.Scenario]) -> float:
    runs = [_core._simulate(s, ctl, s.steps) for s in scenarios]
    return cost_of([r["metrics"] for r in runs], [r["status"] for r in runs])


def tune(kind: str, generations: int = 100, population: int = 16, elite: int = 4, seed: int = 0, workers: int = 2,
         scenarios: Optional[Sequence[_core.Scenario]] = None,
         progress: Optional[Callable[[str, int, int, float], None]] = None) -> TuneResult:
    """Cross-entropy search in log-gain space; deterministic for a given seed (the candidates
    are drawn before they are evaluated, so the number of workers does not change the result)."""
    if kind not in TUNED:
        raise ValueError(f"kind must be one of {', '.join(TUNED)} (got {kind!r})")
    for name, v, lo in (("generations", generations, 1), ("population", population, 2), ("elite", elite, 1),
                        ("workers", workers, 1)):
        if not isinstance(v, int) or v < lo:
            raise ValueError(f"{name} must be an integer >= {lo} (got {v!r})")
    if elite > population:
        raise ValueError(f"elite must be <= population ({population}), got {elite}")
    scenarios = tuning_scenarios() if scenarios is None else list(scenarios)
    rng = np.random.default_rng(seed)
    lo, hi = (np.log(b) for b in bounds(kind))
    mean, sigma = (lo + hi) / 2, (hi - lo) / 4
    best_x, best_cost, history, n_eval = mean.copy(), math.inf, [], 0

    def cost_at(logx: np.ndarray) -> float:
        try:
            return evaluate(gains_from_vector(kind, np.exp(logx)), scenarios)
        except ValueError:
            return 1e6

    with ThreadPoolExecutor(max_workers=workers) as pool:  # the C++ loop releases the GIL
        for g in range(generations):
            cand = np.clip(mean + sigma * rng.standard_normal((population, len(mean))), lo, hi)
            if g == 0:
                cand[0] = mean
            costs = np.array(list(pool.map(cost_at, cand)))
            n_eval += population
            order = np.argsort(costs, kind="stable")
            if costs[order[0]] < best_cost:
                best_cost, best_x = float(costs[order[0]]), cand[order[0]].copy()
            elite_x = cand[order[:elite]]
            mean = 0.7 * elite_x.mean(axis=0) + 0.3 * mean
            sigma = np.maximum(0.7 * elite_x.std(axis=0) + 0.3 * sigma, 0.02 * (hi - lo))
            history.append(best_cost)
            if progress:
                progress(kind, g + 1, generations, best_cost)
    return TuneResult(kind, gains_from_vector(kind, np.exp(best_x)), best_cost, n_eval, history)


# ------------------------------------------------------------------------------------------------
# Writing the result into the C++ defaults

BEGIN, END = "// BEGIN TUNED GAINS (quadsmc tune --write)", "// END TUNED GAINS"


def cpp_block(results: Dict[str, TuneResult], budget_note: str) -> str:
    lines = [BEGIN, f"// {budget_note}"]
    for kind in TUNED:
        if kind not in results:
            continue
        x = vector_from_gains(kind, results[kind].controller)
        nums = ", ".join(f"T({v:.6g})" for v in x)
        lines.append(f"template <class T> constexpr T tuned_{kind}[{len(x)}] = {{{nums}}};  // cost {results[kind].cost:.6g}")
    lines.append(END)
    return "\n".join(lines)


def write_defaults(header: Path, results: Dict[str, TuneResult], budget_note: str) -> None:
    text = header.read_text()
    pattern = re.compile(re.escape(BEGIN) + ".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        raise ValueError(f"{header}: no TUNED GAINS markers to replace")
    block = cpp_block(results, budget_note)
    # keep gains of kinds not tuned in this call
    old = pattern.search(text).group(0)
    for kind in TUNED:
        if kind not in results:
            m = re.search(rf"^template <class T> constexpr T tuned_{kind}\[.*$", old, re.M)
            if m:
                block = block.replace(END, m.group(0) + "\n" + END)
    header.write_text(pattern.sub(lambda _: block, text))
