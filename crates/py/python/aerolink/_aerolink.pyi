"""Type stubs of the native module aerolink._aerolink (re-exported by aerolink.dragon,
aerolink.rvm and aerolink.sim). Units SI; arrays float64."""

from os import PathLike
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
F64Array = npt.NDArray[np.float64]
_Path = Union[str, "PathLike[str]"]

# --------------------------------------------------------------------------- aerolink.dragon

class Kinematics:
    """Forward kinematics of one pose (q, phi, theta) in the CoG frame (Sec. 2.1, App. B)."""

    total_mass: float
    """m_Sigma [kg]."""
    cog: F64Array
    """Composite CoG in the root link frame {L_1} [m], (3,)."""
    cog_rotation: F64Array
    """{L_1}R_{CoG}, (3, 3)."""
    inertia: F64Array
    """I_Sigma about the CoG in CoG axes [kg m^2] (eq. 127), (3, 3)."""
    rotor_positions: F64Array
    """p_Fi relative to the CoG [m], (N, 3)."""
    thrust_directions: F64Array
    """u_i (eq. 1), (N, 3)."""
    thrust_torques: F64Array
    """v_i = p_Fi x u_i (eq. 2) [m], (N, 3)."""
    link_rotations: F64Array
    """{CoG}R_{L_i}, (N, 3, 3)."""
    wrench_matrix: F64Array
    """Q(theta, phi) (eq. 4), (6, N): w = Q lambda (eq. 3)."""
    q: F64Array
    phi: F64Array
    theta: F64Array

class Allocation:
    """Thrusts and gimbal angles from an allocation (eq. 31-32 or 45-76) with diagnostics."""

    lambda_: F64Array
    """Thrusts lambda [N], (N,)."""
    phi: F64Array
    """Gimbal roll angles [rad], (N,)."""
    theta: F64Array
    """Gimbal pitch angles [rad], (N,)."""
    residual: float
    """||w - Q(theta, phi) lambda|| [N, N m]."""
    truncated_residual: float
    kkt_residual: float
    iterations: int
    status: str
    """'converged', 'saturated', 'large_thrust_avoidance' or 'not_converged'."""
    singularity_avoidance: bool
    roll_offset: float
    tau_min_fixed_phi: float
    f_min_fixed_phi: float
    sr_damping: Optional[float]

class Feasibility:
    """f_min, tau_min (eq. 5-10) and with phi fixed f'_min, tau'_min (eq. 77-81)."""

    f_min: float
    tau_min: float
    f_min_fixed_phi: float
    tau_min_fixed_phi: float
    phi: F64Array

class ContactForce:
    """Maximum grasp contact force (eq. 98-102), with thrust and with joint torque alone."""

    f_c: float
    f_c_joint_only: float
    tau_q: F64Array
    tau_q_joint_only: F64Array
    f_in: F64Array
    """Internal forces per rotor, CoG frame [N], (N, 3)."""
    rotor_positions: F64Array
    contact_joint_torque: F64Array
    """g = J_c^T n_c [m] (eq. 98-99)."""
    contact_points: F64Array
    contact_normal: F64Array
    width: float
    status: str
    gap: float

class Wrenches:
    """Desired wrenches of the pose controller (eq. 30, 44) in the CoG frame [N, N m]."""

    full: F64Array
    truncated: F64Array
    position_error: F64Array
    attitude_error: F64Array
    saturated: bool

class Step:
    """Output of one full control step."""

    lambda_: F64Array
    phi: F64Array
    theta: F64Array
    wrenches: Wrenches
    residual: float
    status: str
    cog_position: F64Array
    thrust_gap: float
    large_thrust_engaged: bool

