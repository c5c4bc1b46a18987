"""The fair tuning procedure behind the default parameters (``quadsmc tune``; docs/methods.md#tuning).

One procedure, applied alike to every controller (the laws of docs/theory.md#laws in the dual loop
of theory.md#dual-loop):

* **what is tuned**: every parameter of the law except those the paper fixes (GFTSMC's γ1 = ρ1 =
  1.4), structural ones included: GFTSMC's γ2, ρ2, ε and Φ, NTSMC's Φ and p/q, SMC's Φ and PID's
  integrator clamp. Each is tuned separately for the position loop (one value for x, y, z), for
  roll and pitch (one value) and for yaw (:data:`LAWS` lists the names and bounds);
* **the optimiser**: Optuna's CMA-ES sampler, started from the centre of the search box (in the
  logarithm for the gains, linear for the exponents), in batches of one CMA-ES generation;
* **the budget**: the same number of evaluations per tuned parameter for everyone
  (``budget_per_parameter × dimension``);
* **the cost**, on the same seeded scenarios (the paper scenario with noise seeds 0 and 1):
  ``Σ ITAE(x, y, z, ψ) + w_tv (TV(U2) + TV(U3))`` plus a penalty for exceeding the same limits on
  peak thrust, roll/pitch input and yaw moment, and for divergence;
* **fairness across tuner noise**: every controller is tuned from several tuner seeds (≥ 3) and
  each result is scored on held-out noise seeds (2–5) that the tuner never saw; the default is
  the result with the best held-out cost, and the spread across tuner seeds is reported.

Two options change the procedure for everyone alike: ``select="validation"`` takes each run's
candidate at the checkpoint along it that the held-out scenarios score best (early stopping,
:func:`select_along_run`), and ``restarts="ipop"`` restarts a stalled CMA-ES leg with twice the
population (docs/methods.md#tuning-procedure).

Studies live in an Optuna RDB storage: ``None`` keeps them in memory only, a path or a
``sqlite:///file.db`` URL puts them in SQLite, a ``postgresql://user:pass@host/db`` URL in a
database server that many machines reach. There is one study per (controller, tuner seed); each
finished CMA-ES generation is written to it with the sampler's state, so an interrupted study
resumes where it stopped, and several processes (on one machine or many) share one storage by
taking different studies. One study is not shared between processes: CMA-ES generations are
sequential, and a generation is already evaluated in parallel by the C++ worker threads. (The
sampler works on an in-memory copy; asking Optuna's RDB storage for every trial cost 0.15-0.3 s
per trial here, more than the evaluation itself.)

(Over 500 lines on purpose: the procedure is one algorithm — the search space from the laws'
descriptions, the CMA-ES legs with their resumable storage, the selection along a run and the
fair study over tuner seeds — whose parts call each other; the objectives live in
quadsmc.objectives, the draws in quadsmc.uncertainty, the defaults writer in tools/.)
"""

from __future__ import annotations

import json
import math
import re
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core
# the costs are the studies' shared objectives; named here too, where the tuner's users look for them
from .objectives import (CVAR_SHARE, FAILED, LIMIT_MODES, LIMITS, RISKS, TV_WEIGHT, aggregate,  # noqa: F401
                         COSTS, chattering_objective, cost_of, effort, scenario_costs)


@dataclass(frozen=True)
class Param:
    """One tuned law parameter: bounds for the position loop and for the attitude loop."""

    name: str
    position: Tuple[float, float]
    attitude: Tuple[float, float]
    log: bool = True


_GAIN_P, _GAIN_A = (0.1, 20.0), (0.5, 200.0)
_EXPONENT = (0.1, 0.95)
_LAYER = (0.005, 2.0)

LAWS: Dict[str, Tuple[Param, ...]] = {
    "gftsmc": (Param("alpha", _GAIN_P, _GAIN_A), Param("beta", _GAIN_P, _GAIN_A), Param("k1", _GAIN_P, _GAIN_A),
               Param("k2", _GAIN_P, _GAIN_A), Param("eta", _GAIN_P, _GAIN_A),
               Param("gamma2", _EXPONENT, _EXPONENT, log=False), Param("rho2", _EXPONENT, _EXPONENT, log=False),
               Param("eps", (1e-3, 0.5), (1e-3, 0.5)), Param("phi", _LAYER, _LAYER)),
    "ntsmc": (Param("beta", _GAIN_P, _GAIN_A), Param("k", _GAIN_P, _GAIN_A), Param("eta", _GAIN_P, _GAIN_A),
              Param("phi", _LAYER, _LAYER), Param("p/q", (1.05, 1.95), (1.05, 1.95), log=False)),
    "smc": (Param("c", _GAIN_P, _GAIN_A), Param("k", _GAIN_P, _GAIN_A), Param("eta", _GAIN_P, _GAIN_A),
            Param("phi", _LAYER, _LAYER)),
    "pid": (Param("kp", (0.1, 50.0), (0.5, 2000.0)), Param("ki", (0.1, 50.0), (0.5, 2000.0)),
            Param("kd", (0.1, 50.0), (0.5, 2000.0)), Param("i_max", (0.05, 10.0), (0.05, 10.0))),
    "stsmc": (Param("c", _GAIN_P, _GAIN_A), Param("k1", _GAIN_P, _GAIN_A), Param("k2", _GAIN_P, (0.5, 2000.0))),
    # the geometric laws (docs/theory.md#geometric): gains on the error (1/s^2), its rate (1/s) and, for
    # Mellinger, its integral with the clamp and the rate difference's gain (from 0: on ideal
    # actuators the firmware's value chatters); the clamp of the correction keeps the firmware's
    "mellinger": (Param("kp", (0.5, 50.0), (5.0, 5000.0)), Param("kd", (0.5, 30.0), (1.0, 500.0)),
                  Param("ki", (0.01, 20.0), (0.01, 200.0)), Param("i_max", (0.05, 10.0), (0.01, 10.0)),
                  Param("kdd", (0.0, 1.0), (0.0, 1.0), log=False)),
    "se3": (Param("kp", (0.5, 50.0), (5.0, 5000.0)), Param("kd", (0.5, 30.0), (1.0, 500.0))),
    # INDI (docs/theory.md#indi): the reference acceleration's gains, the low-pass cut-off and the
    # actuator model's time constant (searched from 0: the command applying at once); the position kp
    # box is wider than the first two baselines', whose tuned kp sat at its top
    "indi": (Param("kp", (0.5, 100.0), (5.0, 5000.0)), Param("kd", (0.5, 30.0), (1.0, 500.0)),
             Param("cutoff", (5.0, 500.0), (5.0, 500.0)), Param("lag", (0.0, 0.1), (0.0, 0.1), log=False)),
    # L1 (docs/theory.md#l1): SE(3)'s gains, the predictor's pole, the low-pass cut-off and the
    # predictor's actuator lag (from 0)
    "l1": (Param("kp", (0.5, 100.0), (5.0, 5000.0)), Param("kd", (0.5, 30.0), (1.0, 500.0)),
           Param("predictor", (0.1, 100.0), (0.1, 100.0)), Param("cutoff", (1.0, 500.0), (1.0, 500.0)),
           Param("lag", (0.0, 0.1), (0.0, 0.1), log=False)),
}

