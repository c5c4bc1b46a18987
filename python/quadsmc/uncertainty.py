"""The uncertainty model of every study (docs/methods.md#uncertainty-set): the keys a draw may set
and how each enters a scenario, Monte Carlo's distributions over them, and the set of ranges whose
seeded, reproducible draws the verdict, the robust tuning and the robust fronts share.

* :data:`PERTURBABLE` names every key (the vehicle's parameters, the motor lag, the acceleration
  disturbance and its axes, the air's wind, the flight loop's sensing and rates, the initial
  offsets); :func:`apply` puts drawn values into a scenario, the one way every study does it;
  :class:`Uniform`, :class:`Normal` and :class:`Choice` are Monte Carlo's distributions over them
  (``quadsmc.montecarlo(perturb=...)``).

* :class:`UncertaintySet` names what the model does not know and its ranges (the plant's mass,
  inertias, rotor inertia, thrust and drag coefficients; the steady wind's magnitude and sign per
  axis; the noise level; the motor time constant; a small initial offset). ``[uncertainty]`` in a
  scenario file states a user's own.
* :func:`robust_scenario` is the scenario the draws perturb: the paper's, with the input limits
  entering as saturation (the rotor model with its speed limits, docs/theory.md#actuators).
* :func:`draws` makes seeded, reproducible draws; the same draws are run for every controller
  (paired), :func:`training` and :func:`held_out` use streams of their own, and
  :func:`nominal_models` keeps every controller on the nominal vehicle. A draw is applied with
  :func:`apply` as Monte Carlo's keys (its factors made absolute).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _core

# ------------------------------------------------------------------------------------------------
# Monte Carlo's distributions, and every key a draw may set


@dataclass(frozen=True)
class Uniform:
    """Nominal × (1 + U(-fraction, +fraction))."""

    fraction: float


@dataclass(frozen=True)
class Normal:
    """Nominal + N(0, sigma) (absolute sigma, in the parameter's unit)."""

    sigma: float


@dataclass(frozen=True)
class Choice:
    """One of the listed values, uniformly."""

    values: Tuple[Any, ...]

    def __init__(self, values: Iterable[Any]):
        object.__setattr__(self, "values", tuple(values))


Distribution = Union[Uniform, Normal, Choice]

# Perturbable parameters: name -> (where it lives, must stay > 0)
PERTURBABLE: Dict[str, Tuple[str, bool]] = {
    "mass": ("vehicle", True), "Ixx": ("vehicle", True), "Iyy": ("vehicle", True), "Izz": ("vehicle", True),
    "arm_length": ("vehicle", True), "thrust_coeff": ("vehicle", True), "drag_coeff": ("vehicle", True),
    "rotor_inertia": ("vehicle", False),
    # each rotor's efficiency (docs/theory.md#rotor-efficiency): the share of its curves' thrust and torque
    "rotor_efficiency_1": ("vehicle", True), "rotor_efficiency_2": ("vehicle", True),
    "rotor_efficiency_3": ("vehicle", True), "rotor_efficiency_4": ("vehicle", True),
    "motor_time_constant": ("actuators", False),
    "steady_wind": ("disturbance", False),      # scales all three steady wind components
    "steady_wind_x": ("disturbance", False),    # m/s2: the steady acceleration on one axis (set after steady_wind)
    "steady_wind_y": ("disturbance", False),
    "steady_wind_z": ("disturbance", False),
    "wind_sigma": ("disturbance", False),       # noise standard deviation
    "steady_attitude_x": ("disturbance", False),  # rad/s2: a steady angular acceleration (a torque over the inertia)
    "steady_attitude_y": ("disturbance", False),
    "steady_attitude_z": ("disturbance", False),
    "t_on": ("disturbance", False),             # disturbance onset
    # wind as an air velocity through the plant's air drag (docs/theory.md#air-drag, theory.md#wind)
    "air_drag_linear": ("vehicle", False), "air_drag_quadratic": ("vehicle", False),
    "steady_air": ("wind", False),              # scales the steady air velocity Wind.steady
    "air_x": ("wind", False),                   # m/s: the steady air velocity on one axis (set after steady_air)
    "air_y": ("wind", False),
    "air_z": ("wind", False),
    "turbulence": ("wind", False),              # W20, m/s: the Dryden intensity (0: none)
    "gust_amplitude": ("wind", False),          # scales the gust's amplitude
    "gust_start": ("wind", False),              # s
    # the flight loop (docs/theory.md#flight-loop); a draw is snapped to what the schedule can run: a rate
    # to a whole number of plant steps (the position loop to whole attitude periods), a latency to
    # whole IMU periods, the computation delay to whole plant steps
    "imu_noise": ("stack", False),              # scales both IMU noise densities
    "position_noise": ("stack", False),         # scales the position sensor's position, velocity and attitude noise
    "latency": ("stack", False),                # s, the position sensor's latency
    "computation_delay": ("stack", False),      # s
    "attitude_rate": ("stack", True),           # Hz
    "position_rate": ("stack", True),           # Hz
    # an offset added to the initial state (m, rad; nominal 0, so Normal(sigma) or Choice)
    "initial_x": ("initial", False), "initial_y": ("initial", False), "initial_z": ("initial", False),
    "initial_phi": ("initial", False), "initial_theta": ("initial", False),
}
_INITIAL_INDEX = {"initial_x": 0, "initial_y": 1, "initial_z": 2, "initial_phi": 3, "initial_theta": 4}
NONNEGATIVE = {"rotor_inertia", "motor_time_constant", "wind_sigma", "t_on", "air_drag_linear", "air_drag_quadratic",
               "turbulence", "gust_start", "imu_noise", "position_noise", "latency", "computation_delay"}
_W20 = {"none": 0.0, "light": 15 * 0.514444, "moderate": 30 * 0.514444, "severe": 45 * 0.514444}  # m/s (theory.md#wind)


def _turbulence_w20(wind) -> float:
    t = wind.turbulence
    return _W20[t] if isinstance(t, str) else float(t)


def check_distribution(name: str, dist: Distribution, nominal: float) -> None:
    """A ValueError naming the key when ``dist`` could draw a value the key does not allow."""
    positive = PERTURBABLE[name][1]
    if isinstance(dist, Uniform):
        f = dist.fraction
        if not (isinstance(f, (int, float)) and math.isfinite(f) and f >= 0):
            raise ValueError(f"perturb['{name}']: Uniform fraction must be finite and >= 0 (got {f!r})")
        if (positive or name in NONNEGATIVE) and f >= 1 and nominal > 0:
            raise ValueError(f"perturb['{name}']: Uniform({f}) can make {name} <= 0; the fraction must be < 1")
    elif isinstance(dist, Normal):
        if not (isinstance(dist.sigma, (int, float)) and math.isfinite(dist.sigma) and dist.sigma >= 0):
            raise ValueError(f"perturb['{name}']: Normal sigma must be finite and >= 0 (got {dist.sigma!r})")
        if (positive or name in NONNEGATIVE) and dist.sigma > 0:
            raise ValueError(f"perturb['{name}']: a Normal can make {name} negative; use Uniform(fraction < 1) or Choice")
    elif isinstance(dist, Choice):
        if not dist.values:
            raise ValueError(f"perturb['{name}']: Choice needs at least one value")
        for v in dist.values:
            if not (isinstance(v, (int, float)) and math.isfinite(v)) or (positive and v <= 0) or (name in NONNEGATIVE and v < 0):
                raise ValueError(f"perturb['{name}']: Choice value {v!r} is not allowed for {name}")
    else:
        raise ValueError(f"perturb['{name}'] must be Uniform(fraction), Normal(sigma) or Choice([...]) (got {dist!r})")


def nominal_value(scenario: _core.Scenario, name: str) -> float:
    """The value of key ``name`` in ``scenario``, which Uniform and Normal draws are taken about."""
    if name in _INITIAL_INDEX:
        return 0.0
    if name.startswith("steady_wind_"):
        return float(scenario.disturbance.steady_position["xyz".index(name[-1])])
    if name.startswith("rotor_efficiency_"):
        return float(scenario.vehicle.rotor_efficiency[int(name[-1]) - 1])
    if name.startswith("steady_attitude_"):
        return float(scenario.disturbance.steady_attitude["xyz".index(name[-1])])
    if name in ("air_x", "air_y", "air_z"):
        return float(np.broadcast_to(scenario.wind.steady, 3)["xyz".index(name[-1])])
    if name in ("steady_wind", "steady_air", "gust_amplitude", "imu_noise", "position_noise"):
        return 1.0
    if name == "latency":
        return scenario.stack.position_sensor.latency
    if name in ("computation_delay", "attitude_rate", "position_rate"):
        return getattr(scenario.stack, name)
    if name == "turbulence":
        return _turbulence_w20(scenario.wind)
    if name == "gust_start":
        return scenario.wind.gust_start
    if name == "wind_sigma":
        return scenario.disturbance.sigma_position
    if name == "t_on":
        return scenario.disturbance.t_on
    if name == "motor_time_constant":
        return scenario.actuators.motor_time_constant
    return getattr(scenario.vehicle, name)


def sample(rng: np.random.Generator, dist: Distribution, nominal: float) -> float:
    """One draw of ``dist`` about ``nominal``."""
    if isinstance(dist, Uniform):
        return float(nominal * (1.0 + rng.uniform(-dist.fraction, dist.fraction)))
    if isinstance(dist, Normal):
        return float(nominal + rng.normal(0.0, dist.sigma))
    return float(dist.values[int(rng.integers(len(dist.values)))])


def apply(scenario: _core.Scenario, values: Mapping[str, float], seed: int, wind_seed: int = 0) -> _core.Scenario:
    """``scenario`` with drawn ``values`` (keys of :data:`PERTURBABLE`) in place: the vehicle's
    parameters and the motor lag as given, ``steady_wind`` / ``steady_air`` / ``gust_amplitude`` /
    ``imu_noise`` / ``position_noise`` as factors, the rest as absolute values, the flight-loop keys
    snapped to the schedule; ``seed`` becomes the disturbance's noise seed (and a sensed stack's),
    ``wind_seed`` the turbulence seed when there is turbulence."""
    vehicle = {k: v for k, v in values.items() if PERTURBABLE[k][0] == "vehicle"}
    # a drawn thrust or drag coefficient scales the whole identified curve k1 w + b w^2 (a rotor's
    # efficiency, docs/theory.md#rotor-curves): the linear term moves by the same factor
    nominal = scenario.vehicle
    efficiency = [k for k in vehicle if k.startswith("rotor_efficiency_")]
    if efficiency:  # one array on the vehicle
        eta = np.array(nominal.rotor_efficiency, dtype=float)
        for k in efficiency:
            eta[int(k[-1]) - 1] = vehicle.pop(k)
        vehicle["rotor_efficiency"] = eta
    for quadratic, linear in (("thrust_coeff", "thrust_coeff_linear"), ("drag_coeff", "drag_coeff_linear")):
        if quadratic in vehicle and getattr(nominal, linear) != 0:
            vehicle[linear] = getattr(nominal, linear) * vehicle[quadratic] / getattr(nominal, quadratic)
    sc = scenario.replace(vehicle=scenario.vehicle.replace(**vehicle)) if vehicle else scenario
    if "motor_time_constant" in values:
        sc = sc.replace(actuators=sc.actuators.replace(motor_time_constant=values["motor_time_constant"]))
    dist = sc.disturbance.replace(seed=seed)
    if "steady_wind" in values:
        dist = dist.replace(steady_position=scenario.disturbance.steady_position * values["steady_wind"])
    if any(f"steady_wind_{a}" in values for a in "xyz"):
        steady = [float(values.get(f"steady_wind_{a}", dist.steady_position[j])) for j, a in enumerate("xyz")]
        dist = dist.replace(steady_position=steady)
    if any(f"steady_attitude_{a}" in values for a in "xyz"):
        steady = [float(values.get(f"steady_attitude_{a}", dist.steady_attitude[j])) for j, a in enumerate("xyz")]
        dist = dist.replace(steady_attitude=steady)
    if "wind_sigma" in values:
        dist = dist.replace(sigma_position=values["wind_sigma"])
    if "t_on" in values:
        dist = dist.replace(t_on=values["t_on"])
    sc = sc.replace(disturbance=dist)
    if any(k in values for k in _INITIAL_INDEX):
        x0 = np.array(scenario.initial_state, dtype=float)
        for k, j in _INITIAL_INDEX.items():
            if k in values:
                x0[j] += values[k]
        sc = sc.replace(initial_state=x0)
    wind = scenario.wind
    changes = {}
    if "steady_air" in values:
        changes["steady"] = np.asarray(wind.steady) * values["steady_air"]
    if any(f"air_{a}" in values for a in "xyz"):
        air = np.array(np.broadcast_to(changes.get("steady", wind.steady), 3), dtype=float)
        changes["steady"] = [float(values.get(f"air_{a}", air[j])) for j, a in enumerate("xyz")]
    if "turbulence" in values:
        changes["turbulence"] = values["turbulence"]
    if "gust_amplitude" in values:
        changes["gust_amplitude"] = np.asarray(wind.gust_amplitude) * values["gust_amplitude"]
    if "gust_start" in values:
        changes["gust_start"] = values["gust_start"]
    if wind.turbulence != "none" or "turbulence" in values:
        changes["seed"] = wind_seed  # every run its own turbulence, the same for every controller
    sc = sc.replace(wind=wind.replace(**changes)) if changes else sc
    return _apply_stack(sc, values, seed)


def _apply_stack(sc: _core.Scenario, values: Mapping[str, float], seed: int) -> _core.Scenario:
    """The flight-loop keys of PERTURBABLE, snapped to the schedule (docs/theory.md#loop-rates), and each
    run's own sensor noise (its noise seed) on a sensed stack."""
    stack = sc.stack
    if not stack.estimated and not any(PERTURBABLE[k][0] == "stack" for k in values):
        return sc
    changes: Dict[str, Any] = {}
    if stack.estimated:
        changes["seed"] = seed
    if "imu_noise" in values:
        f = values["imu_noise"]
        changes["imu"] = stack.imu.replace(gyro_noise_density=stack.imu.gyro_noise_density * f,
                                           accel_noise_density=stack.imu.accel_noise_density * f)
    ps = stack.position_sensor
    if "position_noise" in values:
        f = values["position_noise"]
        ps = ps.replace(position_noise=ps.position_noise * f, velocity_noise=ps.velocity_noise * f,
                        attitude_noise=ps.attitude_noise * f)
    if "latency" in values and stack.imu.rate > 0:
        period = 1.0 / stack.imu.rate
        ps = ps.replace(latency=round(values["latency"] / period) * period)
    if ps != stack.position_sensor:
        changes["position_sensor"] = ps
    if "computation_delay" in values:
        changes["computation_delay"] = round(values["computation_delay"] / sc.dt) * sc.dt
    # loop rates: the attitude period to whole plant steps, the position period to whole attitude
    # periods (re-snapped when only the attitude rate was drawn)
    att_rate = values.get("attitude_rate", stack.attitude_rate)
    pos_rate = values.get("position_rate", stack.position_rate)
    if ("attitude_rate" in values or "position_rate" in values) and (att_rate > 0 or pos_rate > 0):
        imu = stack.imu.rate if stack.estimated else 0.0
        if att_rate > 0 and imu > 0:  # a sensed loop's rate divides or multiplies the IMU's
            att_rate = imu / max(1, round(imu / att_rate)) if att_rate <= imu else imu * round(att_rate / imu)
        att_steps = max(1, round(1.0 / (att_rate * sc.dt))) if att_rate > 0 else sc.control_every
        if att_rate > 0:
            changes["attitude_rate"] = 1.0 / (att_steps * sc.dt)
        if pos_rate > 0:
            changes["position_rate"] = 1.0 / (att_steps * max(1, round(1.0 / (pos_rate * sc.dt * att_steps))) * sc.dt)
    return sc.replace(stack=stack.replace(**changes))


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
    # the flight loop's sensing and rates (docs/methods.md#flight-loop-uncertainty): factors on the
    # scenario's stack, drawn only when a range leaves 1 (a sensed stack needed)
    "imu_noise": (1.0, 1.0),            # factor on both IMU noise densities
    "position_noise": (1.0, 1.0),       # factor on the position sensor's noise
    "latency": (1.0, 1.0),              # factor on the position sensor's latency
    "attitude_rate": (1.0, 1.0),        # factor on the attitude loop's rate (the position loop's too)
    # the adaptive-control benchmark's set (docs/methods.md#benchmark-uncertainty): drawn only when a
    # range leaves 0
    "payload": (0.0, 0.0),              # fraction of the nominal mass added at the centre of mass
    "rotor_efficiency": (1.0, 1.0),     # factor on each rotor's thrust and torque, drawn per rotor
    "torque": (0.0, 0.0),               # N m: |steady torque| per body axis from the wind's onset, sign drawn
    "air_speed": (0.0, 0.0),            # m/s: mean horizontal wind through the air drag, direction drawn
    "turbulence": (0.0, 0.0),           # m/s: Dryden intensity W20 (docs/theory.md#wind)
}
FACTORS = ("mass", "inertia", "rotor_inertia", "thrust_coeff", "drag_coeff")
BENCHMARK_TORQUE_SHARE = 0.1  # the benchmark set's largest steady torque, per axis, over one rotor's hover moment
SENSING = ("imu_noise", "position_noise", "latency", "attitude_rate")
BENCHMARK = ("payload", "rotor_efficiency", "torque", "air_speed", "turbulence")
# The hard corner of a set (docs/methods.md#tail-training): the end of each range that makes a
# vehicle hardest to fly -- heavy on weak, slow rotors, in strong wind, poorly sensed and slowly controlled.
HARD_END = {"mass": "high", "thrust_coeff": "low", "motor_time_constant": "high", "wind": "high", "noise": "high",
            "imu_noise": "high", "position_noise": "high", "latency": "high", "attitude_rate": "low",
            "payload": "high", "rotor_efficiency": "low", "torque": "high", "air_speed": "high", "turbulence": "high"}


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
    imu_noise: Range = DEFAULT_RANGES["imu_noise"]
    position_noise: Range = DEFAULT_RANGES["position_noise"]
    latency: Range = DEFAULT_RANGES["latency"]
    attitude_rate: Range = DEFAULT_RANGES["attitude_rate"]
    payload: Range = DEFAULT_RANGES["payload"]
    rotor_efficiency: Range = DEFAULT_RANGES["rotor_efficiency"]
    torque: Range = DEFAULT_RANGES["torque"]
    air_speed: Range = DEFAULT_RANGES["air_speed"]
    turbulence: Range = DEFAULT_RANGES["turbulence"]

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise ValueError(f"uncertainty.{f.name} must be a range [low, high] of two numbers (got {value!r})") from None
            object.__setattr__(self, f.name, (lo, hi))
            positive = (f.name in FACTORS and f.name != "rotor_inertia") or f.name in ("attitude_rate", "rotor_efficiency")
            low_ok = lo > 0 if positive else lo >= 0
            rule = "0 < low <= high (a factor on the nominal value)" if positive else "0 <= low <= high"
            if not (math.isfinite(lo) and math.isfinite(hi) and low_ok and lo <= hi):
                raise ValueError(f"uncertainty.{f.name} must be a range [low, high] with {rule} (got [{lo:g}, {hi:g}])")
        if self.initial_attitude[1] >= 1.0:
            raise ValueError(f"uncertainty.initial_attitude must be below 1 rad (got [{self.initial_attitude[0]:g}, "
                             f"{self.initial_attitude[1]:g}])")

    def to_dict(self) -> Dict[str, List[float]]:
        return {f.name: list(getattr(self, f.name)) for f in fields(self)}

    def active(self, names: Iterable[str]) -> List[str]:
        """Those of ``names`` whose range leaves its neutral value (1 for the sensing factors, 0 for the
        benchmark's additions): the quantities a draw sets."""
        return [k for k in names if tuple(getattr(self, k)) != DEFAULT_RANGES[k]]

    def corner(self, share: float = 0.2) -> "UncertaintySet":
        """The set's hard corner (docs/methods.md#tail-training): each range of HARD_END cut to its hardest
        ``share`` (mass and the wind to their top fifth, the thrust coefficient and the loop rate to their
        bottom fifth, ...), the others left whole."""
        if not (isinstance(share, (int, float)) and 0 < share <= 1):
            raise ValueError(f"share must be in (0, 1] (got {share!r})")
        cut = {}
        for k, end in HARD_END.items():
            lo, hi = getattr(self, k)
            cut[k] = (hi - share * (hi - lo), hi) if end == "high" else (lo, lo + share * (hi - lo))
        return UncertaintySet(**{**{f.name: getattr(self, f.name) for f in fields(self)}, **cut})

    def with_benchmark(self, base: _core.Scenario) -> "UncertaintySet":
        """This set widened by the adaptive-control benchmark's draws (docs/methods.md#benchmark-uncertainty):
        a payload up to 50 % of the mass, each rotor's efficiency ×[0.7, 1.3], a steady torque up to
        BENCHMARK_TORQUE_SHARE of the moment one rotor's hover thrust makes about the centre, and, where the
        vehicle has air drag on the rigid-body plant, a 0-3 m/s mean wind with light Dryden gusts (W20 up to
        15 knots); the external force is the set's own ``wind`` (a force per unit mass)."""
        v = base.vehicle
        torque = BENCHMARK_TORQUE_SHARE * v.mass * v.gravity / 4.0 * v.moment_arm
        extra: Dict[str, Range] = {"payload": (0.0, 0.5), "rotor_efficiency": (0.7, 1.3), "torque": (0.0, torque)}
        if base.plant == "rigid_body" and (v.air_drag_linear > 0 or v.air_drag_quadratic > 0 or v.air_drag_axial != 0):
            extra.update(air_speed=(0.0, 3.0), turbulence=(0.0, _W20["light"]))
        return UncertaintySet(**{**{f.name: getattr(self, f.name) for f in fields(self)}, **extra})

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
PAPER_OMEGA_MAX = 500.0  # rad/s, the paper vehicle's rotor speed limit (docs/theory.md#actuators)


