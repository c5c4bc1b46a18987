"""simulate(), Result, metrics() and compare(): the study-level API over the C++ time loop."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Optional

import numpy as np

from . import _core

# The built-in laws by name; the paper compares the first four (the default of every study).
# (the geometric laws "mellinger", "se3", "indi" and "l1", docs/theory.md#geometric, are the field's baselines)
CONTROLLER_KINDS = ("gftsmc", "ntsmc", "smc", "pid", "stsmc", "mellinger", "se3", "indi", "l1")
PAPER_KINDS = ("gftsmc", "ntsmc", "smc", "pid")


@dataclass(frozen=True, eq=False)
class Result:
    """One simulated run, every array indexed by logged sample.

    ``state`` holds the integrated 12-state (body rates in columns 9..11 for ``rigid_body``);
    ``reference`` is (x_d, y_d, z_d, psi_d); ``error`` is (ex, ey, ez, e_psi) = actual - reference;
    ``U`` the inputs applied to the plant; ``omega`` the rotor speeds; ``s_position`` and
    ``s_attitude`` the sliding variables (the PID integrators for PID).
    ``controller_state`` is the 12-state the controller was last fed (Euler rates in 9..11): the
    true state, or the estimator's on a sensed stack (docs/theory.md#kalman-filter); ``nees`` the
    estimator's normalised estimation error squared at each IMU tick (stacks without latency;
    NaN elsewhere) and ``nis`` the normalised innovation squared of each fused position sample.
    ``status`` is ``"ok"`` or ``"diverged"`` (then ``status_detail`` says why and ``stop_time``
    is the time of the last valid sample). ``metrics`` are computed in C++ from every step.
    ``engine`` names what computed the run (``"scalar"``, ``"avx2"``, ...; see ``simulate``).
    """

    t: np.ndarray
    state: np.ndarray
    reference: np.ndarray
    error: np.ndarray
    U: np.ndarray
    omega: np.ndarray
    s_position: np.ndarray
    s_attitude: np.ndarray
    attitude_command: np.ndarray
    virtual_control: np.ndarray
    controller_state: np.ndarray
    nees: np.ndarray
    nis: np.ndarray
    status: str
    status_detail: str
    stop_time: float
    controller: str
    metrics: Dict[str, Any] = field(repr=False)
    engine: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def __eq__(self, other) -> bool:
        """Two results are equal when every array is equal element for element (NaN equal to NaN)
        and so are the status, the stop time, the controller, the engine and the metrics."""
        if not isinstance(other, Result):
            return NotImplemented
        same = lambda a, b: np.array_equal(a, b, equal_nan=True)  # noqa: E731
        return (all(same(getattr(self, k), getattr(other, k)) for k in ARRAY_FIELDS) and
                (self.status, self.status_detail, self.controller, self.engine) ==
                (other.status, other.status_detail, other.controller, other.engine) and
                same(self.stop_time, other.stop_time) and _metrics_equal(self.metrics, other.metrics))

    __hash__ = None  # mutable arrays inside: not hashable

    def every(self, n: int) -> "Result":
        """The same run with every n-th logged sample (the metrics are kept: they used every step)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n must be an integer >= 1 (got {n!r})")
        arrays = {k: getattr(self, k)[::n] for k in ARRAY_FIELDS}
        return Result(**arrays, status=self.status, status_detail=self.status_detail, stop_time=self.stop_time,
                      controller=self.controller, metrics=self.metrics, engine=self.engine)

    def __repr__(self) -> str:
        m = self.metrics
        fmt = lambda d, keys: ", ".join(f"{k} {d[k]:.4g}" for k in keys)  # noqa: E731
        detail = f" ({self.status_detail} at {self.stop_time:g} s)" if self.status != "ok" else ""
        n = len(self.t)
        return (f"Result(controller={self.controller!r}, status={self.status!r}{detail}, {n} sample{'' if n == 1 else 's'} over "
                f"{self.t[-1] if len(self.t) else 0:g} s; settling time [s]: "
                f"{fmt(m['settling_time'], ('x', 'y', 'z', 'yaw'))}; max error under disturbance [m]: "
                f"{fmt(m['max_disturbance_error'], ('x', 'y', 'z'))})")


