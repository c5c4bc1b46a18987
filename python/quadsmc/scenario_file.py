"""Scenario files (TOML): one file holds a whole study — vehicle, plant, actuators, reference,
disturbance, timing, metric tolerances and the controllers with their gains.

``dumps(Scenario.paper(), default controllers)`` is the default file (``quadsmc scenario
--print-default``); ``load(path)`` reads one back. Every key is checked: an unknown key, a wrong
type or an out-of-range value is a ``ScenarioFileError`` (a ``ValueError``) naming the file, the
section and the key, and nothing runs on a half-valid file. Sections left out take the defaults.

``[uncertainty]`` (optional) gives the ranges of ``quadsmc robust``'s draws
(docs/methods.md#uncertainty-set): ``mass = [0.85, 1.15]`` and so on, factors on the vehicle or absolute values.

``[vehicle]`` is the quadrotor the plant simulates. ``[controller_model]`` (optional, the same
keys) is the vehicle the controllers believe they fly, used by their inversion and
cancellations (docs/theory.md#default-vehicle, theory.md#dual-loop): leave it out and they know the vehicle exactly; give it
to study an unknown payload or a wrong inertia. (Since the wind is an acceleration, changing
``[vehicle] mass`` alone changes nothing in the tracking: the controllers rescale with it.)
``[vehicle]`` and ``[actuators]`` may start from a Crazyflie 2.x variant (docs/theory.md#crazyflie):
``crazyflie = "cf2x_L250"`` takes its identified values, and the section's other keys replace some.

``load("crazyflie")`` (and ``--scenario crazyflie`` on the command line) reads the built-in Crazyflie study
(docs/methods.md#crazyflie-study), a file the package ships (:data:`BUILTIN_STUDIES`).
"""

from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

from ._simulate import CONTROLLER_KINDS, PAPER_KINDS  # noqa: E402

LAW_CLASSES = {"gftsmc": _core.GFTSMC, "ntsmc": _core.NTSMC, "smc": _core.SMC, "pid": _core.PID, "stsmc": _core.STSMC,
               "composite": _core.Composite, "mellinger": _core.Mellinger, "se3": _core.SE3,
               "indi": _core.INDI, "l1": _core.L1}
# A composite law's pieces by the names docs/theory.md#composable-laws gives them (law = "composite" with a
# [... .surface] and a [... .reaching] table, each naming its kind).
SURFACES = {"linear": _core.LinearSurface, "integral": _core.IntegralSurface,
            "nonsingular_terminal": _core.TerminalSurface, "fast_terminal": _core.FastTerminalSurface}
REACHING_LAWS = {"exponential": _core.ExponentialReaching, "double_power": _core.PowerReaching,
                 "super_twisting": _core.SuperTwisting}
FORMAT = "quadsmc-scenario/1"

# [simulation] holds the Scenario's own scalars; the other sections are its parts.
SIMULATION_KEYS = ("plant", "dt", "duration", "control_every", "initial_state")
PART_SECTIONS = {
    "vehicle": _core.QuadParams,
    "actuators": _core.Actuators,
    "reference": _core.Reference,
    "disturbance": _core.Disturbance,
    "wind": _core.Wind,
    "metrics": _core.MetricSettings,
    "bounds": _core.DivergenceBounds,
}
# [vehicle] and [actuators] may start from a published vehicle: crazyflie = "cf2x_L250" (docs/theory.md#crazyflie)
VARIANT_SECTIONS = ("vehicle", "actuators")
# [stack]: the flight loop (docs/theory.md#flight-loop): `preset` and the FlightStack's scalars, with its
# parts as the sub-tables [stack.imu], [stack.position_sensor] and [stack.estimator]
STACK_KEYS = ("preset", "position_rate", "attitude_rate", "computation_delay", "seed")
STACK_PARTS = {"imu": _core.Imu, "position_sensor": _core.PositionSensor, "estimator": _core.Estimator}
CONTROLLER_OPTION_KEYS = ("thrust_floor", "max_tilt", "max_thrust", "command_filter", "filter_natural_freq",
                          "filter_damping", "pid_feedforward", "position_observer_bandwidth", "attitude_observer_bandwidth")


