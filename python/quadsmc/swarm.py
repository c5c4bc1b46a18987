"""Formation flight (docs/methods.md#formation): N vehicles keep slots about a formation reference.
``quadsmc.formation`` is :func:`formation`; this module also holds the shapes and graphs.

* :func:`shape` makes slots: ``"line"``, ``"v"``, ``"grid"``, ``"circle"`` (or pass your own (n, 3)).
* :func:`graph` makes a communication graph: ``"chain"``, ``"ring"``, ``"star"``, ``"complete"``,
  ``"nearest"`` (the k nearest slots).
* :func:`formation` flies them: each vehicle its own law (any of the library's or a Composite),
  vehicle, wind and noise seed; leader–follower or consensus coupling; the control-barrier-function
  safety filter on each position loop's virtual control keeps every pair ``d_min`` apart on the
  position loop's model and the run reports every separation below it and every sample where the
  filter had no solution. The swarm steps in C++ (``quadsmc/formation.hpp``).
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _core
from . import objectives as ob

SHAPES = ("line", "v", "grid", "circle")
GRAPHS = ("chain", "ring", "star", "complete", "nearest")
STRATEGIES = ("consensus", "leader_follower")


def shape(kind: str, n: int, spacing: float = 0.5, columns: Optional[int] = None) -> np.ndarray:
    """Slots (n, 3) in metres about the formation reference, centred on it, in the x–y plane:
    ``line`` along y; ``v`` with the first vehicle at the apex and the arms trailing along −x at
    45°; ``grid`` row by row (``columns`` per row, default ⌈√n⌉); ``circle`` of circumference
    n × spacing (the neighbours ``spacing`` apart along the arc)."""
    if kind not in SHAPES:
        raise ValueError(f"shape must be one of {', '.join(SHAPES)} (got {kind!r})")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be an integer >= 1 (got {n!r})")
    if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing must be a number > 0 (m) (got {spacing!r})")
    s = np.zeros((n, 3))
    if kind == "line":
        s[:, 1] = (np.arange(n) - (n - 1) / 2) * spacing
    elif kind == "v":
        for i in range(1, n):
            rank, side = (i + 1) // 2, (1 if i % 2 else -1)
            s[i, 0] = -rank * spacing / math.sqrt(2)
            s[i, 1] = side * rank * spacing / math.sqrt(2)
        s[:, :2] -= s[:, :2].mean(axis=0)
    elif kind == "grid":
        cols = columns or int(math.ceil(math.sqrt(n)))
        if isinstance(cols, bool) or not isinstance(cols, (int, np.integer)) or cols < 1:
            raise ValueError(f"columns must be an integer >= 1 (got {columns!r})")
        idx = np.arange(n)
        s[:, 0] = (idx // cols) * spacing
        s[:, 1] = (idx % cols) * spacing
        s[:, :2] -= s[:, :2].mean(axis=0)
    else:
        r = n * spacing / (2 * math.pi) if n > 1 else 0.0
        a = 2 * math.pi * np.arange(n) / n
        s[:, 0], s[:, 1] = r * np.cos(a), r * np.sin(a)
    return s


def graph(kind: str, n: int, k: int = 2, slots: Optional[np.ndarray] = None) -> List[List[int]]:
    """Undirected adjacency lists: ``chain`` (i ~ i+1), ``ring`` (and n−1 ~ 0), ``star`` (all ~ 0),
    ``complete``, ``nearest`` (each slot with its k nearest slots, symmetrised; needs ``slots``)."""
    if kind not in GRAPHS:
        raise ValueError(f"graph must be one of {', '.join(GRAPHS)} (got {kind!r})")
    nb = [set() for _ in range(n)]

    def link(i, j):
        if i != j:
            nb[i].add(j)
            nb[j].add(i)

    if kind in ("chain", "ring"):
        for i in range(n - 1):
            link(i, i + 1)
        if kind == "ring" and n > 2:
            link(n - 1, 0)
    elif kind == "star":
        for i in range(1, n):
            link(0, i)
    elif kind == "complete":
        for i in range(n):
            for j in range(i + 1, n):
                link(i, j)
    else:
        if slots is None:
            raise ValueError("graph 'nearest' needs the slots")
        p = np.asarray(slots, dtype=float)
        for i in range(n):
            d = np.linalg.norm(p - p[i], axis=1)
            for j in np.argsort(d, kind="stable")[1:k + 1]:
                link(i, int(j))
    return [sorted(s) for s in nb]


@dataclass
class FormationResult:
    """What :func:`formation` returns: per-vehicle metrics and the formation's."""

    controllers: List[str]
    status: List[str]
    metrics: List[Dict[str, Any]]           # each vehicle's own (docs/methods.md#metrics), on its slot reference
    rms_error: np.ndarray                   # m: distance from the slot, from metrics_from on
    max_error: np.ndarray
    time_in_formation: np.ndarray           # s: within tolerance of the slot from then on (inf: never)
    formation_time: float                   # s: every vehicle within tolerance from then on
    min_distance: float                     # m: over the run and every pair
    min_pair: tuple
    min_time: float
    violations: int                         # entries of a pair into a distance below d_min
    violation_samples: int
    filter_active_samples: int
    infeasible_samples: int                 # vehicle-control samples where no acceleration met every constraint
    first_infeasible_time: float
    first_infeasible_vehicle: int
    d_min: float
    t: np.ndarray = field(repr=False, default=None)
    positions: np.ndarray = field(repr=False, default=None)        # (samples, n, 3)
    slot_positions: np.ndarray = field(repr=False, default=None)   # (samples, n, 3)
    min_distance_log: np.ndarray = field(repr=False, default=None)
    filter_active_log: np.ndarray = field(repr=False, default=None)  # vehicles the filter changed, per logged sample

    def summary(self) -> Dict[str, Any]:
        """The formation's figures in one flat dict (what the CLI's table shows)."""
        effort = [ob.effort(m) for m in self.metrics]
        return {"vehicles": len(self.status), "diverged": sum(s != "ok" for s in self.status),
                "rms_error_mean": float(np.nanmean(self.rms_error)), "max_error": float(np.nanmax(self.max_error)),
                "formation_time": self.formation_time, "min_distance": self.min_distance,
                "min_pair": self.min_pair, "min_time": self.min_time, "violations": self.violations,
                "infeasible_samples": self.infeasible_samples, "tv_u2_u3_mean": float(np.mean(effort))}

    def message(self) -> str:
        """One line on the safety of the run: what a user must not miss."""
        if self.infeasible_samples:
            head = (f"the safety filter had no solution in {self.infeasible_samples} vehicle-samples, first at "
                    f"t = {self.first_infeasible_time:.4f} s (vehicle {self.first_infeasible_vehicle}); ")
        else:
            head = "the safety filter always had a solution; "
        if self.violations:
            return head + (f"{self.violations} separation(s) below d_min = {self.d_min:g} m, the closest "
                           f"{self.min_distance:.4f} m (vehicles {self.min_pair[0]} and {self.min_pair[1]}, t = {self.min_time:.3f} s)")
        return head + f"no pair closer than d_min = {self.d_min:g} m (closest {self.min_distance:.4f} m)"