# The law class of each kind: its parameters() is the one description of what defaults.hpp holds.
LAW_CLASSES = {"gftsmc": _core.GFTSMC, "ntsmc": _core.NTSMC, "smc": _core.SMC, "pid": _core.PID, "stsmc": _core.STSMC,
               "mellinger": _core.Mellinger, "se3": _core.SE3, "indi": _core.INDI, "l1": _core.L1}


def parameter_names(kind: str) -> Tuple[str, ...]:
    """Every per-axis parameter of a law kind, in the order of its C++ description (parameters.hpp)."""
    return tuple(p["name"] for p in LAW_CLASSES[kind].parameters())


GROUPS = ("position", "roll_pitch", "yaw")


@dataclass(frozen=True)
class Variant:
    """A controller as tuned: its law kind, parameters held fixed (not tuned), GFTSMC's reaching
    form, and controller options tuned once for the whole controller (``options``, e.g. the
    disturbance observer's bandwidth, searched under the name ``controller.<option>``)."""

    name: str
    kind: str
    fixed: Mapping[str, float] = field(default_factory=dict)
    reaching: str = "paper"
    description: str = ""
    options: Tuple[Param, ...] = ()


# The position loop's disturbance observer (docs/theory.md#observer): its bandwidth is tuned like a gain.
_OBSERVER = (Param("position_observer_bandwidth", (2.0, 80.0), (2.0, 80.0)),)


VARIANTS: Dict[str, Variant] = {v.name: v for v in (
    Variant("gftsmc", "gftsmc", description="GFTSMC, paper reaching law, every parameter but gamma1 = rho1 tuned"),
    Variant("ntsmc", "ntsmc", description="NTSMC, every parameter tuned"),
    Variant("smc", "smc", description="SMC, every parameter tuned"),
    Variant("pid", "pid", description="PID, every parameter tuned"),
    Variant("stsmc", "stsmc", description="super-twisting SMC, every parameter tuned"),
    Variant("gftsmc_observer", "gftsmc", options=_OBSERVER,
            description="GFTSMC with the position loop's disturbance observer, its bandwidth tuned with the gains"),
    Variant("ntsmc_observer", "ntsmc", options=_OBSERVER,
            description="NTSMC with the position loop's disturbance observer, its bandwidth tuned with the gains"),
    Variant("smc_observer", "smc", options=_OBSERVER,
            description="SMC with the position loop's disturbance observer, its bandwidth tuned with the gains"),
    Variant("mellinger", "mellinger", description="Mellinger (Crazyflie firmware), gains and integral clamps tuned"),
    Variant("se3", "se3", description="geometric SE(3), every gain tuned"),
    Variant("indi", "indi", description="INDI, gains, filter cut-off and actuator lag tuned"),
    Variant("indi_rotors", "indi", fixed={"rotor_feedback": 1.0, "lag": 0.0},
            description="INDI with motor-speed feedback (the applied command from the measured rotor speeds), gains and cut-off tuned"),
    Variant("l1", "l1", description="L1-adaptive SE(3), gains, predictor pole, cut-off and actuator lag tuned"),
    Variant("gftsmc_eps_fixed", "gftsmc", fixed={"eps": 0.01}, description="ablation: GFTSMC with eps fixed at 0.01"),
    Variant("gftsmc_saturated", "gftsmc", reaching="saturated",
            description="ablation: GFTSMC with every reaching term multiplied by sat(s/Phi)"),
)}
KINDS = ("gftsmc", "ntsmc", "smc", "pid", "stsmc")
# the field's baselines (docs/theory.md#geometric): tuned by the same procedures in a study of their own,
# shipped beside KINDS
BASELINE_KINDS = ("mellinger", "se3", "indi", "l1")
SHIPPED = KINDS + BASELINE_KINDS

# The same limits for every controller.
SEEDS = (0, 1)  # noise seeds the tuner sees
HELD_OUT_SEEDS = (2, 3, 4, 5)  # noise seeds it never sees, for scoring
TUNER_SEEDS = (0, 1, 2)
BUDGET_PER_PARAMETER = 60

# NTSMC's p and q are odd integers with 1 < p/q < 2: the tuner searches p/q on a line and takes
# the nearest ratio of odd integers up to 15 (ties to the smaller q).
ODD_RATIOS = sorted({(p / q, q, p) for q in range(1, 16, 2) for p in range(1, 16, 2) if 1 < p / q < 2})


def odd_ratio(r: float) -> Tuple[int, int]:
    """(p, q) of the odd ratio nearest to r."""
    _, q, p = min(ODD_RATIOS, key=lambda t: (abs(t[0] - r), t[1]))
    return p, q


def _variant(name: str) -> Variant:
    if name not in VARIANTS:
        raise ValueError(f"controller must be one of {', '.join(VARIANTS)} (got {name!r})")
    return VARIANTS[name]


def search_space(variant: str, motor_lag: float = 0.0) -> List[Tuple[str, float, float, bool]]:
    """(name, low, high, log) of every tuned parameter, e.g. ``roll_pitch.k1``. An actuator model's
    ``lag`` is searched up to 1.5 x the scenario's motor time constant ``motor_lag`` where that is above
    the box (a Crazyflie's 0.145 s)."""
    v = _variant(variant)
    space = []
    for group in GROUPS:
        for p in LAWS[v.kind]:
            if p.name in v.fixed:
                continue
            lo, hi = p.position if group == "position" else p.attitude
            if p.name == "lag":
                hi = max(hi, 1.5 * motor_lag)
            space.append((f"{group}.{p.name}", lo, hi, p.log))
    for p in v.options:
        space.append((f"controller.{p.name}", *p.position, p.log))
    return space