# Studies shipped with the package, by name: `--scenario crazyflie` on every command that takes a file
_SCENARIOS = Path(__file__).resolve().parent / "scenarios"
BUILTIN_STUDIES = {name: _SCENARIOS / f"{name}.toml" for name in ("crazyflie", "crazyflie_flight", "paper_flight")}


class ScenarioFileError(ValueError):
    """A scenario file that cannot be used; the message names the file and the key."""


@dataclass
class Study:
    """What a scenario file describes: the scenario and the controllers to run on it."""

    scenario: _core.Scenario
    controllers: Dict[str, _core.Controller] = field(default_factory=dict)
    source: str = "<default>"
    # [uncertainty]: what the controllers' model does not know, for `quadsmc robust`
    # (a quadsmc.uncertainty.UncertaintySet; None: the section was left out)
    uncertainty: Any = None
    # [formation]: the keyword arguments of quadsmc.formation for `quadsmc formation` (None: left out)
    formation: Any = None
    # [controllers] preset: the tuned set the controllers start from (docs/methods.md#robust-tuning)
    preset: str = _core.DEFAULT_PRESET

    @staticmethod
    def paper(preset: str = _core.DEFAULT_PRESET) -> "Study":
        return Study(_core.Scenario.paper(), {k: _core.default_controller(k, preset) for k in PAPER_KINDS}, preset=preset)

    @staticmethod
    def builtin(name: str, preset: Optional[str] = None) -> "Study":
        """A study the package ships by name (:data:`BUILTIN_STUDIES`): ``"crazyflie"`` is the Crazyflie 2.x
        study of docs/methods.md#crazyflie-study, with its task, its uncertainty set and its tuned presets;
        ``"crazyflie_flight"`` and ``"paper_flight"`` are the Crazyflie and the paper vehicle in their flight
        loops, their sets widened by the sensing and the loop rates (docs/methods.md#flight-loop-study)."""
        if name not in BUILTIN_STUDIES:
            raise ScenarioFileError(f"no built-in study {name!r} (built in: {', '.join(BUILTIN_STUDIES)})")
        return load(BUILTIN_STUDIES[name], preset)


# ------------------------------------------------------------------------------------------------
# Writing


def _toml_value(v: Any) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        if math.isnan(f):
            return "nan"
        return repr(f)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _compact(v: Any) -> Any:
    """A per-axis triple of equal entries is written as one scalar."""
    if isinstance(v, np.ndarray) and v.ndim == 1 and v.size == 3 and np.all(v == v[0]):
        return float(v[0])
    return v


def _table(name: str, values: Mapping[str, Any], comment: str = "") -> List[str]:
    lines = [f"[{name}]" + (f"  # {comment}" if comment else "")]
    for key, value in values.items():
        lines.append(f"{key} = {_toml_value(value)}")
    return lines + [""]


