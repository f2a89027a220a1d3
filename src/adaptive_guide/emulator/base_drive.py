"""The base's low-level velocity driver: limits, acceleration ramps, command timeout.

Paper Sec. II-C: the platform is velocity-controlled with a high-gain low-level controller, so
its dynamics are omitted; the base follows the commanded velocity through the driver's limits.
ROS-free and pybullet-free.
"""

from __future__ import annotations

import math

from adaptive_guide.emulator.config import BaseParams
from adaptive_guide.geometry import wrap_angle


def _ramp(current: float, target: float, max_step: float) -> float:
    d = target - current
    if d > max_step:
        return current + max_step
    if d < -max_step:
        return current - max_step
    return target


class BaseDrive:
    """Commanded (vx, vy, wz) in base_link -> the velocity the base actually has, and its pose.

    A command older than ``cmd_timeout_s`` (sim time) is replaced by zero and the base
    decelerates at the timeout decelerations, as real base drivers do.
    """

    def __init__(
        self, params: BaseParams, x_m: float = 0.0, y_m: float = 0.0, yaw_rad: float = 0.0
    ):
        self.p = params
        self.x, self.y, self.yaw = float(x_m), float(y_m), float(yaw_rad)
        self.vx = self.vy = self.wz = 0.0  # actual velocity in base_link [m/s, rad/s]
        self._cmd = (0.0, 0.0, 0.0)
        self._cmd_time = -math.inf
        self.timed_out = True
        self.rejected = 0  # NaN/inf commands dropped
        self.clamped = 0  # commands beyond the limits clamped

    def command(self, vx: float, vy: float, wz: float, t_s: float) -> str | None:
        """Set the command at sim time t_s; returns a log message if it was dropped/clamped."""
        vals = (vx, vy, wz)
        if not all(isinstance(v, int | float) and math.isfinite(v) for v in vals):
            self.rejected += 1
            return f"cmd_vel {vals} has NaN/inf: dropped (the last valid command stays)"
        msg = None
        v = math.hypot(vx, vy)
        vmax, wmax = self.p.max_linear_speed_mps, self.p.max_angular_speed_radps
        if v > vmax:
            vx, vy = vx * vmax / v, vy * vmax / v
            msg = f"cmd_vel linear speed {v:.3f} m/s above {vmax} m/s: clamped"
        if abs(wz) > wmax:
            msg = f"cmd_vel angular speed {wz:.3f} rad/s above {wmax} rad/s: clamped"
            wz = math.copysign(wmax, wz)
        if msg:
            self.clamped += 1
        self._cmd = (float(vx), float(vy), float(wz))
        self._cmd_time = t_s
        return msg

    def step(self, t_s: float, dt_s: float) -> None:
        """Advance to t_s + dt_s: ramp the velocity toward the command, integrate the pose."""
        self.timed_out = (t_s - self._cmd_time) > self.p.cmd_timeout_s
        if self.timed_out:
            tx, ty, tw = 0.0, 0.0, 0.0
            a_lin, a_ang = self.p.timeout_decel_mps2, self.p.timeout_angular_decel_radps2
        else:
            tx, ty, tw = self._cmd
            a_lin, a_ang = self.p.max_linear_accel_mps2, self.p.max_angular_accel_radps2
            if math.hypot(tx, ty) < math.hypot(self.vx, self.vy):  # braking
                a_lin = max(a_lin, self.p.max_linear_decel_mps2)
        # the linear acceleration limit acts on the velocity vector (direction preserved)
        dx, dy = tx - self.vx, ty - self.vy
        dv = math.hypot(dx, dy)
        max_dv = a_lin * dt_s
        if dv > max_dv:
            dx, dy = dx * max_dv / dv, dy * max_dv / dv
        self.vx += dx
        self.vy += dy
        self.wz = _ramp(self.wz, tw, a_ang * dt_s)
        # integrate in odom with the mid-step heading (exact for constant twist to 2nd order)
        yaw_mid = self.yaw + 0.5 * self.wz * dt_s
        c, s = math.cos(yaw_mid), math.sin(yaw_mid)
        self.x += (c * self.vx - s * self.vy) * dt_s
        self.y += (s * self.vx + c * self.vy) * dt_s
        self.yaw = wrap_angle(self.yaw + self.wz * dt_s)

    def world_velocity(self) -> tuple[float, float, float]:
        """(vx, vy, wz) of base_link expressed in odom."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return c * self.vx - s * self.vy, s * self.vx + c * self.vy, self.wz