def controller_from(variant: str, values: Mapping[str, float]) -> _core.Controller:
    """The controller of ``variant`` with the tuned ``values`` (names from :func:`search_space`);
    parameters missing from ``values`` keep the default controller's."""
    v = _variant(variant)
    # the default's gains, without the options a preset may carry (the observer): a variant has those
    # it tunes, and only those
    base = _core.default_controller(v.kind).replace(position_observer_bandwidth=0.0, attitude_observer_bandwidth=0.0)
    loops = {"position": base.position.to_dict(), "attitude": base.attitude.to_dict()}
    for name, value in list(v.fixed.items()):
        for law in loops.values():
            law[name] = [float(value)] * 3
    options = {}
    for key, value in values.items():
        group, name = key.split(".", 1)
        if group == "controller":
            options[name] = float(value)
            continue
        law = loops["position" if group == "position" else "attitude"]
        axes = range(3) if group == "position" else ((0, 1) if group == "roll_pitch" else (2,))
        if name == "p/q":
            p, q = odd_ratio(float(value))
            updates = {"p": p, "q": q}
        else:
            updates = {name: float(value)}
        for n, x in updates.items():
            arr = [float(a) for a in law[n]]
            for i in axes:
                arr[i] = float(x)
            law[n] = arr
    if v.kind == "gftsmc":
        for law in loops.values():
            law["reaching"] = v.reaching
    return base.replace(position=base.position.replace(**loops["position"]),
                        attitude=base.attitude.replace(**loops["attitude"]), **options)


def values_from(variant: str, ctl: _core.Controller) -> Dict[str, float]:
    """The tuned values of a controller (inverse of :func:`controller_from` on the search space)."""
    out = {}
    for key, _, _, _ in search_space(variant):
        group, name = key.split(".", 1)
        if group == "controller":
            out[key] = float(getattr(ctl, name))
            continue
        law = ctl.position if group == "position" else ctl.attitude
        axis = 2 if group == "yaw" else 0
        out[key] = float(law.p[axis] / law.q[axis]) if name == "p/q" else float(getattr(law, name)[axis])
    return out


def start_values(variant: str, spec: str) -> Dict[str, float]:
    """Where a warm-started run's CMA-ES begins (``quadsmc tune --start``; docs/methods.md#warm-start):
    ``spec`` is a preset (the variant's own law in it, e.g. ``"crazyflie_robust"``) or ``"smc/PRESET"`` for
    a GFTSMC variant, started from that preset's SMC through the embedding of docs/theory.md#gftsmc-smc-limit:
    the terminal terms at the floors of their boxes (α, k1 and ε low, γ2 = ρ2 at the top of theirs, near
    1), so that s ≈ ė + β e with β = c and the reaching law ≈ k2 s + η sat(s/Φ) with k2 = k."""
    kind, _, preset = spec.rpartition("/")
    if preset not in PRESETS:
        raise ValueError(f"start must be PRESET or smc/PRESET with PRESET one of {', '.join(PRESETS)} (got {spec!r})")
    v = _variant(variant)
    # a preset holds the law's gains only: a controller option (an observer's bandwidth) begins at the
    # floor of its box, the nearest to the preset's law without it (at the box's centre, 12.6 rad/s, the
    # observer alone makes the Crazyflie's flight-loop SMC and NTSMC lose the track)
    centre = {n: lo for n, lo, hi, log in search_space(variant) if n.startswith("controller.")}
    if not kind or kind == v.kind:
        return {**values_from(variant, _core.default_controller(v.kind, preset)), **centre}
    if kind != "smc" or v.kind != "gftsmc":
        raise ValueError(f"start {spec!r}: a {v.kind} run starts from its own law's preset or, for GFTSMC, "
                         f"from an SMC's (smc/PRESET); not from {kind}")
    smc = _core.default_controller("smc", preset)
    out = dict(centre)
    for key, lo, hi, _ in search_space(variant):
        group, name = key.split(".", 1)
        if group == "controller":
            continue
        law = smc.position if group == "position" else smc.attitude
        axis = 2 if group == "yaw" else 0
        taken = {"beta": "c", "k2": "k", "eta": "eta", "phi": "phi"}
        out[key] = (float(getattr(law, taken[name])[axis]) if name in taken else hi if name in ("gamma2", "rho2") else lo)
    return out


def header_entries(kind: str, ctl: _core.Controller, variant: Optional[str] = None) -> List[Tuple[str, float, float, float]]:
    """A controller's parameters as defaults.hpp holds them, by name: for every parameter of the
    law's description, its position value (x), roll/pitch value (roll) and yaw value; with ``variant``,
    then each controller option that variant tunes (the observer's bandwidth), its value in the
    position column (defaults.hpp's option rows)."""
    rows = [(n, float(getattr(ctl.position, n)[0]), float(getattr(ctl.attitude, n)[0]), float(getattr(ctl.attitude, n)[2]))
            for n in parameter_names(kind)]
    options = _variant(variant).options if variant is not None else ()
    return rows + [(o.name, float(getattr(ctl, o.name)), 0.0, 0.0) for o in options]


def shipped_variants(kind: str) -> Tuple[str, ...]:
    """The variants a preset's table of ``kind`` may come from (docs/methods.md#observer-in-the-defaults):
    the law as it is and, where one exists, the law with the position loop's disturbance observer; the
    ablation variants are studied, never shipped."""
    return tuple(v for v in (kind, f"{kind}_observer") if v in VARIANTS)


def header_values(kind: str, ctl: _core.Controller) -> List[float]:
    """The values of :func:`header_entries`, flat: position, roll/pitch, yaw of each parameter."""
    return [v for _, *values in header_entries(kind, ctl) for v in values]


def tuning_scenarios(base: Optional[_core.Scenario] = None, seeds: Sequence[int] = SEEDS) -> List[_core.Scenario]:
    base = _core.Scenario.paper() if base is None else base
    return [base.replace(disturbance=base.disturbance.replace(seed=s)) for s in seeds]