def dumps(study: Study) -> str:
    """The study as a TOML scenario file that ``loads`` reads back to an equal study."""
    sc = study.scenario
    out = [f'# quadsmc scenario file. Units: SI (m, s, kg, N, rad). See docs/theory.md#plant, theory.md#disturbances, theory.md#dual-loop and methods.md#metrics.',
           f'format = "{FORMAT}"', ""]
    out += _table("simulation", {k: getattr(sc, k) for k in SIMULATION_KEYS}, "plant: paper | rigid_body")
    comments = {"actuators": "model: ideal | rotors; mixer: clip | prioritized", "reference": "kind: spiral | hover | circle | lemniscate | sampled",
                "disturbance": "wind: steady part + held Gaussian noise over [t_on, t_off)",
                "wind": "air velocity (steady, Dryden turbulence, 1 - cos gust); acts through vehicle.air_drag_*",
                "metrics": "settling tolerances and metric windows", "bounds": "a run beyond these stops as diverged"}
    for name in PART_SECTIONS:
        values = getattr(sc, name).to_dict()
        if name == "reference" and values["kind"] != "sampled":
            values = {k: v for k, v in values.items() if k not in ("times", "positions", "yaw_samples")}
        elif name == "reference":
            values["positions"] = np.asarray(values["positions"]).tolist()
        out += _table(name, {k: _compact(v) for k, v in values.items()}, comments.get(name, ""))
    if sc.stack != _core.FlightStack():  # the ideal loop is the default: its file has no [stack]
        st = sc.stack.to_dict()
        out += _table("stack", {k: st[k] for k in STACK_KEYS[1:]},
                      "the flight loop (docs/theory.md#flight-loop); preset: " + " | ".join(_core.FlightStack.presets()))
        for part in STACK_PARTS:
            out += _table(f"stack.{part}", st[part].to_dict())
    models = {repr(c.model) for c in study.controllers.values()}
    model = next(iter(study.controllers.values())).model if study.controllers else None
    if len(models) > 1:
        raise ValueError("a scenario file holds one [controller_model] for every controller; these differ")
    if model is not None:
        out += _table("controller_model", model.to_dict(), "the vehicle the controllers assume (default: [vehicle])")
    out += _table("controllers", {"kinds": list(study.controllers), "preset": study.preset},
                  "which controllers run, in this order; preset: " + " | ".join(_core.PRESETS) + ", the tuned set they start from")
    for kind, ctl in study.controllers.items():
        opts = {k: getattr(ctl, k) for k in CONTROLLER_OPTION_KEYS}
        out += _table(f"controllers.{kind}", opts, "dual-loop options (docs/theory.md#dual-loop)")
        for loop in ("position", "attitude"):
            law = getattr(ctl, loop)
            law_kind = next(k for k, cls in LAW_CLASSES.items() if isinstance(law, cls))
            if law_kind == "composite":
                surface, reaching = law.pieces
                out += _table(f"controllers.{kind}.{loop}", {"law": law_kind}, "a surface with a reaching law (docs/theory.md#composable-laws)")
                out += _table(f"controllers.{kind}.{loop}.surface",
                              {"kind": surface, **{k: _compact(v) for k, v in law.surface.to_dict().items()}},
                              "kind: " + " | ".join(SURFACES))
                out += _table(f"controllers.{kind}.{loop}.reaching",
                              {"kind": reaching, **{k: _compact(v) for k, v in law.reaching.to_dict().items()}},
                              "kind: " + " | ".join(REACHING_LAWS))
                continue
            values = {"law": law_kind, **{k: _compact(v) for k, v in law.to_dict().items()}}
            out += _table(f"controllers.{kind}.{loop}", values, "scalar or [x, y, z] / [roll, pitch, yaw] per gain")
    if study.uncertainty is not None:
        out += _table("uncertainty", study.uncertainty.to_dict(),
                      "ranges [low, high] drawn by `quadsmc robust` (docs/methods.md#uncertainty-set); factors on the vehicle")
    return "\n".join(out)


# ------------------------------------------------------------------------------------------------
# Reading


_TEXT: Dict[str, str] = {}  # source -> text, for line numbers in messages while loading


def _line_of(source: str, where: str, key: str) -> Optional[int]:
    """The line of `key = ...` inside table [where] (or at the top for where == ""), if found."""
    text = _TEXT.get(source)
    if text is None:
        return None
    table = ""
    for n, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if stripped.startswith("[") and "]" in stripped:
            table = stripped.strip("[]").strip()
            continue
        if table == where and (stripped.startswith(key + " ") or stripped.startswith(key + "=")):
            return n
    return None


# the Python class names a validation message starts with; a file's reader knows sections instead
_CLASS_PREFIX = re.compile(r"\b(QuadParams|Actuators|Reference|Disturbance|MetricSettings|DivergenceBounds|GFTSMC|NTSMC|"
                           r"SMC|PID|Controller|Scenario|Imu|PositionSensor|Estimator|FlightStack)\.")


def _section_line(source: str, name: str) -> Optional[int]:
    text = _TEXT.get(source, "")
    for n, line in enumerate(text.splitlines(), 1):
        if line.strip().startswith("[") and line.strip().strip("[]").strip().endswith(name):
            return n
    return None


def _fail(source: str, where: str, msg: str, key: Optional[str] = None, section: bool = False) -> ScenarioFileError:
    msg = _CLASS_PREFIX.sub("", msg)
    line = (_section_line(source, key) if section else _line_of(source, where, key)) if key else None
    at = f" (line {line})" if line else ""
    return ScenarioFileError(f"{source}: [{where}] {msg}{at}" if where else f"{source}: {msg}{at}")


