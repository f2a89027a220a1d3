"""Messages of the safety supervisor: /diagnostics (one DiagnosticStatus per check) and the
conversions of its inputs (the hand force, the handle position)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, WrenchStamped

from adaptive_guide.safety import CheckStatus, Level

__all__ = ["LEVEL_BYTE", "diagnostic_array", "force_of", "position_of", "stamp_of"]

#: a check's level as a DiagnosticStatus level: slow is a warning, a stop an error
LEVEL_BYTE = {
    Level.OK: DiagnosticStatus.OK,
    Level.SLOW: DiagnosticStatus.WARN,
    Level.STOP: DiagnosticStatus.ERROR,
    Level.ESTOP: DiagnosticStatus.ERROR,
}


def diagnostic_array(
    checks: Sequence[CheckStatus], stamp, node: str, alpha_limit: float
) -> DiagnosticArray:
    """One status per check, named ``<node>: <check>``; the reason in ``message`` (INTERFACES);
    values: what the check asks (ok, slow, stop, estop) and the published limit."""
    arr = DiagnosticArray()
    arr.header.stamp = stamp
    for c in checks:
        st = DiagnosticStatus(
            level=LEVEL_BYTE[c.level],
            name=f"{node}: {c.name}",
            message=c.message,
            hardware_id="adaptive_guide",
        )
        st.values = [
            KeyValue("action", c.level.name.lower()),
            KeyValue("alpha_limit", f"{alpha_limit:.3f}"),
        ]
        arr.status.append(st)
    return arr


def force_of(msg: WrenchStamped) -> tuple[float, float, float]:
    """The wrench's force [N] (non-finite components kept: the core rejects them)."""
    f = msg.wrench.force
    return (f.x, f.y, f.z)


def position_of(msg: PoseStamped) -> tuple[float, float, float] | None:
    """The pose's position [m]; None when non-finite."""
    p = msg.pose.position
    xyz = (p.x, p.y, p.z)
    return xyz if all(math.isfinite(v) for v in xyz) else None


def stamp_of(msg) -> float:
    """The header stamp [s] (0.0: the publisher left it unset)."""
    return msg.header.stamp.to_sec()