class Robot:
    """A DRAGON-type robot model of 2..8 links."""

    @staticmethod
    def quad() -> Robot:
        """The quad DRAGON of the paper."""
    @staticmethod
    def from_file(path: _Path) -> Robot:
        """A robot from a TOML description file (see models/dragon_quad.toml) or a URDF (.urdf)."""
    @staticmethod
    def from_toml(text: str) -> Robot: ...
    def to_mjcf(self, name: str = "robot") -> str:
        """The model as MuJoCo MJCF text."""
    def to_urdf(self, name: str = "robot") -> tuple[str, str]:
        """The model as (URDF text, mapping TOML text)."""
    @property
    def links(self) -> int: ...
    @property
    def joint_count(self) -> int: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def gravity(self) -> float: ...
    @property
    def thrust_limits(self) -> F64Array: ...
    def gravity_wrench(self, attitude: Optional[ArrayLike] = None) -> F64Array: ...
    def kinematics(
        self, q: ArrayLike, phi: Optional[ArrayLike] = None, theta: Optional[ArrayLike] = None
    ) -> Kinematics:
        """Forward kinematics: CoG, I_Sigma (eq. 127), rotor positions, u_i, v_i, Q (eq. 1-4)."""
    def allocate(
        self,
        q: ArrayLike,
        wrench: ArrayLike,
        method: str = "two-stage",
        truncated: Optional[ArrayLike] = None,
        singularity_avoidance: bool = True,
        large_thrust_avoidance: bool = False,
        phi0: Optional[ArrayLike] = None,
        theta0: Optional[ArrayLike] = None,
    ) -> Allocation:
        """Allocate a CoG-frame wrench: 'two-stage' (eq. 45-69), 'paper' (eq. 60-63) or
        'conventional' (eq. 31-32)."""
    def hover(
        self, q: ArrayLike, attitude: Optional[ArrayLike] = None, method: str = "two-stage"
    ) -> Allocation: ...
    def feasibility(
        self, q: ArrayLike, phi: Optional[ArrayLike] = None, attitude: Optional[ArrayLike] = None
    ) -> Feasibility:
        """f_min, tau_min (eq. 5-10) and with phi fixed (eq. 77-81)."""
    def max_contact_force(
        self,
        q: Optional[ArrayLike] = None,
        width: float = 0.1,
        *,
        thrust_max: float = 10.0,
        torque_max: float = 7.0,
        torque_min: float = 0.0,
    ) -> ContactForce:
        """Maximum grasp contact force (eq. 98-102)."""
    def servo_region(
        self,
        q: ArrayLike,
        omega_n: List[float],
        roll_inertia: float,
        attitude: Optional[ArrayLike] = None,
        zeta: Optional[List[float]] = None,
    ) -> Dict[str, Any]:
        """Largest unstable zeta per omega_n by App. C-D (eq38, d_conv, d_conv_sampled, eq163,
        eq163_sampled) for the roll inertia I_phi; with zeta, the critical I_phi of eq. 38."""

class PoseController:
    """Conventional (eq. 23-30) or splitted (eq. 40-44) pose control of the CoG."""

    def __init__(
        self,
        mode: str = "splitted",
        *,
        kf_p: Optional[ArrayLike] = None,
        kf_i: Optional[ArrayLike] = None,
        kf_d: Optional[ArrayLike] = None,
        ktau_p: Optional[ArrayLike] = None,
        ktau_i: Optional[ArrayLike] = None,
        ktau_d: Optional[ArrayLike] = None,
        limits: str = "dragon",
    ) -> None: ...
    def update(
        self,
        mass: float,
        inertia: ArrayLike,
        position: ArrayLike,
        velocity: ArrayLike,
        attitude: ArrayLike,
        angular_velocity: ArrayLike,
        dt: float,
        *,
        gravity: float = 9.80665,
        position_des: Optional[ArrayLike] = None,
        velocity_des: Optional[ArrayLike] = None,
        attitude_des: Optional[ArrayLike] = None,
        angular_velocity_des: Optional[ArrayLike] = None,
        external_force_world: Optional[ArrayLike] = None,
        external_torque_cog: Optional[ArrayLike] = None,
    ) -> Wrenches: ...
    def reset(self) -> None: ...
    @property
    def position_integral(self) -> F64Array: ...
    @property
    def attitude_integral(self) -> F64Array: ...

