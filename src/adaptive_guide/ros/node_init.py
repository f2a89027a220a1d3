"""``init_node``: rospy.init_node for every node of the stack, with SIGINT / SIGTERM shutting
rospy down from a watcher thread instead of from inside the signal handler (a handler that
interrupts the main thread while it holds a rospy lock deadlocks the node: see
adaptive_guide/stop_request.py)."""

from __future__ import annotations

import rospy

from adaptive_guide.stop_request import StopRequest


def init_node(name: str, **kwargs) -> StopRequest:
    """rospy.init_node(name, disable_signals=True, **kwargs), then the signal handlers;
    rospy.is_shutdown() turns True on SIGINT / SIGTERM as with rospy's own handler."""
    rospy.init_node(name, disable_signals=True, **kwargs)
    return StopRequest(on_stop=rospy.signal_shutdown)
