"""bringup/viewer.py's snapshot timing and display choice, ROS-free (no rviz started)."""

from __future__ import annotations

import time

from adaptive_guide.bringup import viewer
from adaptive_guide.bringup.viewer import SNAPSHOT, WINDOW, Viewer


def test_snapshot_is_due_after_the_sim_time_and_the_warmup_only_once(tmp_path):
    v = Viewer(sup=None, mode=SNAPSHOT, out_png=tmp_path / "rviz.png", at_s=5.0, warmup_s=10.0)
    v.started_wall_s = time.monotonic()  # rviz just started
    assert not v.due(6.0)  # the sim time has come, rviz has not drawn yet
    v.started_wall_s = time.monotonic() - 11.0
    assert not v.due(4.9) and v.due(5.0)
    v.taken = True
    assert not v.due(50.0)
    w = Viewer(sup=None, mode=WINDOW, out_png=tmp_path / "x.png", warmup_s=0.0)
    assert not w.due(100.0) and w.snapshot() is None  # a window takes no snapshot


def test_display_taken_by_a_lock_file_or_a_socket(tmp_path, monkeypatch):
    made = {"/tmp/.X91-lock", "/tmp/.X11-unix/X92"}
    monkeypatch.setattr(viewer.Path, "exists", lambda self: str(self) in made)
    assert viewer._display_free(90)
    assert not viewer._display_free(91) and not viewer._display_free(92)