def _controller(c) -> _core.Controller:
    if isinstance(c, str):
        from ._simulate import CONTROLLER_KINDS

        if c not in CONTROLLER_KINDS:
            raise ValueError(f"controllers: unknown kind {c!r} (one of {', '.join(CONTROLLER_KINDS)}, or a Controller)")
        return _core.default_controller(c)
    if isinstance(c, _core.Controller):
        return c
    raise ValueError(f"controllers must be kinds, Controllers, or one per vehicle (got {type(c).__name__})")


def _per_vehicle(value, n: int, name: str) -> list:
    if isinstance(value, (list, tuple)):
        if len(value) != n:
            raise ValueError(f"{name} must be one value or one per vehicle ({n}) (got {len(value)})")
        return list(value)
    return [value] * n


def _plan(slots, n, scenario, controllers, vehicles, strategy, graph_kind, leader, spacing, d_min, margin,
          safety_filter, coupling, coupling_damping, delay_samples, drop_probability, cbf_rate, accel_limit,
          sensing_radius, sidestep_gain, tolerance, metrics_from, initial_positions, seed, log_every):
    """Every argument of :func:`formation` checked and built into what the C++ swarm runs: the
    vehicles' scenarios and controllers, the plan scenario, the options (checked by the swarm's own
    validation) and the controller names. Nothing is flown."""
    base = _core.Scenario.paper() if scenario is None else scenario
    if not isinstance(base, _core.Scenario):
        raise ValueError("scenario must be a quadsmc.Scenario")
    if isinstance(slots, str):
        s = shape(slots, n, spacing)
    else:
        s = np.asarray(slots, dtype=float)
        if s.ndim != 2 or s.shape[1] != 3 or len(s) < 1 or not np.all(np.isfinite(s)):
            raise ValueError(f"slots must be a shape name ({', '.join(SHAPES)}) or an array (n, 3) of finite offsets in m")
    n = len(s)
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy must be one of {', '.join(STRATEGIES)} (got {strategy!r})")
    if isinstance(graph_kind, str):
        neighbours = graph(graph_kind, n, slots=s)
    else:
        neighbours = [sorted(int(j) for j in row) for row in graph_kind]
    if leader is None:
        leader = [-1] + [0] * (n - 1)
    ctl_list = [_controller(c) for c in _per_vehicle(controllers, n, "controllers")]

    ctl_names = [c if isinstance(c, str) else "custom" for c in _per_vehicle(controllers, n, "controllers")]
    veh = _per_vehicle(base.vehicle if vehicles is None else vehicles, n, "vehicles")
    for v in veh:
        if not isinstance(v, _core.QuadParams):
            raise ValueError("vehicles must be a quadsmc.QuadParams or one per vehicle")
    if initial_positions is not None:
        p0 = np.asarray(initial_positions, dtype=float)
        if p0.shape != (n, 3) or not np.all(np.isfinite(p0)):
            raise ValueError(f"initial_positions must be an array ({n}, 3) of finite positions in m")
    ss = np.random.SeedSequence([int(seed), 0x466f726d])
    scenarios, models = [], []
    for i, child in enumerate(ss.spawn(n)):
        noise, turb = (int(w) for w in child.generate_state(2, dtype=np.uint64) >> np.uint64(1))
        x0 = np.array(base.initial_state, dtype=float)
        x0[:3] = p0[i] if initial_positions is not None else x0[:3] + s[i]
        wind = base.wind.replace(seed=turb) if base.wind.turbulence != "none" else base.wind
        scenarios.append(base.replace(vehicle=veh[i], initial_state=x0, disturbance=base.disturbance.replace(seed=noise),
                                      wind=wind))
        c = ctl_list[i]
        models.append(c if c.model is not None else c.replace(model=base.vehicle))
    options = dict(strategy=strategy, slots=[list(map(float, r)) for r in s], leader=[int(j) for j in leader],
                   neighbours=neighbours, coupling=coupling, coupling_damping=coupling_damping,
                   delay_samples=int(delay_samples), drop_probability=drop_probability, seed=int(seed),
                   safety_filter=bool(safety_filter), d_min=d_min, margin=margin, cbf_rate=cbf_rate, accel_limit=accel_limit,
                   sensing_radius=sensing_radius, sidestep_gain=sidestep_gain, tolerance=tolerance,
                   metrics_from=base.disturbance.t_on if metrics_from is None else metrics_from)
    if isinstance(log_every, bool) or not isinstance(log_every, int) or log_every < 0:
        raise ValueError(f"log_every must be an integer >= 0 (got {log_every!r})")
    _core._formation_check(options, n)
    return scenarios, models, base, options, ctl_names


