"""ros/safety_io: /diagnostics from the core's statuses and the input conversions (messages
built without a roscore)."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("diagnostic_msgs")
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped, WrenchStamped

from adaptive_guide.ros.safety_io import diagnostic_array, force_of, position_of
from adaptive_guide.safety import CheckStatus, Level


def test_one_status_per_check_with_its_level_and_reason():
    checks = (
        CheckStatus("odom", Level.STOP, "odom silent"),
        CheckStatus("tracker_coasting", Level.SLOW, "tracker coasting too long"),
        CheckStatus("hand_force", Level.OK, "ok"),
        CheckStatus("e_stop", Level.ESTOP, "e_stop engaged"),
    )
    arr = diagnostic_array(checks, None, "safety_supervisor", 0.25)
    assert [s.name for s in arr.status] == [
        "safety_supervisor: odom",
        "safety_supervisor: tracker_coasting",
        "safety_supervisor: hand_force",
        "safety_supervisor: e_stop",
    ]
    assert [s.level for s in arr.status] == [
        DiagnosticStatus.ERROR,
        DiagnosticStatus.WARN,
        DiagnosticStatus.OK,
        DiagnosticStatus.ERROR,
    ]
    assert arr.status[0].message == "odom silent"
    values = {kv.key: kv.value for kv in arr.status[1].values}
    assert values == {"action": "slow", "alpha_limit": "0.250"}


def test_conversions():
    w = WrenchStamped()
    w.wrench.force.x, w.wrench.force.z = 3.0, math.nan
    f = force_of(w)
    assert f[0] == 3.0 and math.isnan(f[2])  # kept: the core rejects it with a reason
    p = PoseStamped()
    p.pose.position.x, p.pose.position.y, p.pose.position.z = 0.6, 0.1, 0.36
    assert position_of(p) == (0.6, 0.1, 0.36)
    p.pose.position.y = math.inf
    assert position_of(p) is None
