"""Parameters of the emulator (config/emulator.yaml), one frozen dataclass per concern.

Values of the real hardware are documented in docs/emulator.md with their sources; every value
here is a default that config/emulator.yaml restates.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from adaptive_guide.params import param


@dataclass(frozen=True)
class BaseParams:
    """Omnidirectional base (SUMMIT-XL STEEL class, mecanum wheels), velocity-controlled."""

    # data sheet max 1.5 m/s (3 m/s^2 class accelerations); guidance-appropriate limit
    max_linear_speed_mps: float = param(1.0, lo=0.0, hi=3.0, lo_open=True)
    max_angular_speed_radps: float = param(1.5, lo=0.0, hi=5.0, lo_open=True)
    max_linear_accel_mps2: float = param(1.0, lo=0.0, hi=10.0, lo_open=True)
    max_angular_accel_radps2: float = param(2.0, lo=0.0, hi=20.0, lo_open=True)
    # braking (the commanded speed below the actual): drivers brake harder than they speed up;
    # 2 m/s^2 leaves room for base_admittance's bounded safety stop (1.5 m/s^2)
    max_linear_decel_mps2: float = param(2.0, lo=0.0, hi=10.0, lo_open=True)
    # deceleration used after a command timeout (a driver's "soft stop")
    timeout_decel_mps2: float = param(1.5, lo=0.0, hi=10.0, lo_open=True)
    timeout_angular_decel_radps2: float = param(3.0, lo=0.0, hi=30.0, lo_open=True)
    cmd_timeout_s: float = param(0.2, lo=0.0, hi=10.0, lo_open=True)


@dataclass(frozen=True)
class LidarParams:
    """A 2D safety laser scanner (SICK S300 / microScan3 class)."""

    fov_deg: float = param(270.0, lo=1.0, hi=360.0)
    resolution_deg: float = param(0.5, lo=0.05, hi=10.0)
    range_min_m: float = param(0.05, lo=0.0, hi=1.0)
    range_max_m: float = param(30.0, lo=0.5, hi=100.0)
    rate_hz: float = param(25.0, lo=1.0, hi=100.0)
    noise_sigma_m: float = param(0.015, lo=0.0, hi=0.2)
    dropout_prob: float = param(0.005, lo=0.0, hi=0.5)
    # in a world with a map (thousands of boxes): rays go to this range [m] first and only
    # those that hit nothing on from there to range_max_m, because Bullet walks a mesh's BVH
    # along the whole ray whatever it hits first (Willow scan 3.5 -> 1.8 ms); 0 = one pass.
    # Worlds of walls and boxes are always cast in one pass
    map_near_pass_m: float = param(8.0, lo=0.0, hi=100.0)


@dataclass(frozen=True)
class ArmParams:
    """The torque-controlled arm (Franka Panda class) in the 1 kHz loop."""

    controller_config: str = "config/cartesian_impedance_controller.yaml"
    # a Franka adds gravity compensation itself; the controller's torques exclude it
    gravity_compensation: bool = True
    # viscous joint friction [Nm s/rad] of the emulated joints (Panda: ~0.1-0.5 identified)
    joint_damping_nms_per_rad: float = param(0.1, lo=0.0, hi=10.0)
    # where the impedance tuning measures the equilibrium's motion a_x (eq. 6): "odom" (the
    # world, where the guided path lives; the arm base moves with the robot) or "arm_link0"
    # (the controller's own frame, as on a fixed arm)
    motion_axes_frame: str = "odom"

    def __post_init__(self) -> None:
        if self.motion_axes_frame not in ("odom", "arm_link0"):
            raise ValueError("motion_axes_frame must be 'odom' or 'arm_link0'")


@dataclass(frozen=True)
class RatesParams:
    """Publication rates of the node [Hz] (physics always runs at physics_rate_hz)."""

    physics_rate_hz: float = param(1000.0, lo=100.0, hi=5000.0)
    clock_rate_hz: float = param(100.0, lo=1.0, hi=1000.0)
    odom_rate_hz: float = param(50.0, lo=1.0, hi=1000.0)
    joint_states_rate_hz: float = param(50.0, lo=1.0, hi=1000.0)
    ee_rate_hz: float = param(100.0, lo=1.0, hi=1000.0)
    ground_truth_rate_hz: float = param(50.0, lo=1.0, hi=1000.0)

    def publication_rates_hz(self) -> dict[str, float]:
        """The node's outputs and their rates [Hz], for :class:`~.schedule.Schedule`."""
        return {
            "clock": self.clock_rate_hz,
            "odom": self.odom_rate_hz,
            "joints": self.joint_states_rate_hz,
            "ee": self.ee_rate_hz,
            "truth": self.ground_truth_rate_hz,
        }


@dataclass(frozen=True)
class EventParams:
    """How the scenario's fault events (``events:``) play out (docs/emulator.md)."""

    # the node starts the at_s clock at the first /move_base_simple/goal it hears (the walk's
    # start, as the bringup's fault injection counts); false: at the emulator's start. The
    # in-process Emulator always counts from its start.
    clock_starts_at_goal: bool = True
    # regrasp: the hand takes the handle once it is this close to the relaxed hand point [m]
    # (a forearm's length of groping around where the hand would rest)
    regrasp_reach_m: float = param(0.3, lo=0.0, hi=2.0, lo_open=True)
    # ... and walks toward a handle farther than that but within regrasp_search_m [m], at
    # regrasp_speed_mps (a careful blind walk toward where the handle was / the robot waits)
    regrasp_search_m: float = param(1.5, lo=0.0, hi=10.0)
    regrasp_speed_mps: float = param(0.3, lo=0.0, hi=1.5)
    # step_aside: the side step's top speed [m/s] (a deliberate sidestep, ~ half a walk)
    step_aside_speed_mps: float = param(0.4, lo=0.0, hi=2.0, lo_open=True)
    # a person who stands (stop_walking, or let go and stands) braces with a ground force of
    # up to this times the body weight (walker.py "Stance"): horizontal pulls below it do not
    # move them; pull perturbations of standing adults are answered by a step from about 0.1-0.2
    # body weight on
    stance_brace_per_weight: float = param(0.15, lo=0.0, hi=1.0)


@dataclass(frozen=True)
class EmulatorParams:
    """config/emulator.yaml."""

    scenario: str = "config/scenarios/open_lab.yaml"  # relative to the package root
    subject_id: int = param(1, lo=0, hi=12)  # 1..12; 0 = no walker
    seed: int = param(0, lo=0)
    real_time_factor: float = param(1.0, lo=0.0, hi=100.0)  # 1 = wall time, 0 = flat out
    walker_holds_handle: bool = True
    # tf of the robot's own frames: static base_link -> arm_link0, front_laser, rear_laser
    # (their URDF poses, composed) and arm_link0 -> ee_link with every ee_pose (ee_rate_hz), as
    # an arm driver's EE frame. False where robot_state_publisher runs (the bringup,
    # launch/guide.launch): it publishes every link from the URDF and /joint_states (ee_link
    # under arm_link8, the lasers under base_body), and a tf frame must have one parent.
    # odom -> base_link is the emulator's either way.
    publish_robot_tf: bool = True
    base: BaseParams = field(default_factory=BaseParams)
    lidar: LidarParams = field(default_factory=LidarParams)
    arm: ArmParams = field(default_factory=ArmParams)
    rates: RatesParams = field(default_factory=RatesParams)
    events: EventParams = field(default_factory=EventParams)
