"""scripts/guide in a real terminal (tmux), against nodes/destination through a roscore
(issue 14 item 4): the places listed with their keys (printed and said), a key picks, Enter
sends the place (nodes/destination then sends its goal), Escape cancels, space sends "stop",
q quits. Keys go in with tmux send-keys; the screen is read with capture-pane. The tmux
server is this test's own (a private socket), killed at the end."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import threading
import time

import pytest
import yaml

rospy = pytest.importorskip("rospy")
from geometry_msgs.msg import PoseStamped  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from adaptive_guide.robot_description import PACKAGE_ROOT  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed")

PLACES = {
    "kitchen": {"x_m": 6.0, "y_m": 11.5, "yaw_rad": 0.0},
    "office_north_west": {"x_m": 17.0, "y_m": 43.0, "yaw_rad": 2.3562},
    "office_south_west": {"x_m": 19.0, "y_m": 2.75, "yaw_rad": -1.5708},
}


class Inbox:
    def __init__(self, topic: str, cls):
        self.msgs: list = []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, cls, self._cb, queue_size=50)

    def _cb(self, m) -> None:
        with self.lock:
            self.msgs.append(m)

    def wait_for(self, pred, timeout_s: float = 15.0):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                hit = next((m for m in self.msgs if pred(m)), None)
            if hit is not None:
                return hit
            time.sleep(0.05)
        return None

    def count(self) -> int:
        with self.lock:
            return len(self.msgs)


class Tmux:
    """One tmux server on a private socket, one pane."""

    def __init__(self, socket: str):
        self.base = ["tmux", "-L", socket]

    def run(self, *args: str) -> str:
        r = subprocess.run([*self.base, *args], capture_output=True, text=True, timeout=20)
        assert r.returncode == 0, r.stderr
        return r.stdout

    def screen(self) -> str:
        return self.run("capture-pane", "-p", "-t", "guide")

    def wait_screen(self, text: str, timeout_s: float = 20.0) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            s = self.screen()
            if text in s:
                return s
            time.sleep(0.1)
        raise AssertionError(f"{text!r} never on the screen:\n{self.screen()}")

    def keys(self, *keys: str) -> None:
        self.run("send-keys", "-t", "guide", *keys)

    def kill(self) -> None:
        subprocess.run([*self.base, "kill-server"], capture_output=True, timeout=20)


def test_guide_in_tmux_drives_the_destination_node(ros_client, ros_graph, node_procs, tmp_path):
    places_file = tmp_path / "places.yaml"
    places_file.write_text(yaml.safe_dump(PLACES, sort_keys=False))
    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "destination.yaml").read_text())
    cfg.update(map_file="", places_file=str(places_file))
    (tmp_path / "destination.yaml").write_text(yaml.safe_dump(cfg))
    dest = Inbox("/guide/destination", String)
    goals = Inbox("/move_base_simple/goal", PoseStamped)
    say = Inbox("/speech/say", String)
    node_procs("destination", f"_config_file:={tmp_path / 'destination.yaml'}")
    env = {k: ros_graph.env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")}
    env.update(ROS_LOG_DIR=str(ros_graph.log_dir), PATH=os.environ["PATH"], TERM="xterm")
    exports = " ".join(f"{k}={shlex.quote(v)}" for k, v in env.items())
    cmd = f"env {exports} {PACKAGE_ROOT / 'scripts' / 'guide'}; echo guide-exit=$?; sleep 60"
    tmux = Tmux(f"adaptive_guide_test_{os.getpid()}")
    try:
        tmux.run("new-session", "-d", "-s", "guide", "-x", "120", "-y", "40", cmd)
        screen = tmux.wait_screen("q: quit", 60.0)
        for line in ("  1  kitchen", "  2  office north west", "  3  office south west"):
            assert line in screen
        assert say.wait_for(lambda m: m.data.startswith("Places: 1, kitchen; 2, office north"))

        tmux.keys("2")
        tmux.wait_screen("picked 2: office north west")
        assert say.wait_for(lambda m: m.data.startswith("2, office north west. Enter to go"))
        tmux.keys("Enter")
        tmux.wait_screen("going to office north west")
        assert dest.wait_for(lambda m: m.data == "office_north_west")
        g = goals.wait_for(lambda m: True)
        assert g is not None and (g.pose.position.x, g.pose.position.y) == (17.0, 43.0)
        assert say.wait_for(lambda m: m.data == "Going to office north west.")

        n_dest = dest.count()
        tmux.keys("3")
        tmux.wait_screen("picked 3: office south west")
        tmux.keys("Escape")
        tmux.wait_screen("cancelled: office south west")
        tmux.keys("Enter")
        tmux.wait_screen("pick a place first")
        assert dest.count() == n_dest  # nothing was sent

        tmux.keys("Space")
        tmux.wait_screen("STOP sent")
        assert dest.wait_for(lambda m: m.data == "stop")
        # no /odom in this test: the node refuses to guess where to hold
        assert say.wait_for(lambda m: m.data == "I cannot stop: I do not know where I am.")
        assert goals.count() == 1

        tmux.keys("q")
        assert "guide-exit=0" in tmux.wait_screen("guide-exit=")
    finally:
        tmux.kill()
        for s in (dest, goals, say):
            s.sub.unregister()
