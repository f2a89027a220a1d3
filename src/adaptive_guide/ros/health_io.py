"""The node shells' /diagnostics health status (issue 15 item 4) over node_health.NodeHealth.

Mechanical use in a node: ``health = NodeHealthPublisher(NODE)`` after ``rospy.init_node``,
``health.subscribe(...)`` in place of ``rospy.Subscriber(...)`` (the same arguments, plus
``stale_s`` for a stream), ``health.error(reason)`` where the node refuses an input. The status
``<node>: health`` goes out on /diagnostics once a second (the node's clock: sim time in sim).
An exception in a wrapped callback is counted as the last error and raised again (rospy logs it).
"""

from __future__ import annotations

from typing import Any

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from adaptive_guide.node_health import NodeHealth

DIAGNOSTICS_TOPIC = "/diagnostics"
PERIOD_S = 1.0  # /diagnostics once a second (ROS's diagnostic_updater default)


class NodeHealthPublisher:
    """Counts a node's inputs and errors, publishes ``<node>: health`` at 1 Hz."""

    def __init__(
        self, node: str, streams: dict[str, float] | None = None, period_s: float = PERIOD_S
    ) -> None:
        """``streams``: {topic: stale_s [s]} of the inputs that must keep arriving; every other
        subscribed topic is an event input (counted, never stale)."""
        self.health = NodeHealth(node)
        # declared when subscribed: a stream the node does not read in this graph is not stale
        self.streams = dict(streams or {})
        self.node = node
        self._pub = rospy.Publisher(DIAGNOSTICS_TOPIC, DiagnosticArray, queue_size=10)
        self._timer = rospy.Timer(rospy.Duration(period_s), self._publish)
        global _CURRENT
        _CURRENT = self

    def subscribe(
        self, topic: str, msg_type: Any, callback: Any, stale_s: float | None = None, **kw: Any
    ) -> rospy.Subscriber:
        """``rospy.Subscriber(topic, msg_type, callback, **kw)`` whose arrivals are counted
        (``stale_s`` [s]: a stream that is stale after that long silent; None: events)."""
        self.health.add_input(topic, stale_s if stale_s is not None else self.streams.get(topic))

        def wrapped(msg: Any, *args: Any) -> Any:
            self.health.arrived(topic, rospy.get_time())
            try:
                return callback(msg, *args)
            except Exception as e:
                self.health.error(f"{topic}: {type(e).__name__}: {e}", rospy.get_time())
                raise

        return rospy.Subscriber(topic, msg_type, wrapped, **kw)

    def arrived(self, name: str) -> None:
        """An input that is not a wrapped subscription (a tf lookup, a service)."""
        self.health.arrived(name, rospy.get_time())

    def error(self, text: str) -> None:
        self.health.error(text, rospy.get_time())

    def status(self) -> DiagnosticStatus:
        r = self.health.report(rospy.get_time())
        st = DiagnosticStatus(
            level=DiagnosticStatus.WARN if r.level else DiagnosticStatus.OK,
            name=f"{self.node}: health",
            message=r.message,
            hardware_id=self.node,
        )
        st.values = [KeyValue(k, v) for k, v in r.values]
        return st

    def _publish(self, _event: Any = None) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = rospy.Time.now()
        arr.status = [self.status()]
        try:
            self._pub.publish(arr)
        except rospy.ROSException:  # shutting down: nothing to report to
            pass


_CURRENT: NodeHealthPublisher | None = None  # a node process has one node (rospy's rule)


def subscribe(topic: str, msg_type: Any, callback: Any, **kw: Any) -> rospy.Subscriber:
    """``rospy.Subscriber`` counted by the process's NodeHealthPublisher (plain without one)."""
    if _CURRENT is None:
        return rospy.Subscriber(topic, msg_type, callback, **kw)
    return _CURRENT.subscribe(topic, msg_type, callback, **kw)


def note_error(text: str) -> None:
    """Count ``text`` as the process's node's last error (for the nodes' own warning helpers;
    nothing before the node's NodeHealthPublisher exists)."""
    if _CURRENT is not None:
        _CURRENT.error(text)
