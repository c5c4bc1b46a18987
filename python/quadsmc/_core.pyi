"""Type stubs of the C++ extension module quadsmc._core (cpp/src/bindings/), written by hand and
checked against the compiled module by tests/docs/test_stubs.py."""

from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
CRAZYFLIE_VARIANTS: Tuple[str, ...]

Gain = Union[float, Sequence[float], npt.ArrayLike]
Vec = npt.NDArray[np.float64]
PlantName = Literal["paper", "rigid_body"]
LawName = Literal["gftsmc", "ntsmc", "smc", "pid", "stsmc", "mellinger", "se3"]

class QuadParams:
    def __init__(self, *, mass: float = ..., gravity: float = ..., arm_length: float = ..., Ixx: float = ...,
                 Iyy: float = ..., Izz: float = ..., rotor_inertia: float = ..., thrust_coeff: float = ...,
                 drag_coeff: float = ..., air_drag_linear: float = ..., air_drag_quadratic: float = ...,
                 thrust_coeff_linear: float = ..., drag_coeff_linear: float = ..., air_drag_axial: float = ...,
                 layout: Literal["plus", "x"] = ..., rotor_efficiency: Gain = ...) -> None: ...
    mass: float
    gravity: float
    arm_length: float
    Ixx: float
    Iyy: float
    Izz: float
    rotor_inertia: float
    thrust_coeff: float
    drag_coeff: float
    air_drag_linear: float
    air_drag_quadratic: float
    thrust_coeff_linear: float
    drag_coeff_linear: float
    air_drag_axial: float
    layout: str
    rotor_efficiency: Vec
    @property
    def hover_rotor_speed(self) -> float: ...
    @property
    def moment_arm(self) -> float: ...
    @staticmethod
    def crazyflie(variant: str = "cf2x_L250") -> "QuadParams":
        """A Crazyflie 2.x variant's identified vehicle (docs/theory.md#crazyflie); one of CRAZYFLIE_VARIANTS."""
    def replace(self, **changes: Any) -> "QuadParams": ...
    def to_dict(self) -> Dict[str, Any]: ...