def run_many(controllers: Sequence[Optional[_core.Controller]], scenarios: Sequence[_core.Scenario],
             workers: int, engine: str = "auto", executor=None) -> List[Optional[List[dict]]]:
    """Every controller on every scenario in one C++ batch over worker threads; ``None`` in,
    ``None`` out (an invalid parameter set is never run). A generation's candidates share a law
    kind, so the batch engine packs them side by side (``engine`` as in ``quadsmc.montecarlo``).
    With an ``executor`` (e.g. a Dask client's, ``quadsmc.study.dask_executor``) the generation
    is split into one chunk per candidate, spread over the executor's workers; every run is a pure
    function of its scenario, so the result is the same."""
    pairs = [(i, s) for i, c in enumerate(controllers) if c is not None for s in scenarios]
    if executor is not None and pairs:
        from .study import _run_chunk

        live = [i for i, c in enumerate(controllers) if c is not None]
        futures = [executor.submit(_run_chunk, list(scenarios), [controllers[i]] * len(scenarios), workers, engine)
                   for i in live]
        runs = [r for f in futures for r in f.result()]
    else:
        from .study import _run_chunk

        runs = _run_chunk([s for _, s in pairs], [controllers[i] for i, _ in pairs], workers, engine) if pairs else []
    out: List[Optional[List[dict]]] = [None if c is None else [] for c in controllers]
    for (i, _), r in zip(pairs, runs):
        out[i].append(r)
    return out


def evaluate(ctl: _core.Controller, scenarios: Sequence[_core.Scenario], workers: int = 1, risk: str = "mean",
             limits: str = "penalty", cost: str = "tv") -> float:
    runs = run_many([ctl], scenarios, workers)[0]
    return cost_of([r["metrics"] for r in runs], [r["status"] for r in runs], risk, limits, cost)


def evaluate_detail(ctl: _core.Controller, scenarios: Sequence[_core.Scenario], workers: int = 1, risk: str = "mean",
                    limits: str = "penalty", cost: str = "tv") -> Tuple[float, int, float]:
    """(cost, draws lost, cost on the draws kept): :func:`evaluate`'s cost, how many of the scenarios
    the controller loses (a run that diverged), and the same aggregate over the others (FAILED when
    it keeps none)."""
    runs = run_many([ctl], scenarios, workers)[0]
    costs = scenario_costs([r["metrics"] for r in runs], [r["status"] for r in runs], limits, cost)
    kept = [c for c in costs if c < FAILED]
    return aggregate(costs, risk), len(costs) - len(kept), (aggregate(kept, risk) if kept else FAILED)


# ------------------------------------------------------------------------------------------------
# One tuning run

@dataclass
class TuneResult:
    variant: str
    seed: int
    controller: _core.Controller
    cost: float  # on the tuning scenarios
    evaluations: int
    history: List[float]  # best cost after each CMA-ES generation
    seconds: float = 0.0
    held_out_cost: float = math.nan
    # every completed trial: (parameters, cost, the figures an objective kept with it)
    trials: List[Tuple[Dict[str, float], float, Dict[str, float]]] = field(default_factory=list, repr=False)
    # with selection by validation (select_along_run): the evaluations after which the chosen
    # candidate was the best so far, and [evaluations, training cost, validation cost, parameters]
    # per checkpoint (the last is the run's final candidate)
    selected_at: Optional[int] = None
    checkpoints: List[list] = field(default_factory=list, repr=False)
    restarts: int = 0  # IPOP restarts (tune(restarts="ipop"))
    # the held-out draws this run's controller loses, and its cost on the draws it keeps (FAILED if none):
    # what ranks seeds that all lose a draw (VariantReport.best)
    validation_divergences: int = 0
    held_out_kept_cost: float = math.nan

    @property
    def kind(self) -> str:
        return VARIANTS[self.variant].kind

    @property
    def still_improving(self) -> bool:
        """Whether the last quarter of the budget lowered the best cost by more than 1 %."""
        if len(self.history) < 4:
            return True
        q = self.history[-(len(self.history) // 4) - 1]
        return self.history[-1] < 0.99 * q

    def summary(self) -> Dict[str, object]:
        """The run in one flat dict: its costs, budget and time, and the tuned parameters by name."""
        out: Dict[str, object] = {"variant": self.variant, "kind": self.kind, "seed": self.seed, "cost": self.cost,
                                  "held_out_cost": self.held_out_cost, "evaluations": self.evaluations,
                                  "seconds": self.seconds, "restarts": self.restarts,
                                  "still_improving": self.still_improving}
        out.update(values_from(self.variant, self.controller))
        return out

    def to_frame(self):
        """One row per completed trial, in the order run: its parameters and its cost."""
        import pandas as pd

        return pd.DataFrame([dict(params, trial=i, cost=cost) for i, (params, cost, _) in enumerate(self.trials)],
                            columns=["trial", "cost", *(k for k, _, _, _ in search_space(self.variant))])


INSTALL_TUNE = 'pip install optuna cmaes (from a checkout: pip install ".[tune]")'


def optuna_or_error(what: str) -> None:
    """A clear one-line error (ValueError, which the command line prints without a traceback)
    when Optuna, which the tuner and the Pareto study need, is not installed."""
    try:
        import optuna  # noqa: F401
        import cmaes  # noqa: F401
    except ImportError as e:
        raise ValueError(f"{what} needs Optuna and cmaes ({e.name} is not installed): {INSTALL_TUNE}") from None


def _optuna():
    try:
        import optuna
    except ImportError as e:
        raise ImportError(f"the tuner needs Optuna: {INSTALL_TUNE}") from e
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def storage_from(storage: Optional[str]):
    """An Optuna storage: None (memory), a file path (SQLite) or a database URL."""
    optuna = _optuna()
    if storage is None:
        return optuna.storages.InMemoryStorage()
    url = str(storage)
    if "://" not in url:
        url = f"sqlite:///{Path(url).resolve()}"
    return optuna.storages.RDBStorage(url)


class MirroredStudy:
    """An Optuna study the sampler works on in memory, mirrored into a persistent storage one
    generation at a time. Asking an RDB storage for every trial cost 0.15-0.3 s per trial here,
    more than the evaluation; the mirror keeps the resumability at one write per generation.

    ``storage`` None keeps everything in memory. Otherwise the stored study of ``name`` must carry
    the same ``definition`` (else ValueError naming what differs), and its completed trials, with
    the sampler state they carry, are loaded first: the search goes on where it stopped, and no
    finished evaluation is run again."""

    def __init__(self, sampler, directions: Sequence[str], storage, name: str, definition: Mapping):
        optuna = _optuna()
        self.study = optuna.create_study(sampler=sampler, directions=list(directions))
        self.persistent = None
        if storage is None:
            return
        st = storage_from(storage) if isinstance(storage, (str, Path)) else storage
        self.persistent = optuna.create_study(study_name=name, storage=st, directions=list(directions),
                                              load_if_exists=True)
        stored = self.persistent.user_attrs.get("definition")
        if stored is None:
            self.persistent.set_user_attr("definition", dict(definition))
        else:
            differs = [k for k in definition if stored.get(k) != definition[k]]
            if differs:
                raise ValueError(f"study {name!r} in {storage} was made with a different {', '.join(differs)}; "
                                 "use another storage or study name")
        self.study.add_trials(self.persistent.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)))

    def save(self, batch: Sequence) -> None:
        """Writes the finished trials of ``batch`` to the persistent storage."""
        if self.persistent is None:
            return
        numbers = {t.number for t in batch}
        self.persistent.add_trials([t for t in self.study.get_trials(deepcopy=False) if t.number in numbers])


