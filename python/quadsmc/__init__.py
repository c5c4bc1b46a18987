"""quadsmc: quadrotor trajectory tracking with sliding-mode controllers.

The dynamics, the control laws and the time loop live in the C++ headers
(``cpp/include/quadsmc``); this package is their Python face. docs/theory.md holds the
mathematics, docs/design.md how it is computed and docs/methods.md the studies' methods, cited
by anchor throughout (``docs/theory.md#gftsmc``).
"""

from ._core import (
    GFTSMC,
    NTSMC,
    PID,
    SMC,
    STSMC,
    Composite,
    ExponentialReaching,
    FastTerminalSurface,
    IntegralSurface,
    LinearSurface,
    Mellinger,
    SE3,
    INDI,
    L1,
    PowerReaching,
    SuperTwisting,
    TerminalSurface,
    Actuators,
    CRAZYFLIE_VARIANTS,
    PRESETS,
    DEFAULT_PRESET,
    Controller,
    Disturbance,
    DivergenceBounds,
    Estimator,
    FlightController,
    FlightStack,
    Imu,
    PositionSensor,
    StateEstimator,
    MetricSettings,
    QuadParams,
    Reference,
    Scenario,
    Sensors,
    Wind,
    __version__,
    controller_state,
    default_controller,
    engine,
    engines,
    euler_rates,
    mellinger_firmware,
    dryden_scales,
    gaussian_sample,
    gust_sample,
    mix,
    omega_r,
    plant_derivative,
    plant_step,
    quaternion_from_euler,
    rotor_speeds,
    turbulence_sample,
    unmix,
)
from ._simulate import CONTROLLER_KINDS, PAPER_KINDS, Result, compare, metrics, simulate
from ._paths import cmake_prefix
from . import fmu
from .study import Choice, Normal, Uniform, montecarlo, sweep
from .user import UserController
from .swarm import FormationResult, formation

# The studies, each a module whose call runs it and returns its result object (imported on first
# use: the tuner and the fronts bring Optuna and matplotlib):
#   quadsmc.robust(...)  -> robust.RobustStudy   the verdict under uncertainty
#   quadsmc.tune(...)    -> tune.TuneResult      CMA-ES tuning of one controller variant
#   quadsmc.pareto(...)  -> pareto.ParetoResult  NSGA-II fronts of tracking against effort
_STUDIES = ("robust", "tune", "pareto")


def __getattr__(name):
    if name in _STUDIES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'quadsmc' has no attribute {name!r}")

__all__ = [
    "Mellinger",
    "SE3",
    "INDI",
    "L1",
    "mellinger_firmware",
    "CRAZYFLIE_VARIANTS",
    "PRESETS",
    "DEFAULT_PRESET",
    "GFTSMC",
    "NTSMC",
    "PID",
    "SMC",
    "STSMC",
    "Composite",
    "LinearSurface",
    "IntegralSurface",
    "TerminalSurface",
    "FastTerminalSurface",
    "ExponentialReaching",
    "PowerReaching",
    "SuperTwisting",
    "Actuators",
    "CONTROLLER_KINDS",
    "PAPER_KINDS",
    "Controller",
    "Disturbance",
    "DivergenceBounds",
    "Estimator",
    "FlightController",
    "FlightStack",
    "Imu",
    "PositionSensor",
    "Sensors",
    "StateEstimator",
    "MetricSettings",
    "QuadParams",
    "Reference",
    "Result",
    "Scenario",
    "Wind",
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
    "UserController",
    "Uniform",
    "Normal",
    "Choice",
    "gaussian_sample",
    "dryden_scales",
    "turbulence_sample",
    "formation",
    "FormationResult",
    "gust_sample",
    "metrics",
    "mix",
    "omega_r",
    "plant_derivative",
    "plant_step",
    "rotor_speeds",
    "simulate",
    "unmix",
    "robust",
    "tune",
    "pareto",
]
