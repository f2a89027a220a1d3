"""The obstacle avoidance node's frame policy (navigation/frames.FrameResolver) over a fake tf
lookup, every branch: the stamped lookup, the latest one when the stamped fails, map looked
up as odom when there is no map -> odom tf (logged once), the last /odom pose for the base,
the identity for frames that are one, and None when nothing resolves."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.navigation.frames import (
    FrameResolver,
    ShutdownError,
    TransformUnavailableError,
)


class FakeTf:
    """tf of fixed planar transforms parent -> child; lookups are recorded. ``stamped_ok``:
    lookups at a stamp succeed (else they raise, as an extrapolation would)."""

    def __init__(self, edges: dict[str, tuple[str, Pose2D]], stamped_ok: bool = True):
        self.edges = edges
        self.stamped_ok = stamped_ok
        self.calls: list[tuple[str, str, object]] = []

    def _in_root(self, frame: str) -> tuple[str, Pose2D]:
        pose = Pose2D()
        while frame in self.edges:
            parent, t = self.edges[frame]
            pose = t.compose(pose)
            frame = parent
        return frame, pose

    def __call__(self, target: str, source: str, stamp) -> Pose2D | None:
        self.calls.append((target, source, stamp))
        if stamp is not None and not self.stamped_ok:
            raise TransformUnavailableError("extrapolation")
        known = set(self.edges) | {p for p, _ in self.edges.values()}
        if target not in known or source not in known:
            raise TransformUnavailableError(f"unknown frame {target} or {source}")
        rt, t = self._in_root(target)
        rs, s = self._in_root(source)
        if rt != rs:
            raise TransformUnavailableError("not connected")
        return t.inverse().compose(s)


BASE = Pose2D(1.0, 2.0, 0.5)  # base_link in odom
LASER = Pose2D(0.4, 0.2, math.pi / 4)  # front_laser in base_link


def _tf(**kw) -> FakeTf:
    return FakeTf({"base_link": ("odom", BASE), "front_laser": ("base_link", LASER)}, **kw)


def _close(a: Pose2D | None, b: Pose2D, tol: float = 1e-12) -> bool:
    return a is not None and all(abs(u - v) <= tol for u, v in zip(a, b, strict=True))


def test_stamped_lookup_first():
    tf = _tf()
    r = FrameResolver(tf)
    pose = r.resolve("odom", "front_laser", 12.5)
    assert _close(pose, BASE.compose(LASER))
    assert tf.calls == [("odom", "front_laser", 12.5)]


def test_latest_lookup_when_the_stamped_one_fails():
    tf = _tf(stamped_ok=False)
    r = FrameResolver(tf)
    assert _close(r.resolve("odom", "front_laser", 12.5), BASE.compose(LASER))
    assert tf.calls == [("odom", "front_laser", 12.5), ("odom", "front_laser", None)]
    # no stamp (or a zero stamp): the latest transform only
    tf.calls.clear()
    assert _close(r.resolve("odom", "base_link", 0.0), BASE)
    assert _close(r.resolve("odom", "base_link"), BASE)
    assert tf.calls == [("odom", "base_link", None)] * 2


def test_a_lookup_returning_none_counts_as_failed():
    """A non-finite transform (geometry_msgs_io gives None) is not used: the next try is."""
    answers = iter([None, Pose2D(3.0, 0.0, 0.0)])
    r = FrameResolver(lambda t, s, st: next(answers))
    assert r.resolve("odom", "base_link", 4.0) == Pose2D(3.0, 0.0, 0.0)


def test_map_is_looked_up_as_odom_without_a_map_to_odom_tf():
    tf = _tf()
    warned: list[str] = []
    r = FrameResolver(tf, warn=warned.append)
    assert _close(r.resolve("map", "front_laser", 7.0), BASE.compose(LASER))
    assert tf.calls == [("map", "front_laser", 7.0), ("map", "front_laser", None)] + [
        ("odom", "front_laser", 7.0)
    ]
    assert warned == ["no tf map -> odom: treating them as one frame"]
    r.resolve("map", "base_link")
    assert len(warned) == 1  # logged once
    # with a localisation (a tf map -> odom) the real transform is used
    tf.edges["odom"] = ("map", Pose2D(-1.0, 0.5, 0.2))
    assert _close(r.resolve("map", "base_link"), Pose2D(-1.0, 0.5, 0.2).compose(BASE))


def test_without_the_fallback_flag_map_is_not_odom():
    tf = _tf()
    warned: list[str] = []
    strict = FrameResolver(tf, warn=warned.append, map_equals_odom_fallback=False)
    assert strict.resolve("map", "front_laser", 7.0) is None
    assert strict.resolve("map", "base_link") is None
    assert all(t == "map" for t, _, _ in tf.calls)  # never asked for odom instead
    assert warned == []
    tf.edges["odom"] = ("map", Pose2D(-1.0, 0.5, 0.2))  # a localisation appears
    assert _close(strict.resolve("map", "base_link"), Pose2D(-1.0, 0.5, 0.2).compose(BASE))


def test_the_last_odom_pose_when_tf_has_no_base():
    tf = FakeTf({"front_laser": ("base_link", LASER)})  # no odom -> base_link yet
    r = FrameResolver(tf)
    assert r.resolve("odom", "base_link") is None
    odom = Pose2D(5.0, -1.0, 0.3)
    r.set_odom(odom)
    assert r.resolve("odom", "base_link") == odom
    assert r.resolve("map", "base_link") == odom  # map = odom, then the odom fallback
    assert r.resolve("odom", "front_laser") is None  # only the base has an odom pose


def test_frames_that_are_one_resolve_to_the_identity():
    r = FrameResolver(FakeTf({}))
    assert r.resolve("odom", "odom") == Pose2D()
    assert r.resolve("map", "odom") == Pose2D()  # map looked up as odom: odom in odom
    assert r.resolve("odom", "map") == Pose2D()  # map_equals_odom_fallback
    strict = FrameResolver(FakeTf({}), map_equals_odom_fallback=False)
    assert strict.resolve("odom", "map") is None
    assert strict.same("map", "map") and not strict.same("map", "odom")


def test_total_failure_and_shutdown():
    r = FrameResolver(_tf())
    assert r.resolve("map", "no_such_frame", 3.0) is None
    assert r.resolve("world", "base_link") is None

    def shutting_down(target, source, stamp):
        raise ShutdownError()

    r = FrameResolver(shutting_down)
    r.set_odom(Pose2D(1.0, 1.0, 0.0))
    assert r.resolve("odom", "base_link") is None  # no fallback while shutting down


def test_the_fake_tf_composes_like_the_geometry():
    tf = _tf()
    p = tf("front_laser", "odom", None)
    assert _close(p, BASE.compose(LASER).inverse())
    with pytest.raises(TransformUnavailableError):
        tf("odom", "elsewhere", None)