def tune(variant: str, budget_per_parameter: int = BUDGET_PER_PARAMETER, seed: int = 0, workers: int = 2,
         scenarios: Optional[Sequence[_core.Scenario]] = None, storage=None, study_name: Optional[str] = None,
         progress: Optional[Callable[[str, int, int, float], None]] = None, risk: str = "mean",
         limits: str = "penalty", model: Optional[_core.QuadParams] = None, executor=None,
         objective: Optional[Tuple[str, Callable[[Sequence[dict]], float]]] = None,
         x0: Optional[Mapping[str, float]] = None, sigma0: Optional[float] = None,
         restarts: Optional[str] = None, cost: str = "tv") -> TuneResult:
    """CMA-ES over the variant's search space. Deterministic for a given seed and independent of
    the number of workers (a generation is asked before it is evaluated). With a persistent
    storage the study resumes: completed trials count towards the budget and are not re-run.
    ``risk`` and ``limits`` choose the aggregate and how the input limits enter
    (docs/methods.md#robust-tuning); ``model``, when given, is the vehicle every candidate assumes (a robust study's
    scenarios vary the plant, and the candidates must not know it); ``executor`` spreads each
    generation's runs over a cluster (see run_many).

    ``variant`` is a name (see VARIANTS) or a controller of your own (quadsmc.user) that declares
    ``parameters`` ({name: (low, high)} or (low, high, log)) and ``with_parameters(**values)``; it
    gets the same optimiser, budget per parameter and cost, and runs at Python speed.

    ``objective`` = (name, f) replaces the cost: f maps a candidate's runs (dicts with "status"
    and "metrics", one per scenario) to the value minimised, or to (value, {figure: number}) whose
    figures are kept with the trial (the robust fronts' scalarised costs, quadsmc.pareto). ``x0`` starts CMA-ES's mean there instead of at the centre of the box (the
    first trial is x0 itself), with step ``sigma0`` in the box scaled to [0, 1] (default 1/6).

    ``cost="chattering"`` adds the chattering terms of docs/methods.md#chattering-in-the-cost to every run's cost.

    ``restarts="ipop"`` restarts CMA-ES when a run stalls (docs/methods.md#tuning-procedure): once the best cost
    of the current leg has fallen by less than 1 % over its last max(10 generations, a tenth of the
    budget), a new leg begins at a random point of the box with twice the population, within the
    same budget. ``TuneResult.restarts`` counts the restarts."""
    scenarios = tuning_scenarios() if scenarios is None else list(scenarios)
    # an actuator model's lag is searched over what the nominal scenario's motors could be
    vname, space, make = _spec(variant, scenarios[0].actuators.motor_time_constant if scenarios else 0.0)
    for name, val, lo in (("budget_per_parameter", budget_per_parameter, 1), ("workers", workers, 1), ("seed", seed, 0)):
        if isinstance(val, bool) or not isinstance(val, int) or val < lo:
            raise ValueError(f"{name} must be an integer >= {lo} (got {val!r})")
    if risk not in RISKS:
        raise ValueError(f"risk must be one of {', '.join(RISKS)} (got {risk!r})")
    if limits not in LIMIT_MODES:
        raise ValueError(f"limits must be one of {', '.join(LIMIT_MODES)} (got {limits!r})")
    if cost not in COSTS:
        raise ValueError(f"cost must be one of {', '.join(COSTS)} (got {cost!r})")
    optuna = _optuna()
    dists = {n: optuna.distributions.FloatDistribution(lo, hi, log=log) for n, lo, hi, log in space}
    total = budget_per_parameter * len(space)
    popsize = population(len(space))
    if x0 is not None:
        missing = [n for n, *_ in space if n not in x0]
        if missing:
            raise ValueError(f"x0 must give every tuned parameter (missing: {', '.join(missing)})")
        x0 = {n: min(max(float(x0[n]), lo), hi) for n, lo, hi, _ in space}
    if sigma0 is not None and not (0.0 < sigma0 <= 1.0):
        raise ValueError(f"sigma0 must be in (0, 1] (got {sigma0!r})")
    if restarts not in RESTARTS:
        raise ValueError(f"restarts must be None or one of {', '.join(r for r in RESTARTS if r)} (got {restarts!r})")
    definition = {"variant": vname, "seed": seed, "space": [list(s) for s in space],
                  "scenarios": [repr(s) for s in scenarios], "risk": risk, "limits": limits,
                  "model": repr(model) if model is not None else None}
    if objective is not None or x0 is not None:
        definition.update(objective=objective[0] if objective else None, x0=x0, sigma0=sigma0)
    definition.update(restarts=restarts)  # a study stored without the key had none, and compares equal
    if cost != "tv":  # likewise: a study stored without it was tuned on today's cost
        definition.update(cost=cost)
    mirrored = MirroredStudy(_cma_leg(optuna, space, seed, popsize, 0, x0, sigma0), ["minimize"], storage,
                             study_name or f"{vname}-seed{seed}", definition)
    study = mirrored.study
    t0 = time.perf_counter()
    complete = optuna.trial.TrialState.COMPLETE

    def done() -> List:
        return study.get_trials(deepcopy=False, states=(complete,))

    if not done():  # CMA-ES's first generation is drawn around x0 (default: the centre), x0 itself first
        study.enqueue_trial(dict(x0) if x0 is not None else
                            {n: (math.sqrt(lo * hi) if log else (lo + hi) / 2) for n, lo, hi, log in space})
    legs = [t.user_attrs.get("leg", 0) for t in done()]  # a resumed study goes on in its last leg
    leg = max(legs, default=0)
    leg_start = legs.index(leg) if legs else 0
    if leg:
        study.sampler = _cma_leg(optuna, space, seed, popsize, leg, x0, sigma0)
    while len(done()) < total:
        if restarts and _stalled([t.value for t in done()[leg_start:]], popsize << leg, total):
            leg, leg_start = leg + 1, len(done())
            study.sampler = _cma_leg(optuna, space, seed, popsize, leg, x0, sigma0)
        batch = [study.ask(dists) for _ in range(min(popsize << leg, total - len(done())))]
        ctls: List[Optional[_core.Controller]] = []
        for trial in batch:
            try:
                c = make(trial.params)
                ctls.append(c if model is None else c.replace(model=model))
            except ValueError:
                ctls.append(None)
        for trial, runs in zip(batch, run_many(ctls, scenarios, workers, executor=executor)):
            if runs is None:
                value = FAILED
            elif objective is not None:
                value = objective[1](runs)
                if isinstance(value, tuple):  # (cost, figures kept with the trial)
                    value, attrs = value
                    trial.set_user_attr("figures", dict(attrs))
                value = float(value)
            else:
                value = cost_of([r["metrics"] for r in runs], [r["status"] for r in runs], risk, limits, cost)
            if not math.isfinite(value):  # Optuna fails a NaN trial, and a failed trial would be asked again forever
                value = FAILED
            if restarts:
                trial.set_user_attr("leg", leg)
            study.tell(trial, value)
        mirrored.save(batch)
        if progress:
            progress(vname, len(done()), total, study.best_value)
    trials = sorted(done(), key=lambda t: t.number)
    history, best = [], math.inf
    for i, t in enumerate(trials):
        best = min(best, t.value)
        if (i + 1) % popsize == 0 or i + 1 == len(trials):
            history.append(best)
    bt = study.best_trial
    return TuneResult(vname, seed, make(bt.params), float(bt.value), len(trials), history, time.perf_counter() - t0,
                      trials=[(dict(t.params), float(t.value), dict(t.user_attrs.get("figures", {}))) for t in trials],
                      restarts=leg)


