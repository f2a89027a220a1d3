"""The guided system's shared geometry has one source, and every copy of it agrees.

Sources: the URDF (base footprint, arm mount, laser height), read by robot_description at
import; robot_description's nominal D2 (handle distance, checked here against the forward
kinematics of DEFAULT_ARM_POSTURE), handle height and D3 (person distance behind the handle).
Copies: the node YAMLs and the params defaults and module constants of the cores. A copy that
disagrees fails the test, naming the file and the key; so does a listed copy that is not found
(renamed, or replaced by an import of robot_description: then drop it from the list here), so
that no check silently compares nothing.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import yaml

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import wrap_angle
from adaptive_guide.impedance import CartesianImpedanceController

ROOT = Path(__file__).resolve().parents[2]
MISSING = object()


# ---- where the copies are -----------------------------------------------------------------
def _index(value: Any, index: int | None) -> Any:
    if value is MISSING or index is None:
        return value
    return value[index] if isinstance(value, list | tuple) and len(value) > index else MISSING


def yaml_copy(rel: str, key: str, index: int | None = None) -> tuple[str, Any]:
    """``key`` (dotted for nested mappings) of config file ``rel``, or MISSING."""
    node: Any = yaml.safe_load((ROOT / rel).read_text()) or {}
    for part in key.split("."):
        node = node.get(part, MISSING) if isinstance(node, dict) else MISSING
    where = f"{rel}: {key}" + ("" if index is None else f"[{index}]")
    return where, _index(node, index)


def _module(name: str) -> Any:
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as e:
        if e.name == name:  # the module itself is gone (moved); any other import error fails
            return None
        raise


def default_copy(module: str, cls: str, field: str, index: int | None = None) -> tuple[str, Any]:
    """The default of params dataclass ``module.cls``'s ``field``, or MISSING."""
    where = f"{module.replace('.', '/')}.py: {cls}.{field}" + (
        "" if index is None else f"[{index}]"
    )
    mod = _module(module)
    klass = getattr(mod, cls, None) if mod is not None else None
    if klass is None:
        return where, MISSING
    for f in dataclasses.fields(klass):
        if f.name == field:
            if f.default is not dataclasses.MISSING:
                return where, _index(f.default, index)
            if f.default_factory is not dataclasses.MISSING:
                return where, _index(f.default_factory(), index)
    return where, MISSING


def attr_copy(module: str, name: str, index: int | None = None) -> tuple[str, Any]:
    """Module constant ``module.name`` (its ``index``-th item), or MISSING."""
    mod = _module(module)
    value = getattr(mod, name, MISSING) if mod is not None else MISSING
    return f"{module.replace('.', '/')}.py: {name}" + (
        "" if index is None else f"[{index}]"
    ), _index(value, index)


def check(
    what: str,
    truth: float,
    source: str,
    copies: list[tuple[str, Any]],
    tol: float,
    angle: bool = False,
) -> int:
    """Every copy is found and equals ``truth`` within ``tol`` (an ``angle`` modulo 2 pi); the
    failure names each culprit. Returns how many copies were compared."""
    gone = [w for w, v in copies if v is MISSING]
    assert not gone, f"{what}: copies not found (renamed or removed? update this list): {gone}"
    present = copies

    def off(v: Any) -> float:
        d = float(v) - truth
        return abs(wrap_angle(d)) if angle else abs(d)

    bad = [f"{w} = {v!r}" for w, v in present if not off(v) <= tol]
    assert not bad, f"{what}: copies disagree with {source} = {truth!r}: " + "; ".join(bad)
    return len(present)


# ---- the sources --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def pin_model():
    """pinocchio's own reading of the URDF (an independent parser): model and geometry."""
    model = pin.buildModelFromUrdf(str(rd.URDF_PATH))
    geom = pin.buildGeomFromUrdf(model, str(rd.URDF_PATH), pin.GeometryType.COLLISION)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    pin.updateFramePlacements(model, data)
    return model, data, geom


@pytest.fixture(scope="module")
def handle_in_base() -> tuple[np.ndarray, np.ndarray]:
    """ee_link in base_link in DEFAULT_ARM_POSTURE: position [m], rotation matrix."""
    c = CartesianImpedanceController(rd.urdf_xml(), rd.ARM_BASE_LINK, rd.EE_LINK)
    p, q_xyzw = c.forward_kinematics(rd.DEFAULT_ARM_POSTURE)
    arm_p, arm_r = rd.fixed_link_pose(rd.ARM_BASE_LINK)
    quat = pin.Quaternion(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2])
    return arm_r @ np.asarray(p) + arm_p, arm_r @ quat.toRotationMatrix()