def _check_keys(source: str, where: str, table: Any, allowed: Sequence[str]) -> Dict[str, Any]:
    if not isinstance(table, dict):
        raise _fail(source, where, f"must be a table, got {type(table).__name__}")
    unknown = [k for k in table if k not in allowed]
    if unknown:
        if isinstance(table[unknown[0]], dict):  # a misspelt [section] or [a.b] sub-table
            raise _fail(source, where, f"unknown section [{(where + '.') if where else ''}{unknown[0]}] "
                        f"(allowed: {', '.join(allowed)})", unknown[0], section=True)
        raise _fail(source, where, f"unknown key '{unknown[0]}' (allowed: {', '.join(allowed)})", unknown[0])
    return table


def _key_named_in(msg: str, keys) -> Optional[str]:
    """The key a validation message is about ('QuadParams.mass must ...' -> 'mass')."""
    for k in sorted(keys, key=len, reverse=True):
        if f".{k} " in msg or f".{k}[" in msg or msg.startswith(f"{k} "):
            return k
    return None


def _build(source: str, where: str, cls, table: Dict[str, Any]):
    try:
        return cls(**table)
    except ValueError as e:
        raise _fail(source, where, str(e), _key_named_in(str(e), table)) from None


def _composite(source: str, where: str, law_table: Dict[str, Any]):
    """A composite law from its [.surface] and [.reaching] tables, each with its kind."""
    _check_keys(source, where, law_table, ["surface", "reaching"])
    pieces = {}
    for part, classes in (("surface", SURFACES), ("reaching", REACHING_LAWS)):
        if part not in law_table:
            raise _fail(source, where, f"a composite law needs a [{where}.{part}] table with kind = "
                        f"{' | '.join(repr(k) for k in classes)}")
        t = dict(law_table[part])
        kind = t.pop("kind", None)
        if kind not in classes:
            raise _fail(source, f"{where}.{part}", f"kind must be one of {', '.join(classes)} (got {kind!r})")
        _check_keys(source, f"{where}.{part}", t, list(classes[kind]().to_dict()))
        pieces[part] = _build(source, f"{where}.{part}", classes[kind], t)
    return _build(source, where, _core.Composite, pieces)


def loads(text: str, source: str = "<string>", preset: Optional[str] = None) -> Study:
    """Parses and validates a scenario file's text; see the module docstring. ``preset`` ("robust"
    or "nominal") replaces the file's ``[controllers] preset``, the tuned set its controllers start
    from."""
    if not text.strip():
        raise _fail(source, "", "the file is empty (start from `quadsmc scenario --print-default`)")
    _TEXT[source] = text
    try:
        return _loads(text, source, preset)
    finally:
        _TEXT.pop(source, None)