def _metrics_equal(a, b) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_metrics_equal(a[k], b[k]) for k in a)
    return np.array_equal(a, b, equal_nan=True)


ARRAY_FIELDS = ("t", "state", "reference", "error", "U", "omega", "s_position", "s_attitude", "attitude_command",
                "virtual_control", "controller_state", "nees", "nis")


def simulate(scenario: Optional[_core.Scenario] = None, controller: Optional[_core.Controller] = None,
             log_every: int = 1, engine: str = "auto") -> Result:
    """Run ``scenario`` (default: the paper scenario) with ``controller`` (default: GFTSMC): a
    quadsmc.Controller, or an object of your own with ``update(t, state, reference) -> U``
    (quadsmc.user; it runs on the scalar engine at Python speed).

    The whole time loop runs in C++; every ``log_every``-th sample is returned, while the
    metrics use every step. Raises ``ValueError`` naming the parameter on bad input.

    ``engine``: ``"auto"`` runs on the AVX2 kernel when this CPU has AVX2, or on the one
    ``QUADSMC_SIMD`` names (the terminal laws and the plant then take their three channels as one
    SIMD pack, docs/design.md#channel-packs; ``quadsmc.engine(single_run=True)`` says which, and the
    result's ``engine`` which ran),
    ``"scalar"`` on the portable scalar engine. The two agree to rounding (about 1e-15 relative
    in the state).
    """
    from . import user

    scenario = _core.Scenario.paper() if scenario is None else scenario
    controller = _core.default_controller("gftsmc") if controller is None else user.as_controller(controller)
    if not isinstance(scenario, _core.Scenario):
        raise ValueError(f"scenario must be a quadsmc.Scenario (got {type(scenario).__name__})")
    if isinstance(log_every, bool) or not isinstance(log_every, (int, np.integer)) or log_every < 1:
        raise ValueError(f"log_every must be an integer >= 1 (got {log_every!r})")
    if not isinstance(engine, str) or engine not in ("auto", "scalar", "baseline", "avx2", "avx512"):
        raise ValueError(f"engine must be one of 'auto', 'scalar', 'baseline', 'avx2', 'avx512' (got {engine!r})")
    if isinstance(controller, user.UserController):
        if engine not in ("auto", "scalar"):
            raise ValueError(f"a Python controller runs on the scalar engine, at Python speed: engine must be 'auto' or "
                             f"'scalar' (got {engine!r})")
        return Result(controller=controller.kind, **user.run(scenario, controller, log_every))
    raw = _core._simulate(scenario, controller, int(log_every), engine)
    return Result(controller=controller.kind, **raw)


def metrics(result: Result) -> Dict[str, Any]:
    """The metrics of docs/methods.md#metrics for a run: settling time, max disturbance error, RMSE, IAE,
    ITAE per channel (x, y, z, yaw); control total variation and peaks per input."""
    if not isinstance(result, Result):
        raise ValueError(f"result must be a quadsmc.Result (got {type(result).__name__})")
    return result.metrics


def compare(scenario: Optional[_core.Scenario] = None, controllers=PAPER_KINDS) -> Dict[str, Dict[str, Any]]:
    """Metrics of each controller on ``scenario``: {name: metrics}. ``controllers``: kinds (their
    default controllers), or a mapping of names to controllers (a quadsmc.Controller or an object
    of your own, see quadsmc.user)."""
    scenario = _core.Scenario.paper() if scenario is None else scenario
    items = controllers.items() if isinstance(controllers, Mapping) else \
        [(k, _core.default_controller(k)) if isinstance(k, str) else (getattr(k, "kind", None) or getattr(k, "name", None)
                                                                       or type(k).__name__.lower(), k) for k in controllers]
    out: Dict[str, Dict[str, Any]] = {}
    for name, ctl in items:
        res = simulate(scenario, ctl, log_every=max(1, scenario.steps))
        out[name] = dict(res.metrics, status=res.status, stop_time=res.stop_time)
    return out
