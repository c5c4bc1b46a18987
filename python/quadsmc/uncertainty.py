"""The uncertainty model of the studies under uncertainty (docs/methods.md#uncertainty-set): what a
controller's model does not know about the vehicle and the air, with ranges, and the seeded,
reproducible draws of it that the verdict, the robust tuning and the robust fronts share.

* :class:`UncertaintySet` names what the model does not know and its ranges (the plant's mass,
  inertias, rotor inertia, thrust and drag coefficients; the steady wind's magnitude and sign per
  axis; the noise level; the motor time constant; a small initial offset). ``[uncertainty]`` in a
  scenario file states a user's own.
* :func:`robust_scenario` is the scenario the draws perturb: the paper's, with the input limits
  entering as saturation (the rotor model with its speed limits, docs/theory.md#actuators).
* :func:`draws` makes seeded, reproducible draws; the same draws are run for every controller
  (paired), :func:`training` and :func:`held_out` use streams of their own, and
  :func:`nominal_models` keeps every controller on the nominal vehicle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from . import _core

Range = Tuple[float, float]

# Why each range is what it is: docs/methods.md#uncertainty-set.
DEFAULT_RANGES: Dict[str, Range] = {
    "mass": (0.85, 1.15),               # factor: payload and battery, ±15 %
    "inertia": (0.8, 1.2),              # factor on each of Ixx, Iyy, Izz, drawn independently
    "rotor_inertia": (0.5, 1.5),        # factor: propellers differ, rarely measured
    "thrust_coeff": (0.9, 1.1),         # factor: rotor to rotor and with battery voltage
    "drag_coeff": (0.8, 1.2),           # factor
    "wind": (0.0, 2.0),                 # m/s2: |steady wind| per axis, its sign drawn too
    "noise": (0.0, 0.4),                # m/s2: standard deviation of the held noise
    "motor_time_constant": (0.0, 0.03), # s: first-order motor lag
    "initial_position": (0.0, 0.05),    # m: |offset| per axis, sign drawn
    "initial_attitude": (0.0, 0.05),    # rad: |offset| of roll and pitch, sign drawn
}
FACTORS = ("mass", "inertia", "rotor_inertia", "thrust_coeff", "drag_coeff")


@dataclass(frozen=True)
class UncertaintySet:
    """Ranges [low, high] of what the controllers' model does not know (docs/methods.md#uncertainty-set).
    Factors multiply the nominal vehicle's value; the others are absolute. Uniform draws."""

    mass: Range = DEFAULT_RANGES["mass"]
    inertia: Range = DEFAULT_RANGES["inertia"]
    rotor_inertia: Range = DEFAULT_RANGES["rotor_inertia"]
    thrust_coeff: Range = DEFAULT_RANGES["thrust_coeff"]
    drag_coeff: Range = DEFAULT_RANGES["drag_coeff"]
    wind: Range = DEFAULT_RANGES["wind"]
    noise: Range = DEFAULT_RANGES["noise"]
    motor_time_constant: Range = DEFAULT_RANGES["motor_time_constant"]
    initial_position: Range = DEFAULT_RANGES["initial_position"]
    initial_attitude: Range = DEFAULT_RANGES["initial_attitude"]

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise ValueError(f"uncertainty.{f.name} must be a range [low, high] of two numbers (got {value!r})") from None
            object.__setattr__(self, f.name, (lo, hi))
            low_ok = lo > 0 if f.name in FACTORS and f.name != "rotor_inertia" else lo >= 0
            rule = ("0 < low <= high (a factor on the nominal value)" if f.name in FACTORS and f.name != "rotor_inertia"
                    else "0 <= low <= high")
            if not (math.isfinite(lo) and math.isfinite(hi) and low_ok and lo <= hi):
                raise ValueError(f"uncertainty.{f.name} must be a range [low, high] with {rule} (got [{lo:g}, {hi:g}])")
        if self.initial_attitude[1] >= 1.0:
            raise ValueError(f"uncertainty.initial_attitude must be below 1 rad (got [{self.initial_attitude[0]:g}, "
                             f"{self.initial_attitude[1]:g}])")

    def to_dict(self) -> Dict[str, List[float]]:
        return {f.name: list(getattr(self, f.name)) for f in fields(self)}

    @staticmethod
    def from_mapping(table: Mapping[str, Any]) -> "UncertaintySet":
        """From a scenario file's ``[uncertainty]`` table; unknown keys are an error naming them."""
        unknown = [k for k in table if k not in DEFAULT_RANGES]
        if unknown:
            raise ValueError(f"uncertainty has unknown keys {', '.join(map(repr, unknown))} "
                             f"(allowed: {', '.join(DEFAULT_RANGES)})")
        return UncertaintySet(**{k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in table.items()})