def test_robot_description_reads_the_urdf(pin_model):
    model, data, geom = pin_model
    (body,) = [g for g in geom.geometryObjects if g.name.startswith(rd.BASE_BODY_LINK)]
    half = body.geometry.halfSide
    assert rd.BASE_LENGTH_M == pytest.approx(2.0 * half[0], abs=1e-12)
    assert rd.BASE_WIDTH_M == pytest.approx(2.0 * half[1], abs=1e-12)
    arm = data.oMf[model.getFrameId(rd.ARM_BASE_LINK)]
    np.testing.assert_allclose(
        [rd.ARM_MOUNT_X_M, rd.ARM_MOUNT_Y_M, rd.ARM_MOUNT_Z_M], arm.translation, atol=1e-12
    )
    yaw = math.atan2(arm.rotation[1, 0], arm.rotation[0, 0])
    assert abs(wrap_angle(rd.ARM_MOUNT_YAW_RAD - yaw)) < 1e-12
    assert -math.pi <= rd.ARM_MOUNT_YAW_RAD < math.pi  # geometry's one wrap convention
    assert tuple(rd.ARM_BASE_IN_BASE) == (rd.ARM_MOUNT_X_M, rd.ARM_MOUNT_Y_M, rd.ARM_MOUNT_YAW_RAD)
    for laser in (rd.FRONT_LASER, rd.REAR_LASER):
        z = data.oMf[model.getFrameId(laser)].translation[2]
        assert rd.LASER_HEIGHT_M == pytest.approx(z, abs=1e-12), laser
    # the URDF's documented numbers (its header comment), so that a parsing slip shows here
    assert (rd.BASE_LENGTH_M, rd.BASE_WIDTH_M) == (0.978, 0.615)
    assert (rd.ARM_MOUNT_X_M, rd.ARM_MOUNT_Y_M) == (-0.20, 0.0)
    assert rd.ARM_MOUNT_Z_M == pytest.approx(0.581, abs=1e-12)
    assert rd.ARM_MOUNT_YAW_RAD == pytest.approx(-math.pi, abs=1e-12)  # yawed by pi


def test_fixed_link_pose_rejects_a_moving_or_unknown_link():
    with pytest.raises(ValueError, match="arm_joint7"):
        rd.fixed_link_pose(rd.EE_LINK)
    with pytest.raises(ValueError, match="no_such_link"):
        rd.fixed_link_pose("no_such_link")


def test_nominal_handle_distance_and_height_are_the_default_posture(handle_in_base):
    position, _ = handle_in_base
    assert position[0] < 0.0  # behind the base, where the person walks
    assert math.hypot(position[0], position[1]) == pytest.approx(rd.HANDLE_DISTANCE_M, abs=0.01)
    assert position[2] == pytest.approx(rd.HANDLE_HEIGHT_M, abs=0.005)


def test_base_footprint_copies_agree():
    n = 0
    for what, truth, key in (
        ("base length", rd.BASE_LENGTH_M, "base_length_m"),
        ("base width", rd.BASE_WIDTH_M, "base_width_m"),
    ):
        n += check(
            what,
            truth,
            "urdf base_body box",
            [
                yaml_copy("config/obstacle_avoidance.yaml", f"footprint.{key}"),
                default_copy("adaptive_guide.navigation.footprint", "FootprintParams", key),
            ],
            tol=1e-12,
        )
    assert n >= 2  # FootprintParams keeps its base dimensions (from robot_description)


def test_arm_mount_copies_agree():
    copies_x = [
        yaml_copy("config/obstacle_avoidance.yaml", "footprint.arm_mount_x_m"),
        default_copy("adaptive_guide.navigation.footprint", "FootprintParams", "arm_mount_x_m"),
    ]
    copies_y, copies_yaw = [], []
    for module in ("adaptive_guide.evaluation.clearance",):
        copies_x.append(attr_copy(module, "ARM_BASE_IN_BASE", 0))
        copies_y.append(attr_copy(module, "ARM_BASE_IN_BASE", 1))
        copies_yaw.append(attr_copy(module, "ARM_BASE_IN_BASE", 2))
    check("arm mount x", rd.ARM_MOUNT_X_M, "urdf arm_link0 in base_link", copies_x, tol=1e-12)
    check("arm mount y", rd.ARM_MOUNT_Y_M, "urdf arm_link0 in base_link", copies_y, tol=1e-12)
    check(
        "arm mount yaw", rd.ARM_MOUNT_YAW_RAD, "urdf arm_link0 yaw", copies_yaw, 1e-12, angle=True
    )