class FlightController:
    """The full control step (kinematics -> pose control -> allocation) with its state."""

    def __init__(self, robot: Robot, method: str = "proposed", *, large_thrust_avoidance: bool = False) -> None: ...
    def step(
        self,
        root_position: ArrayLike,
        root_velocity: ArrayLike,
        root_attitude: ArrayLike,
        root_angular_velocity: ArrayLike,
        q: ArrayLike,
        phi: ArrayLike,
        theta: ArrayLike,
        dt: float,
        *,
        position_des: Optional[ArrayLike] = None,
        velocity_des: Optional[ArrayLike] = None,
        attitude_des: Optional[ArrayLike] = None,
        angular_velocity_des: Optional[ArrayLike] = None,
    ) -> Step: ...
    def step_into(self, inputs: F64Array, outputs: F64Array) -> None: ...
    def input_layout(self) -> dict[str, tuple[int, int]]: ...
    def output_layout(self) -> dict[str, tuple[int, int]]: ...
    STATUS_NAMES: list[str]
    def reset(self) -> None: ...

def fig6c_attitude() -> F64Array: ...
def rpy_rotation(roll: float, pitch: float, yaw: float) -> F64Array: ...
def normal_form() -> F64Array: ...

# ------------------------------------------------------------------------------ aerolink.rvm

class Modes:
    """Modal model (Sec. III-A, eq. 5-11)."""

    omega: F64Array
    frequencies_hz: F64Array
    beta_l: F64Array
    zeta: F64Array
    phi_at_modules: F64Array
    dphi_at_modules: F64Array
    phi_tip: F64Array
    rank: int | None
    states: int
    controllable: bool | None
    placing: bool | None
    tilting: bool | None
    mode_independency: bool | None

class Lqr:
    gain: F64Array
    p: F64Array
    residual: float
    closed_loop_eigenvalues: npt.NDArray[np.complex128]

class Feedforward:
    thrusts: F64Array
    delta_e: F64Array
    tip_before: float
    tip_after: float

class Placement:
    positions: F64Array
    value: float
    grid_positions: F64Array
    grid_value: float
    evaluated: int
    failed: int

class ModuleDesign:
    r: F64Array
    u: F64Array
    objective: float
    airflow_distance: float
    max_residual: float
    sampled_best: float
    sampled_feasible: int
    starts_converged: int

class Bar:
    """A clamped flexible bar with RVMs."""

    def __init__(
        self,
        length: float = 2.0,
        youngs_modulus: float = 70e9,
        density: float = 2700.0,
        width: float = 0.040,
        thickness: float = 0.003,
        *,
        modes: int = 2,
        damping_ratio: Optional[float] = None,
        rayleigh_alpha: Optional[float] = None,
        rayleigh_beta: Optional[float] = None,
        max_position: Optional[float] = None,
        modules: Optional[ArrayLike] = None,
    ) -> None: ...
    @staticmethod
    def paper_default() -> Bar: ...
    @staticmethod
    def from_file(path: _Path) -> Bar: ...
    def with_modules(self, modules: ArrayLike) -> Bar: ...
    @property
    def length(self) -> float: ...
    @property
    def flexural_rigidity(self) -> float: ...
    @property
    def mass_per_length(self) -> float: ...
    @property
    def mode_count(self) -> int: ...
    @property
    def max_position(self) -> float: ...
    @property
    def modules(self) -> F64Array: ...
    def modes(self, n: Optional[int] = None) -> Modes: ...
    def state_space(
        self, coordinates: str = "state", modes: Optional[int] = None
    ) -> Tuple[F64Array, F64Array]: ...
    def gramian(
        self, coordinates: str = "state", kind: str = "exact", modes: Optional[int] = None
    ) -> F64Array: ...
    def placement_grid(self, step: float = 0.005, max_position: Optional[float] = None) -> F64Array: ...
    def placement_map(
        self,
        count: int = 2,
        metric: str = "det",
        step: float = 0.005,
        *,
        gramian: str = "exact",
        coordinates: str = "state",
        max_position: Optional[float] = None,
        threads: int = 0,
    ) -> F64Array: ...
    def place(
        self,
        count: int = 2,
        metric: str = "det",
        step: float = 0.005,
        *,
        gramian: str = "exact",
        coordinates: str = "state",
        max_position: Optional[float] = None,
        threads: int = 0,
    ) -> Placement: ...
    def lqr(self, q: Optional[ArrayLike] = None, r: Optional[ArrayLike] = None) -> Lqr: ...
    def feedforward(self, angle: float = 0.0, gravity: float = 9.80665) -> Feedforward: ...