RESTARTS = (None, "ipop")
STALL_TOLERANCE = 0.01  # a leg whose best cost falls by less than this fraction over its window has stalled


def _stalled(costs: Sequence[float], population: int, total: int) -> bool:
    """Whether a CMA-ES leg (its costs in order) has stalled: its best cost fell by less than 1 %
    over its last max(10 generations, a tenth of the budget) evaluations (docs/methods.md#tuning-procedure)."""
    window = max(10 * population, total // 10)
    if len(costs) <= window:
        return False
    return min(costs) > (1.0 - STALL_TOLERANCE) * min(costs[:-window])


def _cma_leg(optuna, space, seed: int, popsize: int, leg: int, x0: Optional[Mapping[str, float]],
             sigma0: Optional[float]):
    """The CMA-ES sampler of one leg of a run: leg 0 as asked; leg k > 0 (an IPOP restart) with
    k-fold doubled population, its own seed and a mean drawn uniformly in the box (in the logarithm
    for log-scaled parameters). Each leg keeps its state under its own key, so the sampler of a
    new leg starts afresh and a resumed leg restores its own."""
    import warnings

    if leg:
        rng = np.random.default_rng([seed, leg])
        x0 = {n: (lo * (hi / lo) ** u if log else lo + u * (hi - lo))
              for (n, lo, hi, log), u in zip(space, rng.uniform(size=len(space)))}
        sigma0 = None
    with warnings.catch_warnings():  # sigma0 is deprecated in Optuna's API but still honoured
        warnings.simplefilter("ignore")
        sampler = optuna.samplers.CmaEsSampler(seed=seed + 7919 * leg, popsize=popsize << leg, n_startup_trials=0,
                                               x0=x0, sigma0=sigma0, warn_independent_sampling=False)
    if leg:
        if not isinstance(getattr(sampler, "_attr_prefix", None), str):
            raise RuntimeError("this Optuna's CmaEsSampler keeps its state differently; restarts need Optuna 3.4-5.x")
        sampler._attr_prefix = f"ipop{leg}:{sampler._attr_prefix}"
    return sampler


def population(dimension: int) -> int:
    """CMA-ES's default population for a search space of ``dimension`` parameters (Hansen's
    4 + ⌊3 ln n⌋): one generation, and one entry of a TuneResult's history, per this many trials."""
    return 4 + int(math.floor(3 * math.log(dimension)))


def history_evaluations(dimension: int, evaluations: int, generations: int) -> List[int]:
    """The number of evaluations behind each entry of a TuneResult's history (the last
    generation may be cut short by the budget)."""
    pop = population(dimension)
    return [min((i + 1) * pop, evaluations) for i in range(generations)]


def _spec(variant, motor_lag: float = 0.0) -> Tuple[str, List[Tuple[str, float, float, bool]], Callable[[Mapping[str, float]], object]]:
    """(name, search space, values -> controller) of a variant name or of a user's controller."""
    if isinstance(variant, str):
        _variant(variant)
        return variant, search_space(variant, motor_lag), lambda values: controller_from(variant, values)
    from .user import UserController

    law = variant.law if isinstance(variant, UserController) else variant
    name = variant.name if isinstance(variant, UserController) else UserController(law).name
    params = getattr(law, "parameters", None)
    if not isinstance(params, Mapping) or not params or not callable(getattr(law, "with_parameters", None)):
        raise ValueError(f"controller {name!r}: to be tuned it declares parameters = {{name: (low, high)}} and a "
                         "method with_parameters(**values) returning the controller with those values")
    space = []
    for key, rng in params.items():
        try:
            lo, hi, *rest = (float(x) for x in rng)
        except (TypeError, ValueError):
            raise ValueError(f"controller {name!r}: parameters[{key!r}] must be (low, high) or (low, high, log)") from None
        log = bool(rest[0]) if rest else lo > 0
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi) or (log and lo <= 0):
            raise ValueError(f"controller {name!r}: parameters[{key!r}] must have finite low < high"
                             f"{' and low > 0 (log scale)' if log else ''} (got {tuple(rng)!r})")
        space.append((str(key), lo, hi, log))
    return name, space, lambda values: UserController(law.with_parameters(**values), name)