def _loads(text: str, source: str, preset_override: Optional[str] = None) -> Study:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise _fail(source, "", f"not valid TOML: {e}") from None
    except UnicodeError as e:  # pragma: no cover - tomllib takes str
        raise _fail(source, "", f"not text: {e}") from None

    if not doc:
        raise _fail(source, "", "the file is empty: it sets nothing (start from `quadsmc scenario --print-default`)")
    top = ["format", "simulation", "controllers", "controller_model", "uncertainty", "formation", "stack", *PART_SECTIONS]
    _check_keys(source, "", doc, top)
    fmt = doc.get("format", FORMAT)
    if fmt != FORMAT:
        raise _fail(source, "", f"format must be '{FORMAT}' (got {fmt!r})")

    parts: Dict[str, Any] = {}
    for name, cls in PART_SECTIONS.items():
        if name in doc:
            base = cls()
            table = dict(_check_keys(source, name, doc[name], [*base.to_dict(),
                                                              *(["crazyflie"] if name in VARIANT_SECTIONS else [])]))
            if "crazyflie" in table:  # crazyflie = "<variant>": that vehicle's values, the other keys on top
                variant = table.pop("crazyflie")
                try:
                    base = cls.crazyflie(variant if isinstance(variant, str) else repr(variant))
                except ValueError as e:
                    raise _fail(source, name, f"crazyflie: {e}", "crazyflie") from None
                table = {**base.to_dict(), **table}
            parts[name] = _build(source, name, cls, table)
    if "stack" in doc:
        parts["stack"] = _stack(source, doc["stack"])
    sim = _check_keys(source, "simulation", doc.get("simulation", {}), SIMULATION_KEYS)
    try:
        scenario = _core.Scenario(**parts, **sim)
    except ValueError as e:
        m = re.match(r"stack\.(?:(imu|position_sensor|estimator)\.)?(\w+) ", str(e))
        if m:  # a stack that does not fit the run (its rates and dt, its latency and the duration)
            where = "stack" + (f".{m.group(1)}" if m.group(1) else "")
            raise _fail(source, where, str(e)[len(where) + 1:], m.group(2)) from None
        if str(e).startswith("stack."):
            raise _fail(source, "stack", str(e)) from None
        raise _fail(source, "simulation", str(e), _key_named_in(str(e), sim)) from None

    model = None
    if "controller_model" in doc:
        defaults = scenario.vehicle.to_dict()  # unset keys: the vehicle's own values
        table = dict(_check_keys(source, "controller_model", doc["controller_model"], list(defaults)))
        model = _build(source, "controller_model", _core.QuadParams, {**defaults, **table})
    controllers: Dict[str, _core.Controller] = {}
    ctl_doc = doc.get("controllers", {})
    _check_keys(source, "controllers", ctl_doc, ["kinds", "preset", *CONTROLLER_KINDS])
    preset = preset_override or ctl_doc.get("preset", _core.DEFAULT_PRESET)
    if preset not in _core.PRESETS:
        raise _fail(source, "controllers", f"preset must be one of {', '.join(_core.PRESETS)} (got {preset!r})", "preset")
    kinds = ctl_doc.get("kinds", list(PAPER_KINDS))
    if not isinstance(kinds, list) or not kinds or not all(isinstance(k, str) for k in kinds):
        raise _fail(source, "controllers", f"kinds must be a non-empty list of {', '.join(CONTROLLER_KINDS)} (got {kinds!r})",
                    "kinds")
    unknown = [k for k in kinds if k not in CONTROLLER_KINDS]
    if unknown:
        raise _fail(source, "controllers", f"kinds: unknown controller {unknown[0]!r} (known: {', '.join(CONTROLLER_KINDS)})",
                    "kinds")
    if len(set(kinds)) != len(kinds):
        raise _fail(source, "controllers", f"kinds lists a controller twice: {kinds!r}")
    for kind in kinds:
        where = f"controllers.{kind}"
        table = dict(_check_keys(source, where, ctl_doc.get(kind, {}), [*CONTROLLER_OPTION_KEYS, "position", "attitude"]))
        base = _core.default_controller(kind, preset)
        for loop in ("position", "attitude"):
            if loop in table:
                law_table = dict(table.pop(loop))
                law_kind = law_table.pop("law", kind)
                if law_kind not in LAW_CLASSES:
                    raise _fail(source, f"{where}.{loop}", f"law must be one of {', '.join(LAW_CLASSES)} (got {law_kind!r})")
                cls = LAW_CLASSES[law_kind]
                if law_kind == "composite":
                    table[loop] = _composite(source, f"{where}.{loop}", law_table)
                    continue
                start = getattr(base, loop)
                start_dict = start.to_dict() if isinstance(start, cls) else cls().to_dict()
                _check_keys(source, f"{where}.{loop}", law_table, list(start_dict))
                table[loop] = _build(source, f"{where}.{loop}", cls, {**start_dict, **law_table})
        if model is not None:
            table["model"] = model
        try:
            controllers[kind] = base.replace(**table)
        except ValueError as e:
            raise _fail(source, where, str(e), _key_named_in(str(e), table)) from None
    uncertainty = None
    if "uncertainty" in doc:
        from .uncertainty import DEFAULT_RANGES, UncertaintySet

        table = _check_keys(source, "uncertainty", doc["uncertainty"], list(DEFAULT_RANGES))
        try:
            uncertainty = UncertaintySet.from_mapping(table)
        except ValueError as e:
            raise _fail(source, "uncertainty", str(e).replace("uncertainty.", ""), _key_named_in(str(e), table)) from None
    formation = None
    if "formation" in doc:
        formation = _formation_table(source, doc["formation"], scenario)
    return Study(scenario, controllers, source, uncertainty, formation, preset)


