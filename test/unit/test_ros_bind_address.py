"""ros/bind_address.py: rospy in this process binds ROS_IP's address, not the wildcard."""

from __future__ import annotations

import socket

import pytest
import rosgraph.network as rosgraph_network

from adaptive_guide.ros.bind_address import bind_to_ros_ip


@pytest.fixture
def restore_rospy_bind():
    original = rosgraph_network.get_bind_address
    yield
    rosgraph_network.get_bind_address = original


def test_rospy_binds_ros_ip_alone(restore_rospy_bind):
    # rospy's own rule: any ROS_IP but loopback means the wildcard (every interface)
    assert rosgraph_network.get_bind_address("192.0.2.2") == "0.0.0.0"
    assert bind_to_ros_ip({"ROS_IP": "192.0.2.2"}) == "192.0.2.2"
    assert rosgraph_network.get_bind_address() == "192.0.2.2"
    # what rospy's servers then do: a TCP server on that address, not on 0.0.0.0
    assert bind_to_ros_ip({"ROS_IP": "127.0.0.1"}) == "127.0.0.1"
    with socket.socket() as s:
        s.bind((rosgraph_network.get_bind_address(), 0))
        assert s.getsockname()[0] == "127.0.0.1"


@pytest.mark.parametrize("ros_ip", ["", "my-host", "300.1.2.3"])
def test_no_address_keeps_rospys_rule(restore_rospy_bind, ros_ip):
    before = rosgraph_network.get_bind_address
    assert bind_to_ros_ip({"ROS_IP": ros_ip}) is None
    assert rosgraph_network.get_bind_address is before