def test_handle_distance_d2_copies_agree():
    hg, oa, ba = (
        "config/human_guidance.yaml",
        "config/obstacle_avoidance.yaml",
        "config/base_admittance.yaml",
    )
    guidance, footprint = (
        "adaptive_guide.guidance.human_guidance",
        "adaptive_guide.navigation.footprint",
    )
    admittance = "adaptive_guide.guidance.base_admittance"
    check(
        "D2 (handle distance behind the base)",
        rd.HANDLE_DISTANCE_M,
        "robot_description.HANDLE_DISTANCE_M",
        [
            yaml_copy(hg, "ee_distance_d2_m"),
            default_copy(guidance, "HumanGuidanceParams", "ee_distance_d2_m"),
            yaml_copy(oa, "footprint.handle_distance_m"),
            default_copy(footprint, "FootprintParams", "handle_distance_m"),
        ],
        tol=1e-12,
    )
    # the admittance's wrench point is the handle in base_link: (-D2, 0, handle height)
    point = "wrench_point_in_base_m"
    for i, truth in enumerate((-rd.HANDLE_DISTANCE_M, 0.0, rd.HANDLE_HEIGHT_M)):
        check(
            f"handle point in base_link [{i}]",
            truth,
            "robot_description (-HANDLE_DISTANCE_M, 0, HANDLE_HEIGHT_M)",
            [yaml_copy(ba, point, i), default_copy(admittance, "BaseAdmittanceParams", point, i)],
            tol=1e-12,
        )


def test_person_distance_d3_copies_agree():
    check(
        "D3 (person distance behind the handle)",
        rd.PERSON_DISTANCE_M,
        "robot_description.PERSON_DISTANCE_M",
        [
            yaml_copy("config/human_guidance.yaml", "human_distance_d3_m"),
            default_copy(
                "adaptive_guide.guidance.human_guidance",
                "HumanGuidanceParams",
                "human_distance_d3_m",
            ),
            yaml_copy("config/obstacle_avoidance.yaml", "footprint.person_distance_m"),
            default_copy(
                "adaptive_guide.navigation.footprint", "FootprintParams", "person_distance_m"
            ),
        ],
        tol=1e-12,
    )


def test_heights_agree():
    guidance = "adaptive_guide.guidance.human_guidance"
    check(
        "handle height (z of X_EE_des)",
        rd.HANDLE_HEIGHT_M,
        "robot_description.HANDLE_HEIGHT_M",
        [
            yaml_copy("config/human_guidance.yaml", "hand_height_m"),
            default_copy(guidance, "HumanGuidanceParams", "hand_height_m"),
        ],
        tol=1e-12,
    )
    check(
        "laser height (z of X_H_des, the walker's scan plane)",
        rd.LASER_HEIGHT_M,
        "urdf front_laser / rear_laser z",
        [
            yaml_copy("config/human_guidance.yaml", "laser_height_m"),
            default_copy(guidance, "HumanGuidanceParams", "laser_height_m"),
            attr_copy("adaptive_guide.emulator.walker", "SCAN_HEIGHT_M"),
        ],
        tol=1e-12,
    )


def test_handle_orientation_copy_is_the_default_posture(handle_in_base):
    _, rotation = handle_in_base
    where, q = yaml_copy("config/human_guidance.yaml", "handle_quaternion_in_base_xyzw")
    if q is MISSING:
        return
    x, y, z, w = q
    copy = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
    angle = math.acos(min(1.0, (np.trace(copy.T @ rotation) - 1.0) / 2.0))
    assert angle < 2e-3, f"{where} = {q} is {angle:.4f} rad off the default posture's ee_link"


def test_check_names_the_culprit():
    """The helper itself: a disagreeing copy fails with its file and key, and so does a copy
    that is not found (a check must never compare nothing)."""
    with pytest.raises(AssertionError, match=r"config/x.yaml: a.b = 0.81"):
        check("D2", 0.80, "source", [("config/x.yaml: a.b", 0.81), ("ok", 0.80)], 1e-12)
    with pytest.raises(AssertionError, match=r"not found.*gone"):
        check("D2", 0.80, "source", [("ok", 0.80), ("gone", MISSING)], 1e-12)
    assert check("D2", 0.80, "source", [("ok", 0.80), ("also", 0.80 + 1e-13)], 1e-12) == 2
    where, value = yaml_copy("config/obstacle_avoidance.yaml", "footprint.no_such_key")
    assert value is MISSING and where.endswith("footprint.no_such_key")
    assert attr_copy("adaptive_guide.no_such_module", "X")[1] is MISSING