def robust_scenario(base: Optional[_core.Scenario] = None, omega_max: Optional[float] = None,
                    limits: str = "saturation") -> _core.Scenario:
    """The scenario the draws perturb: ``base`` (the paper scenario) with the rotor model of
    docs/theory.md#actuators (its motor lag, and a mixer that knows only the model's coefficients). With
    ``limits="saturation"`` the input limits enter as its speed limit ``omega_max`` (default: the
    base's own when it already flies the rotor model, as a Crazyflie does, else 500 rad/s, the paper
    vehicle's); with ``limits="penalty"`` (the rejected alternative of methods.md#input-limits) the speed
    limit is lifted to UNSATURATED_OMEGA_MAX and a tuner penalises the peak inputs instead."""
    if limits not in ("saturation", "penalty"):
        raise ValueError(f"limits must be saturation or penalty (got {limits!r})")
    base = _core.Scenario.paper() if base is None else base
    if omega_max is None:
        omega_max = base.actuators.omega_max if base.actuators.model == "rotors" else PAPER_OMEGA_MAX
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


def _strata(n: int, seed: int, stream: int, columns: int = _STRATIFIED, key: int = 1) -> np.ndarray:
    """A Latin hypercube in the unit cube, (n, columns): every column holds exactly one
    point in each of the n equal strata, so n draws cover every range's ends (docs/methods.md#robust-tuning)."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(stream), key]))
    return np.stack([(rng.permutation(n) + rng.random(n)) / n for _ in range(columns)], axis=1)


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
    extra = _check_extra(uncertainty, base)
    root = np.random.SeedSequence([int(seed), int(stream)])
    grid = _strata(int(n), seed, stream) if design == "lhs" else None
    grid2 = _strata(int(n), seed, stream, _EXTRA, 2) if design == "lhs" and extra else None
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
        # the draw as Monte Carlo's keys (factors made absolute), applied the one way every study applies them
        absolute = {k: getattr(v0, k) * vals[k] for k in ("mass", "Ixx", "Iyy", "Izz", "rotor_inertia",
                                                          "thrust_coeff", "drag_coeff")}
        absolute.update({"motor_time_constant": vals["motor_time_constant"], "wind_sigma": vals["noise"],
                         "steady_wind_x": wind[0], "steady_wind_y": wind[1], "steady_wind_z": wind[2],
                         "initial_x": offset_p[0], "initial_y": offset_p[1], "initial_z": offset_p[2],
                         "initial_phi": offset_a[0], "initial_theta": offset_a[1]})
        wind_seed = base.wind.seed
        if extra:  # from a stream of their own, so that a set without them draws what it always drew
            wind_seed = _extra_draw(uncertainty, extra, base, vals, absolute, seed, stream, i,
                                    None if grid2 is None else grid2[i], noise_seed)
        out.append(Draw(i, dict(vals, seed=noise_seed), apply(base, absolute, noise_seed, wind_seed)))
    return out


_EXTRA = 15  # the uniform quantities of the sensing and benchmark additions, in _extra_draw's order


def _check_extra(u: UncertaintySet, base: _core.Scenario) -> List[str]:
    """The set's active sensing and benchmark ranges, refused where the scenario cannot feel them."""
    extra = u.active(SENSING + BENCHMARK)
    sensing = [k for k in extra if k in SENSING]
    if sensing and base.stack.ideal_loop:
        raise ValueError(f"uncertainty.{sensing[0]} draws the flight loop's sensing or rates, but the scenario runs the "
                         "ideal loop: give it a flight stack ([stack] preset = ..., or --stack)")
    if sensing and "latency" in sensing and base.stack.imu.rate <= 0:
        raise ValueError("uncertainty.latency needs a stack with an IMU rate > 0")
    air = [k for k in extra if k in ("air_speed", "turbulence")]
    v = base.vehicle
    if air and v.air_drag_linear == 0 and v.air_drag_quadratic == 0 and v.air_drag_axial == 0:
        raise ValueError(f"uncertainty.{air[0]} moves the air, which acts through the air drag, but the vehicle has "
                         "none: set vehicle.air_drag_linear or air_drag_quadratic > 0 (docs/theory.md#air-drag)")
    if air and base.plant != "rigid_body":
        raise ValueError(f"uncertainty.{air[0]} needs the rigid-body plant, where the air drag acts (got plant {base.plant!r})")
    return extra