# The rotor speed limit of the rejected alternative, limits as a penalty (docs/methods.md#input-limits):
# 40,000 times the thrust of the 500 rad/s limit, never reached by a run that does not diverge.
UNSATURATED_OMEGA_MAX = 1e5


def robust_scenario(base: Optional[_core.Scenario] = None, omega_max: float = 500.0,
                    limits: str = "saturation") -> _core.Scenario:
    """The scenario the draws perturb: ``base`` (the paper scenario) with the rotor model of
    docs/theory.md#actuators (its motor lag, and a mixer that knows only the model's coefficients). With
    ``limits="saturation"`` the input limits enter as its speed limit ``omega_max``; with
    ``limits="penalty"`` (the rejected alternative of methods.md#input-limits) the speed limit is lifted to
    UNSATURATED_OMEGA_MAX and a tuner penalises the peak inputs instead."""
    if limits not in ("saturation", "penalty"):
        raise ValueError(f"limits must be saturation or penalty (got {limits!r})")
    base = _core.Scenario.paper() if base is None else base
    w = omega_max if limits == "saturation" else UNSATURATED_OMEGA_MAX
    return base.replace(actuators=base.actuators.replace(model="rotors", omega_max=w))


@dataclass(frozen=True)
class Draw:
    index: int
    values: Dict[str, float]
    scenario: _core.Scenario


def _uniform(rng: np.random.Generator, r: Range) -> float:
    return float(r[0]) if r[0] == r[1] else float(rng.uniform(r[0], r[1]))


DESIGNS = ("random", "lhs")
_STRATIFIED = 17  # the uniform quantities of one draw: 7 plant factors, 3 winds, 3 + 2 offsets, noise, motor lag