def file_arguments(table: Mapping[str, Any], n: Optional[int] = None) -> Dict[str, Any]:
    """The keyword arguments of :func:`formation` a scenario file's [formation] table stands for
    (docs/scenarios.md): ``graph`` is ``graph_kind``; ``shape`` with ``n``, ``spacing`` and
    ``columns`` (or neither shape nor slots: a V of 5) become the slots; ``n`` overrides the
    table's count."""
    opts = dict(table)
    if "graph" in opts:
        opts["graph_kind"] = opts.pop("graph")
    if "shape" in opts or "slots" not in opts:
        kw = {k: opts.pop(k) for k in ("n", "spacing", "columns") if k in opts}
        count = kw.get("n", 5) if n is None else n
        opts["slots"] = shape(opts.pop("shape", "v"), count, kw.get("spacing", 0.5), kw.get("columns"))
    else:
        opts["slots"] = [list(map(float, r)) for r in opts["slots"]]
    return opts


def check(scenario: Optional[_core.Scenario] = None, controllers="gftsmc", **arguments) -> None:
    """Raises the ValueError :func:`formation` would raise for these arguments, without flying."""
    # formation()'s own signature gives the defaults: one list of them
    kw = {n: p.default for n, p in inspect.signature(formation).parameters.items() if n not in ("scenario", "controllers")}
    unknown = [k for k in arguments if k not in kw]
    if unknown:
        raise ValueError(f"formation: unknown argument {unknown[0]!r} (allowed: {', '.join(kw)})")
    kw.update(arguments)
    _plan(scenario=scenario, controllers=controllers, **kw)


