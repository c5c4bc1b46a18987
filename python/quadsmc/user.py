"""Your own controller in every study: ``simulate``, ``compare``, ``montecarlo``, ``sweep`` and
``tune`` take an object with a method ``update(t, state, reference) -> U`` beside the built-in laws.

* ``t``: the time of the update (s); the controller runs every ``scenario.dt * control_every``.
* ``state``: the 12-state the built-in controllers see (docs/theory.md#frames): position, Euler
  angles, velocity, Euler rates (for the ``rigid_body`` plant the body rates are converted).
* ``reference``: a dict with ``position``, ``velocity``, ``acceleration`` (arrays of 3), ``yaw``,
  ``yaw_rate``, ``yaw_acceleration``.
* returns U1..U4 (N, N, N, N m), anything NumPy reads as shape (4,).
* ``reset()``, if the object has it, is called at the start of every run.

The time loop, the plant, the actuators, the disturbance and the metrics are the library's (the
C++ scalar engine); each control update calls back into Python, so a run goes at Python speed,
and a result says so (``engine == "scalar (Python controller)"``). An exception in ``update``, a
result of the wrong shape or a non-finite command stops the run with a ValueError that names the
call and its time; a study stores the runs that finished before it. Every metric of
docs/methods.md#metrics is computed as for the built-in controllers, except ``tilt_limited_steps``,
which counts the built-in inversion's tilt limit and is 0 for a user controller.

For ``tune``, the object declares what is tuned: ``parameters`` maps each name to its
``(low, high)`` range, and ``with_parameters(**values)`` returns the controller with those values
(see ``quadsmc.tune.tune_user``).
"""

from __future__ import annotations

from typing import Any, Optional

from . import _core


class UserController:
    """A user's controller as the studies hold it: the object, the name its rows carry and the
    vehicle model the rotor mixer assumes (None: the scenario's vehicle, as for the built-in
    controllers, docs/theory.md#actuators)."""

    def __init__(self, law: Any, name: Optional[str] = None, model: Optional[_core.QuadParams] = None):
        if isinstance(law, UserController):
            law, name, model = law.law, name or law.name, model if model is not None else law.model
        if not callable(getattr(law, "update", None)):
            raise ValueError("controller must be a quadsmc.Controller or an object with a method "
                             f"update(t, state, reference) -> U (got {type(law).__name__})")
        if model is not None and not isinstance(model, _core.QuadParams):
            raise ValueError("UserController.model must be a quadsmc.QuadParams or None")
        self.law = law
        self.name = str(name or getattr(law, "name", None) or type(law).__name__.lower())
        self.model = model

    @property
    def kind(self) -> str:
        return self.name

    def replace(self, model: Optional[_core.QuadParams] = None) -> "UserController":
        return UserController(self.law, self.name, model)

    def __repr__(self) -> str:
        return f"UserController({self.name!r}, {self.law!r})"


def as_controller(c: Any):
    """A quadsmc.Controller as it is; any other object as a UserController (or a ValueError)."""
    if isinstance(c, (_core.Controller, UserController)):
        return c
    return UserController(c)


def run(scenario: _core.Scenario, ctl: UserController, log_every: int) -> dict:
    return _core._simulate_python(scenario, ctl.law, ctl.model if ctl.model is not None else scenario.vehicle,
                                  int(log_every))