# ------------------------------------------------------------------------------------------------
# Selection along a run: early stopping by validation draws (docs/methods.md#robust-tuning)

CHECKPOINTS = 24  # points along a run at which the best-so-far candidate is scored
SELECTIONS = ("final", "validation")


def checkpoints(trials: Sequence[Tuple[Mapping[str, float], float, object]], per_run: int = CHECKPOINTS
                ) -> List[Tuple[int, float, Dict[str, float]]]:
    """The best-so-far candidate of a run (its trials in order: (parameters, cost, ...)) after up to
    ``per_run`` numbers of evaluations spaced evenly in their logarithm, the last being the whole
    run: [(evaluations, cost, parameters)], one entry per distinct candidate (a candidate that stays
    the best across several marks is listed at the first)."""
    if isinstance(per_run, bool) or not isinstance(per_run, int) or per_run < 1:
        raise ValueError(f"per_run must be an integer >= 1 (got {per_run!r})")
    if not trials:
        return []
    improvements = []  # (evaluations, cost, index of the trial) each time the best so far falls
    for i, (_, cost, *_) in enumerate(trials):
        if not improvements or cost < improvements[-1][1]:
            improvements.append((i + 1, float(cost), i))
    marks = np.unique(np.geomspace(1, len(trials), per_run).round().astype(int)) if per_run > 1 else [len(trials)]
    out: List[Tuple[int, float, Dict[str, float]]] = []
    last = -1
    for m in marks:
        _, cost, i = [x for x in improvements if x[0] <= m][-1]
        if i != last:
            out.append((int(m), cost, dict(trials[i][0])))
            last = i
    return out


def select_along_run(variant, result: TuneResult, validation: Sequence[_core.Scenario], workers: int = 2,
                     risk: str = "mean", limits: str = "penalty", model: Optional[_core.QuadParams] = None,
                     per_run: int = CHECKPOINTS, executor=None, cost: str = "tv") -> TuneResult:
    """Early stopping: scores the run's best-so-far candidate at its checkpoints on the
    ``validation`` scenarios (each controller keeping ``model``) and makes the one with the lowest
    validation cost the run's result (ties to the earlier). Sets ``controller``, ``cost`` (its
    training cost), ``held_out_cost`` (its validation cost), ``selected_at`` and ``checkpoints``.
    Where the validation cost rises while the training cost still falls, the run has begun to fit
    its training scenarios rather than the set they are drawn from."""
    _, _, make = _spec(variant)
    picks = checkpoints(result.trials, per_run)
    ctls = []
    for _, _, params in picks:
        c = make(params)
        ctls.append(c if model is None else c.replace(model=model))
    scored = []
    for (m, j, params), c, runs in zip(picks, ctls, run_many(ctls, validation, workers, executor=executor)):
        jv = FAILED if runs is None else cost_of([r["metrics"] for r in runs], [r["status"] for r in runs], risk, limits, cost)
        scored.append((m, j, jv, params))
    m, j, jv, params = min(scored, key=lambda t: (t[2], t[0]))
    result.controller, result.cost, result.held_out_cost, result.selected_at = make(params), j, jv, m
    result.checkpoints = [[float(a), float(b), float(c), dict(d)] for a, b, c, d in scored]
    return result


# ------------------------------------------------------------------------------------------------
# The whole procedure: several tuner seeds, held-out scoring, the default chosen

@dataclass
class VariantReport:
    variant: str
    runs: List[TuneResult]

    @property
    def best(self) -> TuneResult:
        """The run that ships (BEST_SEED_RULE): the lowest held-out cost; among runs that all lose a
        held-out draw (each cost the divergence penalty), the fewest draws lost, then the lowest cost on
        the draws kept."""
        return min(self.runs, key=selection_key)

    def spread(self) -> Dict[str, float]:
        h = [r.held_out_cost for r in self.runs]
        return {"best": min(h), "median": statistics.median(h), "worst": max(h)}


BEST_SEED_RULE = ("the lowest validation cost; where every seed loses a validation draw (each cost the divergence "
                  "penalty), the fewest draws lost, then the lowest cost on the draws kept")


def selection_key(r: TuneResult) -> Tuple[float, int, float, int]:
    """How runs are ranked for shipping, best first (BEST_SEED_RULE)."""
    kept = r.held_out_kept_cost if math.isfinite(r.held_out_kept_cost) else r.held_out_cost
    return (r.held_out_cost, r.validation_divergences, kept, r.seed)


def fair_study(variants: Sequence[str] = KINDS, tuner_seeds: Sequence[int] = TUNER_SEEDS,
               budget_per_parameter: int = BUDGET_PER_PARAMETER, workers: int = 2, storage=None,
               scenarios: Optional[Sequence[_core.Scenario]] = None,
               held_out: Optional[Sequence[_core.Scenario]] = None,
               progress: Optional[Callable[[str], None]] = None, risk: str = "mean",
               limits: str = "penalty", model: Optional[_core.QuadParams] = None,
               select: str = "final", restarts: Optional[str] = None, cost: str = "tv",
               start: Optional[Mapping[str, Mapping[str, float]]] = None) -> Dict[str, VariantReport]:
    """Tunes every variant from every tuner seed and scores each result on held-out noise seeds.
    ``select="final"`` takes each run's best candidate at the end of its budget; ``"validation"``
    takes the checkpoint along the run that the held-out scenarios score best (select_along_run).
    ``start`` maps a variant to the point its runs' CMA-ES begins at (:func:`start_values`; the others
    begin at the centre of the box)."""
    if len(set(tuner_seeds)) < 1:
        raise ValueError("tuner_seeds must name at least one seed")
    if select not in SELECTIONS:
        raise ValueError(f"select must be one of {', '.join(SELECTIONS)} (got {select!r})")
    held_out = tuning_scenarios(seeds=HELD_OUT_SEEDS) if held_out is None else list(held_out)
    st = storage_from(storage) if isinstance(storage, (str, Path)) else storage
    reports = {}
    for v in variants:
        runs = []
        for s in tuner_seeds:
            r = tune(v, budget_per_parameter, s, workers, scenarios, st,
                     progress=(lambda name, d, n, c: progress(f"  {name} seed {s}: {d}/{n} evaluations, best cost {c:.5g}"))
                     if progress else None, risk=risk, limits=limits, model=model, restarts=restarts, cost=cost,
                     x0=(start or {}).get(v))
            scored = r.controller if model is None else r.controller.replace(model=model)
            if select == "validation":
                select_along_run(v, r, held_out, workers, risk, limits, model, cost=cost)
                r.held_out_kept_cost = r.held_out_cost
                if r.held_out_cost >= FAILED:
                    scored = r.controller if model is None else r.controller.replace(model=model)  # the chosen one
                    _, r.validation_divergences, r.held_out_kept_cost = evaluate_detail(scored, held_out, workers, risk,
                                                                                        limits, cost)
            else:
                r.held_out_cost, r.validation_divergences, r.held_out_kept_cost = evaluate_detail(
                    scored, held_out, workers, risk, limits, cost)
            if progress:
                at = f", chosen at {r.selected_at}" if r.selected_at is not None else ""
                progress(f"{v} seed {s}: cost {r.cost:.5g}, held-out {r.held_out_cost:.5g}{at}, {r.evaluations} "
                         f"evaluations in {r.seconds:.0f} s{' (still improving)' if r.still_improving else ''}")
            runs.append(r)
        reports[v] = VariantReport(v, runs)
    return reports