def _strata(n: int, seed: int, stream: int) -> np.ndarray:
    """A Latin hypercube in the unit cube, (n, _STRATIFIED): every column holds exactly one
    point in each of the n equal strata, so n draws cover every range's ends (docs/methods.md#robust-tuning)."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(stream), 1]))
    return np.stack([(rng.permutation(n) + rng.random(n)) / n for _ in range(_STRATIFIED)], axis=1)


def draws(uncertainty: UncertaintySet, n: int, seed: int = 0, base: Optional[_core.Scenario] = None,
          stream: int = 0, design: str = "random") -> List[Draw]:
    """``n`` seeded draws of the plant and wind from ``uncertainty`` around ``base`` (default:
    :func:`robust_scenario`). With ``design="random"`` draw i depends only on (seed, stream, i):
    the same draws for every controller and every call. With ``design="lhs"`` the uniform
    quantities form a Latin hypercube over the n draws (each range cut into n strata, one draw in
    each), which covers the ranges' ends with few draws; signs and noise seeds stay per draw. The
    steady wind's direction per axis keeps the sign drawn."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"n must be an integer >= 0 (got {n!r})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0 (got {seed!r})")
    if design not in DESIGNS:
        raise ValueError(f"design must be one of {', '.join(DESIGNS)} (got {design!r})")
    base = robust_scenario() if base is None else base
    v0 = base.vehicle
    root = np.random.SeedSequence([int(seed), int(stream)])
    grid = _strata(int(n), seed, stream) if design == "lhs" else None
    out = []
    for i, ss in enumerate(root.spawn(int(n))):
        rng = np.random.default_rng(ss)
        u = uncertainty
        cols = iter(range(_STRATIFIED))

        def pick(r: Range) -> float:
            j = next(cols)
            return _uniform(rng, r) if grid is None else float(r[0] + grid[i, j] * (r[1] - r[0]))

        vals = {"mass": pick(u.mass), "Ixx": pick(u.inertia), "Iyy": pick(u.inertia),
                "Izz": pick(u.inertia), "rotor_inertia": pick(u.rotor_inertia),
                "thrust_coeff": pick(u.thrust_coeff), "drag_coeff": pick(u.drag_coeff)}
        wind = [pick(u.wind) * (1.0 if rng.random() < 0.5 else -1.0) for _ in range(3)]
        offset_p = [pick(u.initial_position) * (1.0 if rng.random() < 0.5 else -1.0) for _ in range(3)]
        offset_a = [pick(u.initial_attitude) * (1.0 if rng.random() < 0.5 else -1.0) for _ in range(2)]
        vals.update({"wind_x": wind[0], "wind_y": wind[1], "wind_z": wind[2], "noise": pick(u.noise),
                     "motor_time_constant": pick(u.motor_time_constant),
                     "x0": offset_p[0], "y0": offset_p[1], "z0": offset_p[2], "phi0": offset_a[0], "theta0": offset_a[1]})
        noise_seed = int(ss.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))
        vehicle = v0.replace(mass=v0.mass * vals["mass"], Ixx=v0.Ixx * vals["Ixx"], Iyy=v0.Iyy * vals["Iyy"],
                             Izz=v0.Izz * vals["Izz"], rotor_inertia=v0.rotor_inertia * vals["rotor_inertia"],
                             thrust_coeff=v0.thrust_coeff * vals["thrust_coeff"], drag_coeff=v0.drag_coeff * vals["drag_coeff"])
        x0 = np.array(base.initial_state, dtype=float)
        x0[0:3] += offset_p
        x0[3:5] += offset_a
        sc = base.replace(vehicle=vehicle, initial_state=x0,
                          actuators=base.actuators.replace(motor_time_constant=vals["motor_time_constant"]),
                          disturbance=base.disturbance.replace(steady_position=wind, sigma_position=vals["noise"],
                                                               seed=noise_seed))
        out.append(Draw(i, dict(vals, seed=noise_seed), sc))
    return out


TRAINING_STREAM, HELD_OUT_STREAM, VALIDATION_STREAM = 1, 2, 3


def training(uncertainty: UncertaintySet, n: int = 16, seed: int = 0, base: Optional[_core.Scenario] = None,
             design: str = "random") -> List[_core.Scenario]:
    """What a robust tuner sees: the nominal scenario plus ``n`` draws of the training stream
    (``design`` as in :func:`draws`; ``quadsmc tune --robust`` uses ``"lhs"``)."""
    base = robust_scenario() if base is None else base
    return [base] + [d.scenario for d in draws(uncertainty, n, seed, base, TRAINING_STREAM, design)]


def held_out(uncertainty: UncertaintySet, n: int = 256, seed: int = 0, base: Optional[_core.Scenario] = None) -> List[Draw]:
    """The draws a verdict is judged on: a stream the tuner never sees."""
    return draws(uncertainty, n, seed, base, HELD_OUT_STREAM)


def nominal_models(controllers: Mapping[str, _core.Controller], base: _core.Scenario) -> Dict[str, _core.Controller]:
    """Every controller with its nominal model made explicit: the plant varies, the model does not."""
    return {k: (c if c.model is not None else c.replace(model=base.vehicle)) for k, c in controllers.items()}


# ------------------------------------------------------------------------------------------------
# Running and the metrics the verdict reads
