"""The robot in PyBullet: URDF loaded by name, a kinematically driven base and a torque-
controlled arm. The caller owns the PyBullet client (``p.connect(p.DIRECT)``).

Base: PyBullet treats the massless URDF root as a 1 kg link, so the model is loaded with a
fixed base that is moved with resetBasePositionAndOrientation every physics step: the ideal
high-gain velocity-controlled platform of the paper's Sec. II-C (base dynamics omitted; the
arm does not feel the base's accelerations, which the platform's velocity loop rejects).
Arm: PyBullet's default velocity motors are disabled (VELOCITY_CONTROL, force 0) and link
damping is zero, so the joints move only under the applied torques.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

from adaptive_guide import robot_description as rd
from adaptive_guide.arm_sim import enable_torque_control
from adaptive_guide.geometry import YawFrame, quat_from_yaw, yaw_from_quat

#: Collision filter groups. A PyBullet ray has group 1 and mask RAY_MASK: it hits a body if
#: body.group & RAY_MASK and body.mask & 1. Obstacles and legs: group VISIBLE, mask RAY_ONLY
#: (no contact pairs among themselves, which would cost time every step); the arm: ARM, mask
#: RAY_ONLY (seen by rays, no contacts with obstacles); the chassis is outside the corner
#: scanners' view (they sit in its corners, their 270 deg fields facing outwards): never hit.
RAY_ONLY = 1
GROUP_VISIBLE = 2
GROUP_CHASSIS = 4
GROUP_ARM = 8
RAY_MASK = GROUP_VISIBLE | GROUP_ARM


class RobotSim:
    """The robot model in a PyBullet client; joints and links looked up by name."""

    def __init__(self, client: int, posture: np.ndarray | None = None):
        self.cid = client
        self.body = p.loadURDF(
            str(rd.URDF_PATH),
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            useFixedBase=True,
            physicsClientId=client,
        )
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {rd.BASE_LINK: -1}
        for j in range(p.getNumJoints(self.body, physicsClientId=client)):
            info = p.getJointInfo(self.body, j, physicsClientId=client)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
        missing = [n for n in rd.ARM_JOINTS if n not in self.joint_index]
        missing += [
            n
            for n in (rd.ARM_BASE_LINK, rd.EE_LINK, rd.FRONT_LASER, rd.REAR_LASER)
            if n not in self.link_index
        ]
        if missing:
            raise ValueError(f"{rd.URDF_PATH}: missing joints/links {missing}")
        self.arm = [self.joint_index[n] for n in rd.ARM_JOINTS]
        q0 = rd.DEFAULT_ARM_POSTURE if posture is None else np.asarray(posture, float)
        for j, qj in zip(self.arm, q0, strict=True):
            p.resetJointState(self.body, j, float(qj), 0.0, physicsClientId=client)
        enable_torque_control(p, client, self.body, self.arm)
        for link in range(-1, p.getNumJoints(self.body, physicsClientId=client)):
            if link < self.link_index[rd.ARM_BASE_LINK]:
                p.setCollisionFilterGroupMask(
                    self.body, link, GROUP_CHASSIS, 0, physicsClientId=client
                )
            else:
                p.setCollisionFilterGroupMask(
                    self.body, link, GROUP_ARM, RAY_ONLY, physicsClientId=client
                )
        # static frames of the robot in base_link, from the URDF (base at the origin now)
        self.frames: dict[str, YawFrame] = {}
        for name in (rd.ARM_BASE_LINK, rd.FRONT_LASER, rd.REAR_LASER):
            st = p.getLinkState(
                self.body, self.link_index[name], computeForwardKinematics=1, physicsClientId=client
            )
            pos, quat = st[4], st[5]
            self.frames[name] = YawFrame(pos[0], pos[1], pos[2], yaw_from_quat(quat))

    def set_base_pose(self, x: float, y: float, yaw: float) -> None:
        p.resetBasePositionAndOrientation(
            self.body, (x, y, 0.0), quat_from_yaw(yaw), physicsClientId=self.cid
        )

    def joint_states(self) -> tuple[list[float], list[float]]:
        """Arm joint positions [rad] and velocities [rad/s]."""
        st = p.getJointStates(self.body, self.arm, physicsClientId=self.cid)
        return [s[0] for s in st], [s[1] for s in st]

    def apply_torques(self, tau: list[float]) -> None:
        p.setJointMotorControlArray(
            self.body, self.arm, p.TORQUE_CONTROL, forces=tau, physicsClientId=self.cid
        )