def design_module(
    r_max: float = 0.15,
    gamma: float = 0.016,
    d_aero: float = 0.13,
    *,
    starts: int = 24,
    check_samples: int = 10,
    seed: Optional[int] = None,
) -> ModuleDesign: ...

# ------------------------------------------------------------------------------ aerolink.sim

class SimResult:
    """Metrics and time series (at the control rate) of a simulated flight."""

    scenario: str
    controller: str
    outcome: str
    diverged: Optional[float]
    rms_e_r: F64Array
    rms_e_rot: F64Array
    gimbal_rate_rms: float
    gyro_band_power: F64Array
    max_thrust: float
    saturation_time: float
    max_position_error: float
    sim_time: float
    wall_time: float
    time: F64Array
    gyro: F64Array
    angular_velocity: F64Array
    phi: F64Array
    theta: F64Array
    phi_command: F64Array
    theta_command: F64Array
    thrust: F64Array
    joints: F64Array
    cog_position: F64Array
    metrics: Dict[str, Any]

def run(
    scenario: str,
    controller: str = "proposed",
    duration: Optional[float] = None,
    seed: int = 0,
    *,
    mcap: Optional[_Path] = None,
    servo_kp: Optional[float] = None,
    servo_kd: Optional[float] = None,
    rate: Optional[float] = None,
    large_thrust_avoidance: bool = False,
    faults: List[str] = ...,
    rotor_monitor: Optional[bool] = None,
    roll_inertia: Optional[float] = None,
    physics_dt: Optional[float] = None,
) -> SimResult: ...
def scenarios() -> List[Tuple[str, str]]: ...
def roll_inertia_range() -> Tuple[float, float, float]: ...

#: The largest ``object_mass`` [kg] of the grasp scenarios (:func:`run_manipulation`).
MAX_OBJECT_MASS: float
def run_manipulation(
    scenario: str,
    duration: Optional[float] = None,
    seed: int = 0,
    *,
    mcap: Optional[_Path] = None,
    object_mass: Optional[float] = None,
) -> Dict[str, Any]: ...
def manipulation_scenarios() -> List[Tuple[str, str]]: ...

