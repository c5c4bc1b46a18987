"""quadsmc: quadrotor trajectory tracking with sliding-mode controllers.

The dynamics, the control laws and the time loop live in the C++ headers
(``cpp/include/quadsmc``); this package is their Python face. docs/theory.md holds the
mathematics, cited by section throughout.
"""

from ._core import (
    GFTSMC,
    NTSMC,
    PID,
    SMC,
    Actuators,
    Controller,
    Disturbance,
    DivergenceBounds,
    FlightController,
    MetricSettings,
    QuadParams,
    Reference,
    Scenario,
    __version__,
    controller_state,
    default_controller,
    engine,
    engines,
    euler_rates,
    gaussian_sample,
    mix,
    omega_r,
    plant_derivative,
    plant_step,
    quaternion_from_euler,
    unmix,
)
from ._simulate import CONTROLLER_KINDS, Result, compare, metrics, simulate
from ._paths import cmake_prefix
from . import fmu
from .study import Choice, Normal, Uniform, montecarlo, sweep

__all__ = [
    "GFTSMC",
    "NTSMC",
    "PID",
    "SMC",
    "Actuators",
    "CONTROLLER_KINDS",
    "Controller",
    "Disturbance",
    "DivergenceBounds",
    "FlightController",
    "MetricSettings",
    "QuadParams",
    "Reference",
    "Result",
    "Scenario",
    "__version__",
    "cmake_prefix",
    "compare",
    "default_controller",
    "engine",
    "engines",
    "euler_rates",
    "fmu",
    "montecarlo",
    "controller_state",
    "quaternion_from_euler",
    "sweep",
    "Uniform",
    "Normal",
    "Choice",
    "gaussian_sample",
    "metrics",
    "mix",
    "omega_r",
    "plant_derivative",
    "plant_step",
    "simulate",
    "unmix",
]
