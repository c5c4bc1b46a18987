"""quadsmc's controllers in RotorPy (docs/rotorpy.md): an adapter that RotorPy's simulator calls
as its controller, the paper's spiral as a RotorPy trajectory, the paper's wind as an air
velocity, and the runs of the RotorPy study.

Install RotorPy with ``pip install ".[rotorpy]"``. The adapter runs the C++ controller through
:class:`quadsmc.FlightController`: RotorPy's quaternion ([i, j, k, w]) and body rates become the
Euler angles and Euler rates of docs/design.md#flight-adapter, the reference comes from the flat outputs,
and U1..U4 go back as RotorPy's collective thrust and body moments (``cmd_ctbm``: thrust U1,
moments (l U2, l U3, U4)). Thrust and moments rather than motor speeds, because RotorPy's own
allocation knows its rotor layout (an X, where our mixing of docs/theory.md#mixing is a +): the
command is the same physical wrench either way, and RotorPy's rotor limits and motor lag act on
it as they act on its own controller.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from . import _core

_MISSING = "quadsmc.rotorpy needs RotorPy: pip install \".[rotorpy]\" (from a checkout) or pip install rotorpy"


def _rotorpy():
    try:
        import rotorpy  # noqa: F401
    except ImportError as e:  # pragma: no cover - exercised without rotorpy installed
        raise ImportError(_MISSING) from e
    return rotorpy


def model_from(quad_params: Mapping[str, Any]) -> _core.QuadParams:
    """The controllers' vehicle model from RotorPy's ``quad_params``: mass, Ixx, Iyy, Izz, the arm
    length (the rotors' distance from the centre of mass), k_eta as the thrust coefficient b and
    k_m as the drag coefficient d. What does not map (docs/rotorpy.md): products of inertia, the
    rotor layout (RotorPy allocates the wrench itself), aerodynamic coefficients, motor lag and
    limits, and the rotor inertia (RotorPy has no gyroscopic term, so the model's is 0)."""
    def need(key):
        if key not in quad_params:
            raise ValueError(f"quad_params has no '{key}' (a RotorPy vehicle dictionary is needed)")
        v = quad_params[key]
        try:
            v = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"quad_params['{key}'] must be a number (got {v!r})") from None
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"quad_params['{key}'] must be finite and > 0 (got {v!r})")
        return v

    n = quad_params.get("num_rotors", 4)
    if n != 4:
        raise ValueError(f"quad_params['num_rotors'] must be 4: the controllers are for a quadrotor (got {n!r})")
    pos = quad_params.get("rotor_pos")
    if not isinstance(pos, Mapping) or len(pos) != 4:
        raise ValueError("quad_params['rotor_pos'] must give the positions of four rotors")
    arms = [float(np.hypot(*np.asarray(p, dtype=float)[:2])) for p in pos.values()]
    if not all(math.isfinite(a) and a > 0 for a in arms) or max(arms) - min(arms) > 1e-6 * max(arms):
        raise ValueError(f"quad_params['rotor_pos'] must put the four rotors at one distance > 0 from the centre (got {arms})")
    for k in ("Ixy", "Ixz", "Iyz"):
        if abs(float(quad_params.get(k, 0.0))) > 0.05 * min(need("Ixx"), need("Iyy")):
            raise ValueError(f"quad_params['{k}'] is more than 5 % of the principal inertias: the model assumes "
                             "principal axes")
    return _core.QuadParams(mass=need("mass"), gravity=9.81, arm_length=arms[0], Ixx=need("Ixx"), Iyy=need("Iyy"),
                            Izz=need("Izz"), rotor_inertia=0.0, thrust_coeff=need("k_eta"), drag_coeff=need("k_m"))