# [formation]: key -> (type check, what it must be); the values' ranges are checked by the run
FORMATION_KEYS: Dict[str, Tuple[Any, str]] = {
    "shape": (str, "one of line, v, grid, circle"), "n": (int, "an integer >= 1"), "spacing": (float, "a number (m)"),
    "columns": (int, "an integer >= 1"), "slots": (list, "a list of [x, y, z] offsets (m)"),
    "initial_positions": (list, "a list of [x, y, z] positions (m)"), "strategy": (str, "consensus or leader_follower"),
    "graph": ((str, list), "a graph name (chain, ring, star, complete, nearest) or adjacency lists"),
    "leader": (list, "a list of leader indices (-1: tracks the reference)"), "coupling": (float, "a number (1/s2)"),
    "coupling_damping": (float, "a number (s)"), "delay_samples": (int, "an integer >= 0"),
    "drop_probability": (float, "a number in [0, 1)"), "safety_filter": (bool, "true or false"),
    "d_min": (float, "a number (m)"), "margin": (float, "a number (m)"), "cbf_rate": (float, "a number (1/s)"), "accel_limit": (float, "a number (m/s2)"),
    "sensing_radius": (float, "a number (m)"), "sidestep_gain": (float, "a number (1/s)"),
    "tolerance": (float, "a number (m)"), "metrics_from": (float, "a number (s)"), "seed": (int, "an integer >= 0"),
}


def _stack(source: str, table: Any) -> Any:
    """[stack]: a preset (default: the ideal loop) with its scalars and parts replaced key by key."""
    table = dict(_check_keys(source, "stack", table, [*STACK_KEYS, *STACK_PARTS]))
    name = table.pop("preset", "ideal")
    if not isinstance(name, str) or name not in _core.FlightStack.presets():
        raise _fail(source, "stack", f"preset must be one of {', '.join(_core.FlightStack.presets())} (got {name!r})", "preset")
    stack = _core.FlightStack.preset(name)
    changes: Dict[str, Any] = {}
    for part, cls in STACK_PARTS.items():
        if part in table:
            where = f"stack.{part}"
            sub = dict(_check_keys(source, where, table.pop(part), list(cls().to_dict())))
            try:
                changes[part] = getattr(stack, part).replace(**sub)
            except ValueError as e:
                raise _fail(source, where, str(e), _key_named_in(str(e), sub)) from None
    try:
        return stack.replace(**table, **changes)
    except ValueError as e:
        raise _fail(source, "stack", str(e), _key_named_in(str(e), table)) from None


def _formation_table(source: str, table: Any, scenario: _core.Scenario) -> Dict[str, Any]:
    table = dict(_check_keys(source, "formation", table, list(FORMATION_KEYS)))
    for key, value in table.items():
        kind, rule = FORMATION_KEYS[key]
        ok = (isinstance(value, (int, float)) and not isinstance(value, bool)) if kind is float else \
            (isinstance(value, int) and not isinstance(value, bool)) if kind is int else isinstance(value, kind)
        if not ok:
            raise _fail(source, "formation", f"{key} must be {rule} (got {value!r})", key)
    if "slots" in table and "shape" in table:
        raise _fail(source, "formation", "give either shape (with n, spacing) or slots, not both", "slots")
    # the ranges, as `quadsmc formation` checks them, so that a file that loads also flies
    from . import swarm

    try:
        swarm.check(scenario, **swarm.file_arguments(table))
    except ValueError as e:
        key = _key_named_in(str(e).replace("formation.", "."), table) or next(
            (k for k in sorted(table, key=len, reverse=True) if str(e).startswith(k)), None)
        raise _fail(source, "formation", str(e).replace("formation.", ""), key) from None
    return table


def load(path: Union[str, Path], preset: Optional[str] = None) -> Study:
    """Reads a scenario file; errors name the file (``preset`` as in :func:`loads`). A name of
    :data:`BUILTIN_STUDIES` that is not a file here is that built-in study."""
    p = Path(path)
    if isinstance(path, str) and path in BUILTIN_STUDIES and not p.exists():
        p = BUILTIN_STUDIES[path]
    try:
        data = p.read_bytes()
    except OSError as e:
        raise ScenarioFileError(f"{p}: cannot read: {e.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioFileError(f"{p}: not a UTF-8 text file (byte {e.start})") from None
    return loads(text, str(p), preset)


def default_text() -> str:
    """The paper scenario with the four default controllers, as a file to start from."""
    return dumps(Study.paper())
