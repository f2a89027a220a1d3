"""Parameters of scripts/bringup (config/bringup.yaml), ROS-free."""

from __future__ import annotations

from dataclasses import dataclass, field

from adaptive_guide.navigation.places import GoalPickParams
from adaptive_guide.params import param
from adaptive_guide.robot_description import PACKAGE_ROOT

CONFIG_PATH = PACKAGE_ROOT / "config" / "bringup.yaml"
CONDITIONS = ("adaptive", "baseline")
HUMAN_POSE_SOURCES = ("legs_tracker", "ground_truth")
PLANNER_NODE = "obstacle_avoidance"
PLANNER_REFERENCE = "reference"


@dataclass(frozen=True)
class RandomPatrolParams:
    """``random_patrol`` of config/bringup.yaml (``--patrol random``, bringup/patrol.py)."""

    picker: GoalPickParams = field(default_factory=GoalPickParams)
    # a goal's budget (sim): this plus its planned path at this mean speed [s], [m/s]
    goal_base_time_s: float = param(60.0, lo=0.0, hi=3600.0)
    goal_min_speed_mps: float = param(0.15, lo=0.0, lo_open=True, hi=5.0)


@dataclass(frozen=True)
class BringupParams:
    """config/bringup.yaml (some keys are scripts/bringup options too). The goal region's radii
    are not here: both lanes read them from config/goal_region.yaml
    (:func:`adaptive_guide.evaluation.judge.load_goal_region`)."""

    scenario: str = "corridor_two_turns"
    subject_id: int = param(1, lo=0, hi=12)
    seed: int = param(0, lo=0)
    condition: str = "adaptive"
    # obstacle_avoidance | reference | path of a CSV/YAML targets file
    planner: str = PLANNER_NODE
    human_pose_source: str = "legs_tracker"
    # nodes/safety_supervisor in the graph (issue 12), virtual_torques then requires its limit
    safety_supervisor: bool = False
    real_time_factor: float = param(1.0, lo=0.0, hi=100.0)
    timeout_s: float = param(180.0, lo=0.0, lo_open=True)  # sim time after the goal
    wall_timeout_s: float = param(900.0, lo=0.0, lo_open=True)
    startup_timeout_s: float = param(60.0, lo=0.0, lo_open=True)
    record_bag: bool = True
    bag_topics: list[str] = param(["/odom"])
    sample_rate_hz: float = param(20.0, lo=1.0, hi=1000.0)
    person_radius_m: float = param(0.22, lo=0.0, hi=1.0)
    arm_radius_m: float = param(0.05, lo=0.0, hi=0.5)
    # a scenario without config/maps/<name>.yaml: publish its own static map (walls, boxes;
    # written into the run folder); false: the planner's lasers-only window around the start
    scenario_map: bool = True
    contact_m: float = param(0.0, lo=-1.0, hi=1.0)
    death_watch_s: float = param(3.0, lo=0.0, hi=60.0)
    stopped_speed_mps: float = param(0.02, lo=0.0, lo_open=True)
    resource_period_s: float = param(5.0, lo=0.1, hi=600.0)
    stop_timeout_s: float = param(5.0, lo=0.1, hi=60.0)
    # --patrol random: how many goals (--goals) and how they are picked and timed
    patrol_goals: int = param(10, lo=1, hi=10000)
    # "" = every socket of the graph on loopback (127.0.0.1); an address = the graph advertises
    # and listens on that network interface (--ros-ip)
    ros_ip: str = ""
    random_patrol: RandomPatrolParams = field(default_factory=RandomPatrolParams)

    def __post_init__(self) -> None:
        if self.condition not in CONDITIONS:
            raise ValueError(f"condition must be one of {CONDITIONS}, got {self.condition!r}")
        if self.human_pose_source not in HUMAN_POSE_SOURCES:
            raise ValueError(
                f"human_pose_source must be one of {HUMAN_POSE_SOURCES}, "
                f"got {self.human_pose_source!r}"
            )
        if not self.planner:
            raise ValueError("planner must be obstacle_avoidance, reference or a targets file")

    @property
    def uses_planner_node(self) -> bool:
        return self.planner == PLANNER_NODE