def formation(slots: Union[str, np.ndarray] = "v", n: int = 5, scenario: Optional[_core.Scenario] = None,
              controllers: Union[str, _core.Controller, Sequence] = "gftsmc", vehicles=None, strategy: str = "consensus",
              graph_kind: Union[str, Sequence[Sequence[int]]] = "nearest", leader=None, spacing: float = 0.5,
              d_min: float = 0.3, margin: float = 0.05, safety_filter: bool = True, coupling: float = 1.0, coupling_damping: float = 1.0,
              delay_samples: int = 0, drop_probability: float = 0.0, cbf_rate: float = 4.0, accel_limit: float = 5.0,
              sensing_radius: float = 2.0, sidestep_gain: float = 1.0, tolerance: float = 0.05, metrics_from: Optional[float] = None,
              initial_positions: Optional[np.ndarray] = None, seed: int = 0, log_every: int = 100) -> FormationResult:
    """Flies a formation (docs/methods.md#formation) and returns its :class:`FormationResult`.

    ``scenario`` (default: the paper's) gives the formation reference, the step, duration, wind and
    actuators every vehicle flies; vehicle i gets its own noise and turbulence seeds from ``seed``
    and starts at its slot about the reference's start plus the scenario's initial offset, or at
    ``initial_positions[i]``. ``slots`` is a shape name (see :func:`shape`, with ``n`` and
    ``spacing``) or an (n, 3) array. ``controllers`` is a kind (``"gftsmc"``, ...), a Controller, or
    one per vehicle; ``vehicles`` a QuadParams or one per vehicle (the plants; every controller
    keeps the scenario's vehicle as its model unless it names its own). ``strategy``:
    ``"consensus"`` over ``graph_kind`` (a name of :func:`graph` or adjacency lists) with gain
    ``coupling`` (1/s²) and ``coupling_damping`` (s), or ``"leader_follower"`` with ``leader[i]``
    the vehicle i follows (default: vehicle 0 leads, everyone follows it; −1 marks the leader).
    ``delay_samples`` and ``drop_probability`` act on the messages. ``safety_filter`` keeps every
    pair ``d_min`` apart (its barrier keeps ``d_min + margin`` on the position loop's model, the
    margin for the attitude lag and the disturbances the model leaves out; barrier rate ``cbf_rate``, acceleration box ``accel_limit``, pairs within
    ``sensing_radius``; ``sidestep_gain``, 1/s, the right-hand rule that resolves head-on
    encounters: a closing pair each steps to its right in proportion to the closing speed)."""
    scenarios, models, base, options, ctl_names = _plan(
        slots, n, scenario, controllers, vehicles, strategy, graph_kind, leader, spacing, d_min, margin, safety_filter,
        coupling, coupling_damping, delay_samples, drop_probability, cbf_rate, accel_limit, sensing_radius,
        sidestep_gain, tolerance, metrics_from, initial_positions, seed, log_every)
    r = _core._formation_run(scenarios, models, base, options, log_every)
    return FormationResult(controllers=ctl_names, status=list(r["status"]), metrics=list(r["metrics"]),
                           rms_error=r["rms_error"], max_error=r["max_error"], time_in_formation=r["time_in_formation"],
                           formation_time=r["formation_time"], min_distance=r["min_distance"], min_pair=tuple(r["min_pair"]),
                           min_time=r["min_time"], violations=r["violations"], violation_samples=r["violation_samples"],
                           filter_active_samples=r["filter_active_samples"], infeasible_samples=r["infeasible_samples"],
                           first_infeasible_time=r["first_infeasible_time"],
                           first_infeasible_vehicle=r["first_infeasible_vehicle"], d_min=float(d_min), t=r["t"],
                           positions=r["positions"], slot_positions=r["slot_positions"],
                           min_distance_log=r["min_distance_log"], filter_active_log=r["filter_active_log"])
