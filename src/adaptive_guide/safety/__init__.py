"""The safety supervisor's ROS-free core (issue 12): checks with a policy (slow or stop),
hysteresis and a release condition, and the rate-bounded α_B limit that virtual_torques applies
(α_B <= limit, paper eqs. 22-24). ``nodes/safety_supervisor`` is its rospy shell; docs/safety.md
describes the checks, the ramp and the measured stop."""

from adaptive_guide.safety.checks import AlphaLimitRamp, CheckStatus, Hysteresis, Level
from adaptive_guide.safety.params import CheckParams, SafetySupervisorParams, SourceParams
from adaptive_guide.safety.supervisor import SafetyOutput, SafetySupervisor

__all__ = [
    "AlphaLimitRamp",
    "CheckParams",
    "CheckStatus",
    "Hysteresis",
    "Level",
    "SafetyOutput",
    "SafetySupervisor",
    "SafetySupervisorParams",
    "SourceParams",
]