def _extra_draw(u: UncertaintySet, extra: List[str], base: _core.Scenario, vals: Dict[str, float],
                absolute: Dict[str, float], seed: int, stream: int, i: int, strata: Optional[np.ndarray],
                noise_seed: int) -> int:
    """The sensing and benchmark quantities of draw ``i`` (docs/methods.md#flight-loop-uncertainty,
    methods.md#benchmark-uncertainty), written into ``vals`` (as drawn) and ``absolute`` (Monte Carlo's
    keys); every quantity is drawn whether active or not, so a column keeps its stream. Returns the
    draw's turbulence seed."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(stream), 2, int(i)]))
    cols = iter(range(_EXTRA))

    def pick(r: Range) -> float:
        j = next(cols)
        return _uniform(rng, r) if strata is None else float(r[0] + strata[j] * (r[1] - r[0]))

    drawn = {k: pick(getattr(u, k)) for k in SENSING + ("payload",)}
    torque = [pick(u.torque) * (1.0 if rng.random() < 0.5 else -1.0) for _ in range(3)]
    eta = [pick(u.rotor_efficiency) for _ in range(4)]
    air, heading, w20 = pick(u.air_speed), 2.0 * math.pi * pick((0.0, 1.0)), pick(u.turbulence)
    stack, v0 = base.stack, base.vehicle
    for k in extra:
        if k in SENSING:
            vals[k] = drawn[k]
    if "imu_noise" in extra:
        absolute["imu_noise"] = drawn["imu_noise"]
    if "position_noise" in extra:
        absolute["position_noise"] = drawn["position_noise"]
    if "latency" in extra:
        absolute["latency"] = stack.position_sensor.latency * drawn["latency"]
    if "attitude_rate" in extra:
        absolute["attitude_rate"] = stack.attitude_rate * drawn["attitude_rate"]
        absolute["position_rate"] = stack.position_rate * drawn["attitude_rate"]
    if "payload" in extra:  # a point mass at the centre of mass: the inertia stays
        vals["payload"] = drawn["payload"]
        absolute["mass"] = absolute["mass"] + v0.mass * drawn["payload"]
    if "rotor_efficiency" in extra:  # per rotor: the speed limits bind unevenly
        for r, e in enumerate(eta, 1):
            vals[f"rotor_efficiency_{r}"] = e
            absolute[f"rotor_efficiency_{r}"] = e
    if "torque" in extra:  # the drawn vehicle's inertia turns the torque into the disturbance's acceleration
        for a, tq in zip("xyz", torque):
            vals[f"torque_{a}"] = tq
            absolute[f"steady_attitude_{a}"] = tq / absolute[f"I{a}{a}"]
    if "air_speed" in extra:
        vals.update(air_speed=air, air_heading=heading)
        absolute.update(air_x=air * math.cos(heading), air_y=air * math.sin(heading), air_z=0.0)
    if "turbulence" in extra:
        vals["turbulence"] = w20
        absolute["turbulence"] = w20
        return noise_seed  # each draw its own gusts, the same for every controller
    return base.wind.seed


TRAINING_STREAM, HELD_OUT_STREAM, VALIDATION_STREAM, TAIL_STREAM = 1, 2, 3, 4
TAIL_SHARE = 0.2  # the hardest fifth of each range of HARD_END (docs/methods.md#tail-training)


def training(uncertainty: UncertaintySet, n: int = 16, seed: int = 0, base: Optional[_core.Scenario] = None,
             design: str = "random", tail: int = 0) -> List[_core.Scenario]:
    """What a robust tuner sees: the nominal scenario plus ``n`` draws of the training stream
    (``design`` as in :func:`draws`; ``quadsmc tune --robust`` uses ``"lhs"``), plus ``tail`` draws of the
    set's hard corner (:meth:`UncertaintySet.corner`, a stream of its own, the same design): the
    vehicles the held-out verdicts lose, which uniform draws rarely contain (docs/methods.md#tail-training)."""
    if isinstance(tail, bool) or not isinstance(tail, (int, np.integer)) or tail < 0:
        raise ValueError(f"tail must be an integer >= 0 (got {tail!r})")
    base = robust_scenario() if base is None else base
    out = [base] + [d.scenario for d in draws(uncertainty, n, seed, base, TRAINING_STREAM, design)]
    return out + [d.scenario for d in draws(uncertainty.corner(TAIL_SHARE), int(tail), seed, base, TAIL_STREAM, design)]


def held_out(uncertainty: UncertaintySet, n: int = 256, seed: int = 0, base: Optional[_core.Scenario] = None) -> List[Draw]:
    """The draws a verdict is judged on: a stream the tuner never sees."""
    return draws(uncertainty, n, seed, base, HELD_OUT_STREAM)


def nominal_models(controllers: Mapping[str, _core.Controller], base: _core.Scenario) -> Dict[str, _core.Controller]:
    """Every controller with its nominal model made explicit: the plant varies, the model does not."""
    return {k: (c if c.model is not None else c.replace(model=base.vehicle)) for k, c in controllers.items()}


# ------------------------------------------------------------------------------------------------
# Running and the metrics the verdict reads