class QuadsmcController:
    """A RotorPy controller (``update(t, state, flat_output) -> dict``) running a quadsmc controller.

    ``controller``: a quadsmc.Controller or a kind ("gftsmc", "ntsmc", "smc", "pid"; its default
    parameters). ``quad_params``: the RotorPy vehicle dictionary the model comes from
    (:func:`model_from`) unless the controller carries its own model; a kind takes the ``preset``
    set of defaults ("robust" or "nominal"). ``rate``: the simulator's
    rate (Hz), the control period of the first update; later updates take the time since the
    previous one. Use it with ``Multirotor(quad_params, control_abstraction="cmd_ctbm")``."""

    def __init__(self, controller: Union[str, _core.Controller] = "gftsmc", quad_params: Optional[Mapping] = None,
                 rate: float = 1000.0, preset: str = _core.DEFAULT_PRESET):
        if isinstance(controller, str):
            controller = _core.default_controller(controller, preset)
        if not isinstance(controller, _core.Controller):
            raise ValueError(f"controller must be a quadsmc.Controller or a kind name (got {type(controller).__name__})")
        if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise ValueError(f"rate must be finite and > 0 Hz (got {rate!r})")
        if controller.model is None:
            if quad_params is None:
                raise ValueError("quad_params is needed: the controller has no model of its own")
            controller = controller.replace(model=model_from(quad_params))
        self.controller = controller
        self.model = controller.model
        self.rate = float(rate)
        self._fc = _core.FlightController(controller)
        self._t_prev: Optional[float] = None

    def reset(self) -> None:
        self._fc.reset()
        self._t_prev = None

    def update(self, t: float, state: Mapping[str, Any], flat_output: Mapping[str, Any]) -> Dict[str, Any]:
        q = np.asarray(state["q"], dtype=float)  # RotorPy: [i, j, k, w]
        if q.shape != (4,):
            raise ValueError(f"state['q'] must be a quaternion [i, j, k, w] (got shape {q.shape})")
        for key in ("x", "v", "w"):
            if not np.all(np.isfinite(np.asarray(state[key], dtype=float))):
                raise ValueError(f"quadsmc controller at t = {t:g} s: state['{key}'] is not finite ({state[key]})")
        dt = 1.0 / self.rate if self._t_prev is None or t <= self._t_prev else t - self._t_prev
        self._t_prev = float(t)
        ref = {"position": np.asarray(flat_output["x"], dtype=float), "velocity": np.asarray(flat_output["x_dot"], dtype=float),
               "acceleration": np.asarray(flat_output["x_ddot"], dtype=float), "yaw": float(flat_output.get("yaw", 0.0)),
               "yaw_rate": float(flat_output.get("yaw_dot", 0.0)), "yaw_acceleration": float(flat_output.get("yaw_ddot", 0.0))}
        try:
            out = self._fc.update_flight(state["x"], state["v"], [q[3], q[0], q[1], q[2]], state["w"], ref, dt)
        except ValueError as e:
            raise ValueError(f"quadsmc controller at t = {t:g} s: {e}") from None
        U = out["U"]
        l = self.model.arm_length
        moment = np.array([l * U[1], l * U[2], U[3]])
        eta = out["attitude_command"]
        cq = _core.quaternion_from_euler(*eta)  # (w, x, y, z)
        return {"cmd_thrust": float(U[0]), "cmd_moment": moment, "cmd_motor_speeds": np.asarray(out["omega"]),
                "cmd_motor_thrusts": self.model.thrust_coeff * np.asarray(out["omega"]) ** 2,
                "cmd_q": np.array([cq[1], cq[2], cq[3], cq[0]]), "cmd_w": np.zeros(3), "cmd_v": np.zeros(3),
                "cmd_acc": np.asarray(out["virtual_control"])}


class ReferenceTrajectory:
    """A quadsmc.Reference (default: the paper's spiral) as a RotorPy trajectory: flat outputs
    x, x_dot, x_ddot from the reference, higher derivatives 0, yaw and its rate."""

    def __init__(self, reference: Optional[_core.Reference] = None):
        self.reference = _core.Scenario.paper().reference if reference is None else reference

    def update(self, t: float) -> Dict[str, Any]:
        r = self.reference.evaluate(t)
        z = np.zeros(3)
        return {"x": np.asarray(r["position"]), "x_dot": np.asarray(r["velocity"]), "x_ddot": np.asarray(r["acceleration"]),
                "x_dddot": z, "x_ddddot": z, "yaw": r["yaw"], "yaw_dot": r["yaw_rate"], "yaw_ddot": r["yaw_acceleration"]}


