"""A torque-controlled arm in PyBullet, driven by the C++ impedance controller at 1 kHz.

The smallest closed loop around the controller: the robot of ``urdf/`` with a fixed base, its
arm joints looked up by name, PyBullet's default joint motors and link damping switched off, and
gravity compensated from KDL's model as a Franka does. Used by the controller demo and the
closed-loop tests; the full emulator (base, LiDARs, walker) lives in ``adaptive_guide.emulator``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from adaptive_guide import robot_description as rd


def enable_torque_control(pb, client: int, body: int, joints: list[int]) -> None:
    """Switch PyBullet's default velocity motors off on ``joints`` and every link's damping to
    zero, so that the commanded torques alone move the arm (the controller does the damping)."""
    pb.setJointMotorControlArray(
        body, joints, pb.VELOCITY_CONTROL, forces=[0.0] * len(joints), physicsClientId=client
    )
    for link in range(-1, pb.getNumJoints(body, physicsClientId=client)):
        pb.changeDynamics(
            body,
            link,
            linearDamping=0.0,
            angularDamping=0.0,
            jointDamping=0.0,
            physicsClientId=client,
        )


@dataclass
class ArmState:
    q: np.ndarray  # [rad]
    dq: np.ndarray  # [rad/s]
    ee_position: np.ndarray  # [m] in arm_link0
    ee_quaternion_xyzw: np.ndarray


class TorqueControlledArm:
    """The robot's arm in an injected PyBullet client, torque-controlled through ``controller``.

    Args:
        pb: the ``pybullet`` module (or a bullet client) already connected (DIRECT: headless).
        client: the physics client id.
        controller: a CartesianImpedanceController for arm_link0 -> ee_link.
        dt: physics and control period [s] (1 kHz as on a Franka).
        q0: initial arm posture [rad].
    """

    def __init__(self, pb, client: int, controller, dt: float = 1e-3, q0=None):
        self.pb, self.client, self.controller, self.dt = pb, client, controller, dt
        pb.setGravity(0, 0, -9.81, physicsClientId=client)
        pb.setTimeStep(dt, physicsClientId=client)
        # numSubSteps=0 and enough solver iterations: one physics step per control cycle
        pb.setPhysicsEngineParameter(numSolverIterations=50, physicsClientId=client)
        self.body = pb.loadURDF(
            str(rd.URDF_PATH),
            useFixedBase=True,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        for j in range(pb.getNumJoints(self.body, physicsClientId=client)):
            info = pb.getJointInfo(self.body, j, physicsClientId=client)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
        self.arm = [self.joint_index[n] for n in rd.ARM_JOINTS]
        self.ee = self.link_index[rd.EE_LINK]
        self.arm_base = self.link_index[rd.ARM_BASE_LINK]
        enable_torque_control(pb, client, self.body, self.arm)
        q0 = rd.DEFAULT_ARM_POSTURE if q0 is None else np.asarray(q0, dtype=float)
        for j, qj in zip(self.arm, q0, strict=True):
            pb.resetJointState(self.body, j, qj, 0.0, physicsClientId=client)
        self.external_force_world = np.zeros(3)

    def state(self) -> ArmState:
        js = self.pb.getJointStates(self.body, self.arm, physicsClientId=self.client)
        q = np.array([s[0] for s in js])
        dq = np.array([s[1] for s in js])
        p, o = self.controller.forward_kinematics(q)
        return ArmState(q, dq, np.asarray(p), np.asarray(o))

    def arm_base_pose_world(self) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and rotation matrix of arm_link0 in the PyBullet world."""
        ls = self.pb.getLinkState(self.body, self.arm_base, physicsClientId=self.client)
        rot = np.array(self.pb.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
        return np.array(ls[4]), rot

    def step(self) -> np.ndarray:
        """One 1 kHz cycle: controller torque + gravity compensation, then physics. Returns tau."""
        s = self.state()
        tau = np.asarray(self.controller.update(s.q, s.dq, self.dt))
        # g(q) of eq. 1, the torque that holds the arm against gravity (arm_link0 is upright, so
        # gravity is -z there); the Franka adds it to the commanded torque itself.
        gravity = np.asarray(self.controller.gravity_at(s.q))
        command = tau + gravity
        self.pb.setJointMotorControlArray(
            self.body, self.arm, self.pb.TORQUE_CONTROL, forces=command, physicsClientId=self.client
        )
        if np.any(self.external_force_world):
            ee = self.pb.getLinkState(self.body, self.ee, physicsClientId=self.client)
            self.pb.applyExternalForce(
                self.body,
                self.ee,
                self.external_force_world.tolist(),
                list(ee[4]),
                self.pb.WORLD_FRAME,
                physicsClientId=self.client,
            )
        self.pb.stepSimulation(physicsClientId=self.client)
        return tau

    def run(self, duration_s: float) -> list[ArmState]:
        """Step for ``duration_s`` and return the state after every cycle."""
        out = []
        for _ in range(round(duration_s / self.dt)):
            self.step()
            out.append(self.state())
        return out