class ScenarioRig:
    """A flight scenario of ``run`` without its physics (set-up, sensor model, actuator models,
    metrics) for another engine (``aerolink.mujoco``)."""

    def __init__(
        self,
        scenario: str,
        controller: str = "proposed",
        duration: Optional[float] = None,
        seed: int = 0,
        *,
        servo_kp: Optional[float] = None,
        servo_kd: Optional[float] = None,
        rate: Optional[float] = None,
        large_thrust_avoidance: bool = False,
    ) -> None: ...
    @property
    def scenario(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def large_thrust_avoidance(self) -> bool: ...
    @property
    def duration(self) -> float: ...
    @property
    def physics_dt(self) -> float: ...
    @property
    def control_period_steps(self) -> int: ...
    @property
    def settle_time(self) -> float: ...
    @property
    def attitude(self) -> F64Array: ...
    @property
    def cog_setpoint(self) -> F64Array: ...
    @property
    def initial_state(self) -> Dict[str, F64Array]: ...
    @property
    def push(self) -> Optional[Dict[str, Any]]: ...
    @property
    def joint_servo(self) -> Tuple[float, float, F64Array]: ...
    @property
    def divergence(self) -> Tuple[float, float]: ...
    def mjcf(self, name: str = "robot") -> str: ...
    def joint_targets(self, time: float) -> F64Array: ...
    def record(
        self,
        time: float,
        root_position: ArrayLike,
        root_attitude: ArrayLike,
        root_velocity: ArrayLike,
        root_angular_velocity: ArrayLike,
    ) -> None: ...
    def read(self, time: float, q: ArrayLike, phi: ArrayLike, theta: ArrayLike) -> Dict[str, F64Array]: ...
    def set_command(
        self,
        lambda_: ArrayLike,
        phi: ArrayLike,
        theta: ArrayLike,
        q: ArrayLike,
        thrust_gap: float = 0.0,
        large_thrust_engaged: bool = False,
    ) -> None: ...
    def actuate(
        self,
        time: float,
        q: ArrayLike,
        q_rate: ArrayLike,
        phi: ArrayLike,
        phi_rate: ArrayLike,
        theta: ArrayLike,
        theta_rate: ArrayLike,
    ) -> Tuple[F64Array, F64Array, F64Array, F64Array, F64Array, F64Array]: ...
    def sample(
        self,
        steps: int,
        cog: ArrayLike,
        root_attitude: ArrayLike,
        root_angular_velocity: ArrayLike,
        phi_rate: ArrayLike,
    ) -> None: ...
    def summary(self, outcome: str, end_time: float, wall_time: float) -> Dict[str, Any]: ...

def open_loop_hover(scenario: str = "hover", duration: float = 0.5) -> Dict[str, Any]: ...

class SetpointSender:
    """Publisher of pose setpoints on aerolink/<robot>/setpoint (iceoryx2)."""

    def __init__(self, robot: str = "quad", delivery: str = "latest") -> None: ...
    def publish(
        self,
        position: ArrayLike,
        attitude: Optional[ArrayLike] = None,
        *,
        velocity: Optional[ArrayLike] = None,
        angular_velocity: Optional[ArrayLike] = None,
        joints: Optional[ArrayLike] = None,
    ) -> int: ...
    @property
    def subscribers(self) -> int: ...
    @property
    def sequence(self) -> int: ...
    @property
    def robot(self) -> str: ...
    def cleanup_dead_nodes(self) -> int: ...

class SetpointReceiver:
    """Subscriber of pose setpoints on aerolink/<robot>/setpoint (iceoryx2)."""

    def __init__(self, robot: str = "quad") -> None: ...
    def receive(self, timeout: float = 1.0) -> Optional[Dict[str, Any]]: ...

class RvmSetpointSender:
    """Publisher of RVM setpoints on aerolink/<robot>/rvm-setpoint (iceoryx2, `serve rvm-…`)."""

    def __init__(self, robot: str = "bar", delivery: str = "latest") -> None: ...
    def publish(
        self,
        thrust_feedforward: ArrayLike,
        modal_target: Optional[ArrayLike] = None,
        *,
        gain_scale: float = 1.0,
    ) -> int: ...
    @property
    def subscribers(self) -> int: ...
    @property
    def sequence(self) -> int: ...

class RvmSetpointReceiver:
    """Subscriber of RVM setpoints on aerolink/<robot>/rvm-setpoint (iceoryx2)."""

    def __init__(self, robot: str = "bar") -> None: ...
    def receive(self, timeout: float = 1.0) -> Optional[Dict[str, Any]]: ...

