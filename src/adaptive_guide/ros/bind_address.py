"""Where a rospy node in this process listens: ROS_IP's address alone.

rospy binds its XML-RPC and TCPROS servers to ``rosgraph.network.get_bind_address()``, which is
the wildcard (0.0.0.0 / ::) for every ROS_IP but a loopback one. The processes scripts/bringup
starts get the bind shim (cpp_controller/src/loopback_bind.cpp, preloaded) for that; the
bringup's own monitor node runs in the bringup's process, which the user started without it.
:func:`bind_to_ros_ip` makes rospy in this process bind ROS_IP's address (issue 15: every
listening socket of the graph on loopback, or on the one interface ``--ros-ip`` names).
"""

from __future__ import annotations

import ipaddress
import os


def bind_to_ros_ip(environ: dict[str, str] | None = None) -> str | None:
    """Make rospy (in this process, before ``rospy.init_node``) bind ROS_IP's address instead
    of the wildcard. Returns the address, or None (ROS_IP unset or not an IP address: rospy's
    own rule is kept)."""
    import rosgraph.network

    env = os.environ if environ is None else environ
    text = env.get("ROS_IP", "").strip()
    try:
        address = str(ipaddress.ip_address(text))
    except ValueError:
        return None

    def get_bind_address(address_override: str | None = None) -> str:
        return address

    rosgraph.network.get_bind_address = get_bind_address
    return address