def report_dict(reports: Mapping[str, VariantReport], seconds: float) -> dict:
    out = {"seconds": seconds, "budget_per_parameter": None, "variants": {}}
    for v, rep in reports.items():
        out["variants"][v] = {
            "description": VARIANTS[v].description, "tuned_parameters": len(search_space(v)),
            "best_seed": rep.best.seed, "held_out_cost": rep.spread(), "best_seed_rule": BEST_SEED_RULE,
            "validation_divergences": [r.validation_divergences for r in rep.runs],
            "runs": [{"seed": r.seed, "cost": r.cost, "held_out_cost": r.held_out_cost,
                      "validation_divergences": r.validation_divergences, "held_out_kept_cost": r.held_out_kept_cost,
                      "evaluations": r.evaluations,
                      "seconds": r.seconds, "still_improving": r.still_improving, "history": r.history,
                      "values": values_from(v, r.controller), "restarts": r.restarts,
                      **({"selected_at": r.selected_at, "checkpoints": r.checkpoints} if r.selected_at is not None else {})}
                     for r in rep.runs]}
    return out


def report_table(reports: Mapping[str, VariantReport]) -> str:
    lines = [f"{'controller':<18}{'tuned':>6}{'evals':>7}{'best':>9}{'median':>9}{'worst':>9}  held-out cost per tuner seed",
             "-" * 96]
    for v, rep in reports.items():
        sp = rep.spread()
        per = ", ".join(f"s{r.seed}: {r.held_out_cost:.4g}{'*' if r.still_improving else ''}"
                        f"{f' @{r.selected_at}' if r.selected_at is not None else ''}" for r in rep.runs)
        lines.append(f"{v:<18}{len(search_space(v)):>6}{rep.runs[0].evaluations:>7}{sp['best']:>9.4g}{sp['median']:>9.4g}"
                     f"{sp['worst']:>9.4g}  {per}")
    lines.append("(* the best cost still fell by more than 1 % over the last quarter of the budget"
                 + ("; @N: the candidate chosen by the held-out scenarios was the best after N evaluations)"
                    if any(r.selected_at is not None for rep in reports.values() for r in rep.runs) else ")"))
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------------
# Writing the result into the C++ defaults

PRESETS = _core.PRESETS  # the tuned sets of defaults.hpp, two per vehicle (docs/methods.md#robust-tuning)
# where tools/write_defaults.py (the source checkout's, not the package's) puts each tuned set
MARKERS = {"robust": ("// BEGIN ROBUST GAINS (tools/write_defaults.py, from quadsmc tune --robust)", "// END ROBUST GAINS"),
           "nominal": ("// BEGIN NOMINAL GAINS (tools/write_defaults.py, from quadsmc tune)", "// END NOMINAL GAINS"),
           "crazyflie_robust": ("// BEGIN CRAZYFLIE ROBUST GAINS (tools/write_defaults.py, from quadsmc tune --robust "
                                "--scenario crazyflie)", "// END CRAZYFLIE ROBUST GAINS"),
           "crazyflie_nominal": ("// BEGIN CRAZYFLIE NOMINAL GAINS (tools/write_defaults.py, from quadsmc tune "
                                 "--scenario crazyflie)", "// END CRAZYFLIE NOMINAL GAINS"),
           "paper_flight_robust": ("// BEGIN PAPER FLIGHT ROBUST GAINS (tools/write_defaults.py, from quadsmc tune --robust "
                                   "--scenario paper_flight)", "// END PAPER FLIGHT ROBUST GAINS"),
           "crazyflie_flight_robust": ("// BEGIN CRAZYFLIE FLIGHT ROBUST GAINS (tools/write_defaults.py, from quadsmc tune "
                                       "--robust --scenario crazyflie_flight)", "// END CRAZYFLIE FLIGHT ROBUST GAINS")}


def preset_of(robust: bool, scenario: Optional[str]) -> str:
    """The preset a study's tuned set becomes: the procedure's (robust or nominal), prefixed by the
    built-in study it ran on (``--scenario crazyflie``); a study on the paper scenario writes the
    paper vehicle's sets."""
    name = "robust" if robust else "nominal"
    return f"{scenario}_{name}" if scenario and f"{scenario}_{name}" in PRESETS else name


def write_report(path: Path, reports: Mapping[str, VariantReport], seconds: float, budget_per_parameter: int,
                 settings: Optional[Mapping[str, object]] = None) -> None:
    """tune.json: the study's report, with ``settings`` (how it was run) at the top level."""
    d = report_dict(reports, seconds)
    d["budget_per_parameter"] = budget_per_parameter
    d.update(settings or {})
    path.write_text(json.dumps(d, indent=2))


def __getattr__(name):
    if name in ("write_defaults", "cpp_block"):  # their earlier home
        raise AttributeError(f"quadsmc.tune.{name} moved out of the installed package (it rewrites a source file): "
                             "use tools/write_defaults.py of the source checkout")
    raise AttributeError(f"module 'quadsmc.tune' has no attribute {name!r}")


from ._entry import make_callable  # noqa: E402 - after the entry point it exposes

make_callable(__name__, tune)