def hover_rotor_speed(quad_params: Mapping[str, Any]) -> float:
    return math.sqrt(float(quad_params["mass"]) * 9.81 / (4 * float(quad_params["k_eta"])))


def wind_for_acceleration(quad_params: Mapping[str, Any], acceleration: float = 1.0) -> float:
    """The horizontal air speed whose drag gives the vehicle ``acceleration`` (m/s²) at hover:
    RotorPy's rotor drag, 4 k_d ω_h v, plus its parasitic drag c_D v², over the mass (its
    aerodynamics at zero body rates, docs/rotorpy.md). Solves m a = c_D v² + 4 k_d ω_h v."""
    m = float(quad_params["mass"])
    k_d = float(quad_params.get("k_d", 0.0))
    c_d = float(quad_params.get("c_Dx", 0.0))
    lin = 4 * k_d * hover_rotor_speed(quad_params)
    if c_d == 0.0:
        if lin == 0.0:
            raise ValueError("quad_params has no drag (k_d = c_Dx = 0): no wind speed gives an acceleration")
        return m * acceleration / lin
    return (-lin + math.sqrt(lin * lin + 4 * c_d * m * acceleration)) / (2 * c_d)


def se3_controller(quad_params: Mapping[str, Any]):
    """RotorPy's own SE3Control with its default gains."""
    _rotorpy()
    from rotorpy.controllers.quadrotor_control import SE3Control

    return SE3Control(quad_params)