class GFTSMC:
    def __init__(self, *, alpha: Gain = ..., beta: Gain = ..., gamma1: Gain = ..., gamma2: Gain = ..., k1: Gain = ...,
                 k2: Gain = ..., rho1: Gain = ..., rho2: Gain = ..., eta: Gain = ..., phi: Gain = ...,
                 eps: Gain = ..., reaching: Literal["paper", "saturated"] = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    alpha: Vec
    beta: Vec
    gamma1: Vec
    gamma2: Vec
    k1: Vec
    k2: Vec
    rho1: Vec
    rho2: Vec
    eta: Vec
    phi: Vec
    eps: Vec
    reaching: Literal["paper", "saturated"]
    def evaluate(self, e: npt.ArrayLike, de: npt.ArrayLike) -> Tuple[Vec, Vec]: ...
    def replace(self, **changes: Any) -> "GFTSMC": ...
    def to_dict(self) -> Dict[str, Any]: ...

class NTSMC:
    def __init__(self, *, beta: Gain = ..., p: Gain = ..., q: Gain = ..., k: Gain = ..., eta: Gain = ...,
                 phi: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    beta: Vec
    p: Vec
    q: Vec
    k: Vec
    eta: Vec
    phi: Vec
    def evaluate(self, e: npt.ArrayLike, de: npt.ArrayLike) -> Tuple[Vec, Vec]: ...
    def replace(self, **changes: Any) -> "NTSMC": ...
    def to_dict(self) -> Dict[str, Any]: ...

class SMC:
    def __init__(self, *, c: Gain = ..., k: Gain = ..., eta: Gain = ..., phi: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    c: Vec
    k: Vec
    eta: Vec
    phi: Vec
    def evaluate(self, e: npt.ArrayLike, de: npt.ArrayLike) -> Tuple[Vec, Vec]: ...
    def replace(self, **changes: Any) -> "SMC": ...
    def to_dict(self) -> Dict[str, Any]: ...

class PID:
    def __init__(self, *, kp: Gain = ..., ki: Gain = ..., kd: Gain = ..., i_max: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    kp: Vec
    ki: Vec
    kd: Vec
    i_max: Vec
    def evaluate(self, e: npt.ArrayLike, de: npt.ArrayLike, dt: float = 0.0,
                 integral: Optional[npt.ArrayLike] = None) -> Tuple[Vec, Vec]: ...
    def replace(self, **changes: Any) -> "PID": ...
    def to_dict(self) -> Dict[str, Any]: ...

class STSMC:
    def __init__(self, *, c: Gain = ..., k1: Gain = ..., k2: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    c: Vec
    k1: Vec
    k2: Vec
    def evaluate(self, e: npt.ArrayLike, de: npt.ArrayLike, dt: float = 0.0,
                 twist: Optional[npt.ArrayLike] = None) -> Tuple[Vec, Vec, Vec]: ...
    def replace(self, **changes: Any) -> "STSMC": ...
    def to_dict(self) -> Dict[str, Any]: ...

class Mellinger:
    def __init__(self, *, kp: Gain = ..., kd: Gain = ..., ki: Gain = ..., i_max: Gain = ..., kdd: Gain = ...,
                 limit: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    kp: Vec
    kd: Vec
    ki: Vec
    i_max: Vec
    kdd: Vec
    limit: Vec
    def replace(self, **changes: Any) -> "Mellinger": ...
    def to_dict(self) -> Dict[str, Any]: ...

class SE3:
    def __init__(self, *, kp: Gain = ..., kd: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    kp: Vec
    kd: Vec
    def replace(self, **changes: Any) -> "SE3": ...
    def to_dict(self) -> Dict[str, Any]: ...

class INDI:
    def __init__(self, *, kp: Gain = ..., kd: Gain = ..., cutoff: Gain = ..., lag: Gain = ..., rotor_feedback: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    kp: Vec
    kd: Vec
    cutoff: Vec
    lag: Vec
    rotor_feedback: Vec
    def replace(self, **changes: Any) -> "INDI": ...
    def to_dict(self) -> Dict[str, Any]: ...

class L1:
    def __init__(self, *, kp: Gain = ..., kd: Gain = ..., predictor: Gain = ..., cutoff: Gain = ..., lag: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    kp: Vec
    kd: Vec
    predictor: Vec
    cutoff: Vec
    lag: Vec
    def replace(self, **changes: Any) -> "L1": ...
    def to_dict(self) -> Dict[str, Any]: ...

class LinearSurface:
    def __init__(self, *, c: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    c: Vec
    def replace(self, **changes: Any) -> "LinearSurface": ...
    def to_dict(self) -> Dict[str, Any]: ...

class IntegralSurface:
    def __init__(self, *, c: Gain = ..., ci: Gain = ..., i_max: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    c: Vec
    ci: Vec
    i_max: Vec
    def replace(self, **changes: Any) -> "IntegralSurface": ...
    def to_dict(self) -> Dict[str, Any]: ...

class TerminalSurface:
    def __init__(self, *, beta: Gain = ..., p: Gain = ..., q: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    beta: Vec
    p: Vec
    q: Vec
    def replace(self, **changes: Any) -> "TerminalSurface": ...
    def to_dict(self) -> Dict[str, Any]: ...

class FastTerminalSurface:
    def __init__(self, *, alpha: Gain = ..., beta: Gain = ..., gamma1: Gain = ..., gamma2: Gain = ...,
                 eps: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    alpha: Vec
    beta: Vec
    gamma1: Vec
    gamma2: Vec
    eps: Vec
    def replace(self, **changes: Any) -> "FastTerminalSurface": ...
    def to_dict(self) -> Dict[str, Any]: ...

class ExponentialReaching:
    def __init__(self, *, k: Gain = ..., eta: Gain = ..., phi: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    k: Vec
    eta: Vec
    phi: Vec
    def replace(self, **changes: Any) -> "ExponentialReaching": ...
    def to_dict(self) -> Dict[str, Any]: ...

class PowerReaching:
    def __init__(self, *, k1: Gain = ..., k2: Gain = ..., rho1: Gain = ..., rho2: Gain = ..., eta: Gain = ...,
                 phi: Gain = ..., form: Literal["paper", "saturated"] = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    k1: Vec
    k2: Vec
    rho1: Vec
    rho2: Vec
    eta: Vec
    phi: Vec
    form: str
    def replace(self, **changes: Any) -> "PowerReaching": ...
    def to_dict(self) -> Dict[str, Any]: ...

class SuperTwisting:
    def __init__(self, *, k1: Gain = ..., k2: Gain = ...) -> None: ...
    @staticmethod
    def parameters() -> List[Dict[str, Any]]:
        """The description of every per-axis parameter: name, range, unit per loop, doc (parameters.hpp)."""
    k1: Vec
    k2: Vec
    def replace(self, **changes: Any) -> "SuperTwisting": ...
    def to_dict(self) -> Dict[str, Any]: ...

Surface = Union[LinearSurface, IntegralSurface, TerminalSurface, FastTerminalSurface]
ReachingLaw = Union[ExponentialReaching, PowerReaching, SuperTwisting]

class Composite:
    def __init__(self, *, surface: Surface = ..., reaching: ReachingLaw = ...) -> None: ...
    surface: Surface
    reaching: ReachingLaw
    @property
    def pieces(self) -> Tuple[str, str]: ...
    def evaluate(self, e: npt.ArrayLike, de: npt.ArrayLike, dt: float = 0.0, integral: Optional[npt.ArrayLike] = None,
                 twist: Optional[npt.ArrayLike] = None) -> Tuple[Vec, Vec, Vec, Vec]: ...
    def replace(self, **changes: Any) -> "Composite": ...
    def to_dict(self) -> Dict[str, Any]: ...

Law = Union[GFTSMC, NTSMC, SMC, PID, STSMC, Composite, Mellinger, SE3, INDI, L1]

class Controller:
    def __init__(self, *, position: Law = ..., attitude: Law = ..., thrust_floor: float = ..., max_tilt: float = ...,
                 max_thrust: float = ..., command_filter: bool = ..., filter_natural_freq: float = ...,
                 filter_damping: float = ..., pid_feedforward: float = ..., position_observer_bandwidth: float = ...,
                 attitude_observer_bandwidth: float = ..., model: Optional[QuadParams] = ...) -> None: ...
    position: Law
    attitude: Law
    thrust_floor: float
    max_tilt: float
    max_thrust: float
    command_filter: bool
    filter_natural_freq: float
    filter_damping: float
    pid_feedforward: float
    position_observer_bandwidth: float
    attitude_observer_bandwidth: float
    model: Optional[QuadParams]
    @property
    def kind(self) -> str: ...
    def replace(self, **changes: Any) -> "Controller": ...
    def to_dict(self) -> Dict[str, Any]: ...

PresetName = Literal["robust", "nominal", "crazyflie_robust", "crazyflie_nominal", "paper_flight_robust",
                     "crazyflie_flight_robust"]
PRESETS: Tuple[str, ...]
DEFAULT_PRESET: str
def default_controller(kind: LawName = "gftsmc", preset: PresetName = "paper_flight_robust") -> Controller: ...
def mellinger_firmware(variant: str = "cf2x_L250") -> Controller:
    """The Crazyflie firmware's Mellinger controller of a variant (docs/theory.md#mellinger)."""

class FlightController:
    def __init__(self, controller: Controller, model: Optional[QuadParams] = ...) -> None: ...
    def update(self, x: npt.ArrayLike, reference: Dict[str, Any], dt: float, omega_r: Optional[float] = ...) -> Dict[str, Any]: ...
    def update_flight(self, position: npt.ArrayLike, velocity: npt.ArrayLike, quaternion: npt.ArrayLike, body_rates: npt.ArrayLike,
                      reference: Dict[str, Any], dt: float, max_pitch: float = ...) -> Dict[str, Any]: ...
    def measure_rotor_speeds(self, omega: npt.ArrayLike) -> None: ...
    def reset(self) -> None: ...
    @property
    def updates(self) -> int: ...
    @property
    def model(self) -> QuadParams: ...

class Actuators:
    def __init__(self, *, model: Literal["ideal", "rotors"] = ..., omega_min: float = ..., omega_max: float = ...,
                 motor_time_constant: float = ..., mixer: Literal["clip", "prioritized"] = ...) -> None: ...
    model: str
    omega_min: float
    omega_max: float
    motor_time_constant: float
    mixer: str
    @staticmethod
    def crazyflie(variant: str = "cf2x_L250") -> "Actuators":
        """A Crazyflie 2.x variant's motors (docs/theory.md#crazyflie); one of CRAZYFLIE_VARIANTS."""
    def replace(self, **changes: Any) -> "Actuators": ...
    def to_dict(self) -> Dict[str, Any]: ...

class Disturbance:
    def __init__(self, *, enabled: bool = ..., t_on: float = ..., t_off: float = ..., steady_position: Gain = ...,
                 sigma_position: float = ..., steady_attitude: Gain = ..., sigma_attitude: float = ...,
                 sample_time: float = ..., seed: int = ...) -> None: ...
    enabled: bool
    t_on: float
    t_off: float
    steady_position: Vec
    sigma_position: float
    steady_attitude: Vec
    sigma_attitude: float
    sample_time: float
    seed: int
    def evaluate(self, t: float) -> Vec: ...
    def replace(self, **changes: Any) -> "Disturbance": ...
    def to_dict(self) -> Dict[str, Any]: ...

def gaussian_sample(seed: int, stream: int, k: int) -> float: ...

class Reference:
    def __init__(self, *, kind: Literal["spiral", "hover", "circle", "lemniscate", "sampled"] = ...,
                 amplitude: float = ..., angular_rate: float = ..., climb_rate: float = ..., center: Gain = ...,
                 yaw: float = ..., times: npt.ArrayLike = ..., positions: npt.ArrayLike = ...,
                 yaw_samples: Optional[npt.ArrayLike] = ...) -> None: ...
    kind: str
    amplitude: float
    angular_rate: float
    climb_rate: float
    center: Vec
    yaw: float
    times: Vec
    positions: Vec
    yaw_samples: Vec
    def evaluate(self, t: float) -> Dict[str, Any]: ...
    def replace(self, **changes: Any) -> "Reference": ...
    def to_dict(self) -> Dict[str, Any]: ...

class MetricSettings:
    def __init__(self, *, tol_position: float = ..., tol_yaw: float = ..., error_window_start: float = ...,
                 error_window_end: float = ..., variation_window_start: float = ...,
                 variation_window_end: float = ..., chatter_frequency: float = ...) -> None: ...
    tol_position: float
    tol_yaw: float
    error_window_start: float
    error_window_end: float
    variation_window_start: float
    variation_window_end: float
    chatter_frequency: float
    def replace(self, **changes: Any) -> "MetricSettings": ...
    def to_dict(self) -> Dict[str, Any]: ...

class DivergenceBounds:
    def __init__(self, *, max_position: float = ..., max_speed: float = ..., max_tilt: float = ...,
                 max_rate: float = ...) -> None: ...
    max_position: float
    max_speed: float
    max_tilt: float
    max_rate: float
    def replace(self, **changes: Any) -> "DivergenceBounds": ...
    def to_dict(self) -> Dict[str, Any]: ...

class Wind:
    def __init__(self, *, steady: Gain = ..., turbulence: Union[str, float] = ..., altitude: float = ...,
                 airspeed_floor: float = ..., sample_time: float = ..., seed: int = ..., gust: bool = ...,
                 gust_amplitude: Gain = ..., gust_length: float = ..., gust_start: float = ..., gust_speed: float = ...) -> None: ...
    steady: Vec
    turbulence: Union[str, float]
    altitude: float
    airspeed_floor: float
    sample_time: float
    seed: int
    gust: bool
    gust_amplitude: Vec
    gust_length: float
    gust_start: float
    gust_speed: float
    def velocity(self, t: npt.ArrayLike, speed: float = 0.0) -> Vec: ...
    def replace(self, **changes: Any) -> "Wind": ...
    def to_dict(self) -> Dict[str, Any]: ...

class Imu:
    def __init__(self, *, rate: float = ..., gyro_noise_density: float = ..., gyro_bias_random_walk: float = ...,
                 gyro_turn_on_bias: float = ..., gyro_range: float = ..., accel_noise_density: float = ...,
                 accel_bias_random_walk: float = ..., accel_turn_on_bias: float = ..., accel_range: float = ...) -> None: ...
    rate: float
    gyro_noise_density: float
    gyro_bias_random_walk: float
    gyro_turn_on_bias: float
    gyro_range: float
    accel_noise_density: float
    accel_bias_random_walk: float
    accel_turn_on_bias: float
    accel_range: float
    @staticmethod
    def bmi088() -> "Imu": ...
    @staticmethod
    def icm42688p() -> "Imu": ...
    def replace(self, **changes: Any) -> "Imu": ...
    def to_dict(self) -> Dict[str, Any]: ...

class PositionSensor:
    def __init__(self, *, kind: Literal["none", "motion_capture", "gnss"] = ..., rate: float = ..., latency: float = ...,
                 position_noise: float = ..., velocity_noise: float = ..., attitude_noise: float = ...,
                 attitude: bool = ...) -> None: ...
    kind: str
    rate: float
    latency: float
    position_noise: float
    velocity_noise: float
    attitude_noise: float
    attitude: bool
    @staticmethod
    def motion_capture() -> "PositionSensor": ...
    @staticmethod
    def gnss() -> "PositionSensor": ...
    @staticmethod
    def gnss_rtk() -> "PositionSensor": ...
    def replace(self, **changes: Any) -> "PositionSensor": ...
    def to_dict(self) -> Dict[str, Any]: ...

class Estimator:
    def __init__(self, *, kind: Literal["truth", "eskf"] = ..., initial_position_sigma: float = ...,
                 initial_velocity_sigma: float = ..., initial_attitude_sigma: float = ..., gate: float = ...,
                 max_refused_time: float = ...) -> None: ...
    kind: str
    initial_position_sigma: float
    initial_velocity_sigma: float
    initial_attitude_sigma: float
    gate: float
    max_refused_time: float
    def replace(self, **changes: Any) -> "Estimator": ...
    def to_dict(self) -> Dict[str, Any]: ...

class FlightStack:
    def __init__(self, *, position_rate: float = ..., attitude_rate: float = ..., computation_delay: float = ...,
                 imu: Imu = ..., position_sensor: PositionSensor = ..., estimator: Estimator = ..., seed: int = ...) -> None: ...
    position_rate: float
    attitude_rate: float
    computation_delay: float
    imu: Imu
    position_sensor: PositionSensor
    estimator: Estimator
    seed: int
    @staticmethod
    def preset(name: Literal["ideal", "crazyflie", "px4", "px4_rtk"]) -> "FlightStack": ...
    @staticmethod
    def presets() -> List[str]: ...
    @property
    def ideal_loop(self) -> bool: ...
    @property
    def estimated(self) -> bool: ...
    def replace(self, **changes: Any) -> "FlightStack": ...
    def to_dict(self) -> Dict[str, Any]: ...

class Sensors:
    def __init__(self, stack: FlightStack, dt: float = ..., plant: PlantName = ..., gravity: float = ...) -> None: ...
    def start(self, state: npt.ArrayLike) -> None: ...
    def imu(self, tick: int, state: npt.ArrayLike) -> Tuple[Vec, Vec]: ...
    def position(self, tick: int, state: npt.ArrayLike) -> Dict[str, Vec]: ...
    def initial_estimate(self, state: npt.ArrayLike) -> Dict[str, Vec]: ...
    @property
    def gyro_bias(self) -> Vec: ...
    @property
    def accel_bias(self) -> Vec: ...

class StateEstimator:
    def __init__(self, stack: FlightStack, position: npt.ArrayLike = ..., velocity: npt.ArrayLike = ...,
                 quaternion: npt.ArrayLike = ..., gravity: float = ...) -> None: ...
    def imu(self, gyro: npt.ArrayLike, accel: npt.ArrayLike) -> int: ...
    def fuse(self, position: npt.ArrayLike, velocity: Optional[npt.ArrayLike] = ...,
             quaternion: Optional[npt.ArrayLike] = ...) -> float: ...
    def present(self) -> Dict[str, Any]: ...
    @property
    def horizon(self) -> Dict[str, Any]: ...
    @property
    def refused_too_long(self) -> bool: ...

class Scenario:
    def __init__(self, *, vehicle: QuadParams = ..., plant: PlantName = ..., actuators: Actuators = ...,
                 reference: Reference = ..., disturbance: Disturbance = ..., wind: Wind = ..., dt: float = ..., duration: float = ...,
                 control_every: int = ..., stack: Union[FlightStack, str] = ..., initial_state: npt.ArrayLike = ...,
                 metrics: MetricSettings = ..., bounds: DivergenceBounds = ...) -> None: ...
    vehicle: QuadParams
    plant: str
    actuators: Actuators
    reference: Reference
    disturbance: Disturbance
    wind: Wind
    dt: float
    duration: float
    control_every: int
    stack: FlightStack
    initial_state: Vec
    metrics: MetricSettings
    bounds: DivergenceBounds
    @staticmethod
    def paper() -> "Scenario": ...
    @property
    def steps(self) -> int: ...
    def replace(self, **changes: Any) -> "Scenario": ...
    def to_dict(self) -> Dict[str, Any]: ...

def mix(U: npt.ArrayLike, params: QuadParams) -> Vec: ...
def unmix(omega: npt.ArrayLike, params: QuadParams) -> Vec: ...
def rotor_speeds(U: npt.ArrayLike, params: QuadParams, actuators: Actuators) -> Tuple[Vec, bool]: ...
def omega_r(omega: npt.ArrayLike, layout: Literal["plus", "x"] = ...) -> float: ...
def plant_derivative(state: npt.ArrayLike, U: npt.ArrayLike, omega_r: float, disturbance: npt.ArrayLike,
                     params: QuadParams, model: PlantName = "paper", air: Optional[npt.ArrayLike] = None) -> Vec: ...
def plant_step(state: npt.ArrayLike, U: npt.ArrayLike, omega_r: float, disturbance: npt.ArrayLike, params: QuadParams,
               model: PlantName = "paper", dt: float = 1e-4, air: Optional[npt.ArrayLike] = None) -> Vec: ...
def dryden_scales(altitude: float, wind_speed_6m: Union[float, str] = "light") -> Dict[str, Vec]: ...
def turbulence_sample(duration: float, dt: float, altitude: float = 5.0, wind_speed_6m: Union[float, str] = "light",
                      airspeed: float = 5.0, seed: int = 0, airspeed_floor: float = 1.0) -> Tuple[Vec, Vec]: ...
def gust_sample(t: npt.ArrayLike, amplitude: npt.ArrayLike, length: float = 10.0, start: float = 5.0,
                speed: float = 5.0) -> Vec: ...
def euler_rates(eta: npt.ArrayLike, body_rate: npt.ArrayLike) -> Vec: ...
def _simulate(scenario: Scenario, controller: Controller, log_every: int = 1, engine: str = "auto") -> Dict[str, Any]: ...
def _run_batch(scenarios: Sequence[Scenario], controllers: Sequence[Controller], workers: int = 1,
               progress: Optional[Any] = None, engine: str = "auto") -> list: ...
def engines() -> List[Dict[str, Any]]:
    """Study engines: 'scalar' and each SIMD batch path, with its width, whether it runs here and why not."""
def engine(requested: str = "auto", single_run: bool = False) -> str:
    """The engine a study with engine=`requested` uses here ('auto' honours QUADSMC_SIMD)."""

def quaternion_from_euler(phi: float, theta: float, psi: float) -> Vec: ...
def controller_state(position: npt.ArrayLike, velocity: npt.ArrayLike, quaternion: npt.ArrayLike,
                     body_rates: npt.ArrayLike, max_pitch: float = ...) -> np.ndarray: ...
