"""Where a frame is, for nodes/obstacle_avoidance: the tf lookup policy, ROS-free.

:class:`FrameResolver` wraps a lookup function ``lookup(target, source, stamp) -> Pose2D | None``
(the pose of ``source`` in ``target``; ``stamp`` None = the latest transform) and applies the
node's fallbacks, in this order:

1. the transform at ``stamp`` (when given and non-zero), then the latest one;
2. no tf ``map -> ...`` (nobody runs a localisation) and ``map_equals_odom_fallback``: ``map``
   is looked up as ``odom``, logged once (the emulator's odom is the scenario's map frame);
3. the pose of the base in odom: the last ``/odom`` pose (:meth:`FrameResolver.set_odom`);
4. two frames that are one (equal, or map and odom with ``map_equals_odom_fallback``): the
   identity;
5. otherwise None (the caller logs and holds).

The lookup function may also raise :class:`TransformUnavailableError` (= None: try the next
stamp or fallback) or :class:`ShutdownError` (stop: resolve returns None, no fallback).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from adaptive_guide.geometry import Pose2D

#: REP-105's global frame of a localisation (the /map's frame)
MAP_FRAME = "map"

#: lookup(target, source, stamp or None) -> pose of ``source`` in ``target``, or None
LookupFn = Callable[[str, str, Any], "Pose2D | None"]


class TransformUnavailableError(LookupError):
    """This lookup failed (no such frame, no connection, extrapolation): try the next one."""


class ShutdownError(Exception):
    """The process is shutting down: stop resolving."""


class FrameResolver:
    """The node's frame policy over a lookup function (see the module doc)."""

    def __init__(
        self,
        lookup: LookupFn,
        odom_frame: str = "odom",
        base_frame: str = "base_link",
        map_equals_odom_fallback: bool = True,
        warn: Callable[[str], None] | None = None,
    ):
        self.lookup = lookup
        self.odom_frame = odom_frame
        self.base_frame = base_frame
        self.map_equals_odom_fallback = map_equals_odom_fallback
        self.warn = warn or (lambda text: None)
        self.odom: Pose2D | None = None  # the last /odom pose of base_frame in odom_frame
        self._warned: set[str] = set()

    def set_odom(self, pose: Pose2D | None) -> None:
        """The last /odom pose (base_frame in odom_frame), the fallback of step 3."""
        self.odom = pose

    def same(self, a: str, b: str) -> bool:
        """Frames treated as one: equal, or map/odom with the fallback and no map -> odom tf."""
        if a == b:
            return True
        return self.map_equals_odom_fallback and {a, b} == {MAP_FRAME, self.odom_frame}

    def resolve(self, target: str, source: str, stamp: Any = None) -> Pose2D | None:
        """Planar pose of ``source`` in ``target`` [m, rad], or None (module doc, steps 1-5)."""
        try:
            pose = self._stamped_then_latest(target, source, stamp)
        except ShutdownError:
            return None
        if pose is not None:
            return pose
        # without a localisation map = odom (the emulator): only with the fallback flag on
        if (
            self.map_equals_odom_fallback
            and target == MAP_FRAME
            and target != source
            and target != self.odom_frame
        ):
            self._warn_once(
                "map_odom", f"no tf {target} -> {self.odom_frame}: treating them as one frame"
            )
            return self.resolve(self.odom_frame, source, stamp)
        if (
            source == self.base_frame
            and self.odom is not None
            and self.same(target, self.odom_frame)
        ):
            return self.odom
        if self.same(target, source):
            return Pose2D()
        return None

    def _stamped_then_latest(self, target: str, source: str, stamp: Any) -> Pose2D | None:
        for st in ([stamp] if stamp else []) + [None]:
            try:
                pose = self.lookup(target, source, st)
            except TransformUnavailableError:
                continue
            if pose is not None:
                return pose
        return None

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.warn(text)