def run(controller, quad_params: Optional[Mapping[str, Any]] = None, aero: bool = True, wind=None, t_final: float = 10.0,
        rate: float = 1000.0, reference: Optional[_core.Reference] = None, initial_position=(0.0, 0.0, 0.0),
        preset: str = _core.DEFAULT_PRESET) -> Dict[str, Any]:
    """One RotorPy run of ``controller`` (a QuadsmcController, a quadsmc kind, or "se3" for
    RotorPy's SE3Control) on ``reference`` (the paper's spiral), RotorPy's Hummingbird by default,
    with its aerodynamics ``aero`` and a wind profile (an object with update(t, position), or a
    3-vector of constant air velocity). Returns RotorPy's time, state, control and flat output
    arrays."""
    _rotorpy()
    from rotorpy.environments import Environment
    from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import ConstantWind, NoWind

    params = dict(hummingbird if quad_params is None else quad_params)
    if isinstance(controller, str):
        controller = se3_controller(params) if controller == "se3" else QuadsmcController(controller, params, rate, preset)
    if wind is None:
        wind = NoWind()
    elif not hasattr(wind, "update"):
        wind = ConstantWind(*np.asarray(wind, dtype=float))
    w_h = hover_rotor_speed(params)
    initial = {"x": np.asarray(initial_position, dtype=float), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
               "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, w_h)}
    abstraction = "cmd_ctbm"
    vehicle = Multirotor(params, initial_state=initial, control_abstraction=abstraction, aero=aero)
    env = Environment(vehicle=vehicle, controller=controller, trajectory=ReferenceTrajectory(reference), wind_profile=wind,
                      sim_rate=rate)
    out = env.run(t_final=t_final, terminate=False, plot=False, animate_bool=False, verbose=False)
    return out


# ------------------------------------------------------------------------------------------------
# The study of docs/rotorpy.md

class OnsetWind:
    """A RotorPy wind profile: calm before ``t_on``, then the constant air velocity ``velocity``."""

    def __init__(self, velocity, t_on: float = 5.0):
        self.velocity = np.asarray(velocity, dtype=float)
        self.t_on = float(t_on)

    def update(self, t, position):
        return self.velocity if t >= self.t_on else np.zeros(3)


def paper_wind(quad_params: Mapping[str, Any], acceleration: float = 1.0) -> np.ndarray:
    """The air velocity whose drag at hover is about the paper's wind, ``acceleration`` m/s² on
    each axis (docs/rotorpy.md): horizontal from the rotor drag k_d and the parasitic c_Dx, c_Dy;
    vertical from the induced inflow k_z and c_Dz (the same formula as wind_for_acceleration)."""
    vx = wind_for_acceleration(quad_params, acceleration)
    vy = wind_for_acceleration(dict(quad_params, c_Dx=quad_params.get("c_Dy", 0.0)), acceleration)
    vz = wind_for_acceleration(dict(quad_params, k_d=quad_params.get("k_z", 0.0), c_Dx=quad_params.get("c_Dz", 0.0)),
                               acceleration)
    return np.array([vx, vy, vz])


def own_plant(controller: Union[str, _core.Controller], quad_params: Mapping[str, Any], rate: float = 500.0,
              t_final: float = 10.0, wind: bool = True, reference: Optional[_core.Reference] = None, preset: str = _core.DEFAULT_PRESET):
    """The same run on quadsmc's own rigid-body plant with RotorPy's vehicle: its mass, inertias,
    arm, thrust and drag coefficients (model_from), its rotor speed limits and motor time
    constant, the controller sampled at ``rate`` and the plant stepped at the same rate; with
    ``wind``, the paper's acceleration disturbance from t = 5 s."""
    model = model_from(quad_params)
    ctl = _core.default_controller(controller, preset) if isinstance(controller, str) else controller
    ctl = ctl if ctl.model is not None else ctl.replace(model=model)
    sc = _core.Scenario.paper()
    sc = sc.replace(vehicle=model, plant="rigid_body", dt=1.0 / rate, duration=t_final, control_every=1,
                    reference=sc.reference if reference is None else reference,
                    actuators=_core.Actuators(model="rotors", omega_min=float(quad_params["rotor_speed_min"]),
                                              omega_max=float(quad_params["rotor_speed_max"]),
                                              motor_time_constant=float(quad_params["tau_m"])),
                    disturbance=sc.disturbance if wind else sc.disturbance.replace(enabled=False))
    from ._simulate import simulate

    return simulate(sc, ctl, log_every=1, engine="scalar")


def tracking_metrics(t, position, reference, thrust, moments, t_on: float = 5.0, tol: float = 0.01) -> Dict[str, float]:
    """docs/methods.md#metrics on a time series: settling per axis before t_on, the largest position
    error after it (worst axis), TV of the roll and pitch moments over [1, 5] s, peak thrust."""
    from .objectives import series_metrics

    t = np.asarray(t)
    out = series_metrics(t, np.asarray(position) - np.asarray(reference), t_on, tol)
    w = (t >= 1.0) & (t <= 5.0)
    out["tv_moment"] = float(np.abs(np.diff(np.asarray(moments)[w][:, :2], axis=0)).sum())
    out["peak_thrust"] = float(np.max(np.abs(thrust)))
    return out


def study(controllers=("gftsmc", "ntsmc", "smc", "pid", "se3"), rate: float = 500.0, t_final: float = 10.0,
          quad_params: Optional[Mapping[str, Any]] = None, progress=None, preset: str = _core.DEFAULT_PRESET):
    """The table of docs/rotorpy.md: every controller on quadsmc's plant with RotorPy's vehicle
    (paper wind), in RotorPy without aerodynamics (no wind: drag is how RotorPy's wind acts) and
    with them under the paper-equivalent wind from 5 s. Returns (DataFrame, {key: time series})."""
    import pandas as pd

    _rotorpy()
    from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird

    qp = dict(hummingbird if quad_params is None else quad_params)
    wind = OnsetWind(paper_wind(qp))
    rows, series = [], {}
    for kind in controllers:
        cases = [("RotorPy, aerodynamics off, no wind", dict(aero=False, wind=None)),
                 ("RotorPy, aerodynamics on, paper-equivalent wind", dict(aero=True, wind=wind))]
        if kind != "se3":
            r = own_plant(kind, qp, rate, t_final, wind=True, preset=preset)
            l = model_from(qp).arm_length
            m = tracking_metrics(r.t, r.state[:, :3], r.reference[:, :3], r.U[:, 0],
                                 np.column_stack([l * r.U[:, 1], l * r.U[:, 2], r.U[:, 3]]))
            rows.append(dict(controller=kind, simulator="quadsmc plant, paper wind", **m))
            series[(kind, "quadsmc")] = (r.t, r.state[:, :3] - r.reference[:, :3])
            calm = own_plant(kind, qp, rate, t_final, wind=False, preset=preset)
            series[(kind, "quadsmc calm")] = (calm.t, calm.state[:, :3])
        for label, kw in cases:
            if progress:
                progress(f"{kind}: {label}")
            out = run(kind, qp, rate=rate, t_final=t_final, preset=preset, **kw)
            c = out["control"]
            m = tracking_metrics(out["time"], out["state"]["x"], out["flat"]["x"], c["cmd_thrust"], c["cmd_moment"])
            row = dict(controller=kind, simulator=label, **m)
            if kind != "se3" and not kw["aero"]:
                t_q, x_q = series[(kind, "quadsmc calm")]
                n = min(len(t_q), len(out["time"]))
                row["max_diff_to_quadsmc"] = float(np.max(np.linalg.norm(out["state"]["x"][:n] - x_q[:n], axis=1)))
            rows.append(row)
            series[(kind, label)] = (out["time"], out["state"]["x"] - out["flat"]["x"])
    return pd.DataFrame(rows), series


def study_figure(series, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .report import COLORS, LABELS

    kinds = list(dict.fromkeys(k for k, _ in series))
    fig, axes = plt.subplots(3, 2, figsize=(11, 7.5), sharex=True)
    for col, label in enumerate(("RotorPy, aerodynamics off, no wind", "RotorPy, aerodynamics on, paper-equivalent wind")):
        for kind in kinds:
            if (kind, label) not in series:
                continue
            t, e = series[(kind, label)]
            for i in range(3):
                axes[i, col].plot(t, e[:, i], lw=1.0, color=COLORS.get(kind, "k"), label=LABELS.get(kind, "SE3Control (RotorPy)"))
        axes[0, col].set_title(label, fontsize=10)
        for i, ch in enumerate("xyz"):
            axes[i, col].set_ylabel(f"e_{ch} (m)")
            axes[i, col].set_ylim(-0.15, 0.15)
            axes[i, col].grid(alpha=0.3)
            axes[i, col].axvline(5.0, color="0.5", ls=":", lw=0.8)
        axes[2, col].set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=8, loc="upper right")
    fig.suptitle("Tracking errors of the paper's spiral in RotorPy (Hummingbird); wind from 5 s")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    """python -m quadsmc.rotorpy [--out DIR] [--rate HZ] [--t-final S]: the study of docs/rotorpy.md."""
    import argparse
    import time
    from pathlib import Path

    ap = argparse.ArgumentParser(prog="python -m quadsmc.rotorpy", description=main.__doc__)
    ap.add_argument("--out", default="quadsmc-rotorpy")
    ap.add_argument("--rate", type=float, default=500.0)
    ap.add_argument("--t-final", type=float, default=10.0)
    ap.add_argument("--controllers", default="gftsmc,ntsmc,smc,pid,se3")
    ap.add_argument("--preset", choices=_core.PRESETS, default=_core.DEFAULT_PRESET, help="the set of defaults (default: %(default)s)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    table, series = study(args.controllers.split(","), args.rate, args.t_final,
                          progress=lambda m: print(f"[{time.perf_counter() - t0:5.0f} s] {m}", flush=True), preset=args.preset)
    table.to_csv(out / "rotorpy_study.csv", index=False)
    study_figure(series, out / "rotorpy_errors.png")
    with_pd = table.copy()
    print(with_pd.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(f"wrote {out}/rotorpy_study.csv and rotorpy_errors.png in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
