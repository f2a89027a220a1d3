"""KDL (the C++ controller), pinocchio and PyBullet load the same tree from urdf/ and agree on
the forward kinematics of ee_link."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from adaptive_guide import robot_description as rd
from adaptive_guide.impedance import CartesianImpedanceController


def test_same_tree_and_fk(bullet):
    pb, cid = bullet
    body = pb.loadURDF(
        str(rd.URDF_PATH),
        useFixedBase=True,
        flags=pb.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=cid,
    )
    joints = {}
    links = {}
    for j in range(pb.getNumJoints(body, physicsClientId=cid)):
        info = pb.getJointInfo(body, j, physicsClientId=cid)
        links[info[12].decode()] = j
        if info[2] == pb.JOINT_REVOLUTE:
            joints[info[1].decode()] = j
    model = pin.buildModelFromUrdf(str(rd.URDF_PATH))
    data = model.createData()
    kdl = CartesianImpedanceController(rd.urdf_xml(), rd.ARM_BASE_LINK, rd.EE_LINK)

    # the same movable joints, in the same order, in all three
    pin_joints = [model.names[i] for i in range(1, model.njoints)]
    assert list(joints) == pin_joints == list(kdl.joint_names) == list(rd.ARM_JOINTS)
    for name in ("ee_link", "arm_link0", "front_laser", "rear_laser", "base_body"):
        assert name in links and model.existFrame(name)

    rng = np.random.default_rng(0)
    lo, hi = np.asarray(kdl.joint_lower_limits), np.asarray(kdl.joint_upper_limits)
    ee_pin = model.getFrameId(rd.EE_LINK)
    base_pin = model.getFrameId(rd.ARM_BASE_LINK)
    for _ in range(20):
        q = rng.uniform(lo, hi)
        for name, qj in zip(rd.ARM_JOINTS, q, strict=True):
            pb.resetJointState(body, joints[name], qj, physicsClientId=cid)
        ls = pb.getLinkState(
            body, links[rd.EE_LINK], computeForwardKinematics=True, physicsClientId=cid
        )
        p_bullet = np.array(ls[4])  # link frame in the world (= base_link here)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(p_bullet, data.oMf[ee_pin].translation, atol=1e-6)
        p_kdl, _ = kdl.forward_kinematics(q)  # in arm_link0
        p_kdl_world = data.oMf[base_pin].act(np.asarray(p_kdl))
        np.testing.assert_allclose(p_kdl_world, p_bullet, atol=1e-6)
        R_bullet = np.array(pb.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
        np.testing.assert_allclose(R_bullet, data.oMf[ee_pin].rotation, atol=1e-6)


def test_default_posture_puts_the_handle_at_hand_height():
    model = pin.buildModelFromUrdf(str(rd.URDF_PATH))
    data = model.createData()
    pin.framesForwardKinematics(model, data, rd.DEFAULT_ARM_POSTURE)
    p = data.oMf[model.getFrameId(rd.EE_LINK)].translation
    assert 0.85 < p[2] < 1.05  # [m] a standing adult's hand holding a guide
    assert p[0] < -rd.BASE_LENGTH_M / 2 - 0.2  # behind the base, where the person walks
    assert abs(p[1]) < 1e-9
