"""One run of the moving-people sweep through the ROS graph in `make test` (the whole library is
`make test-people` and scripts/people_sweep): a social pedestrian crossing the robot's line at
45 deg at 1.5 m/s, subject 3. The bringup publishes the pedestrians' ground truth, the report
has issue 11's metrics, and the robot reaches the goal with no contact."""

from __future__ import annotations

import pytest

from adaptive_guide.experiments import people_sweep as ps

pytestmark = pytest.mark.ros

KEYS = ("contacts", "contacts_by_part", "contacts_avoidable", "contacts_unavoidable",
        "people_min_clearance_m", "holds", "hold_time_s")  # fmt: skip


def test_one_library_run_through_the_ros_graph(tmp_path, monkeypatch):
    for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME"):  # the bringup starts its own master
        monkeypatch.delenv(k, raising=False)
    (f,) = ps.library(["people_crossing_45"])
    variant = ps.write_variant(f, "social", tmp_path / "scenarios")
    spec = ps.RunSpec("people_crossing_45", "social", 3, 3)
    rep = ps.run_ros(spec, variant, tmp_path, ps.DEFAULT_TIMEOUT_S)
    line = ps.line(spec, rep)
    assert rep.get("outcome") != "error", rep.get("error")
    assert all(k in rep for k in KEYS), line
    assert rep["reached"] and rep["collisions"] == 0, (line, rep["contacts"])
    # both pedestrians were seen through /ground_truth/pedestrians (a finite clearance)
    assert 0.0 < rep["people_min_clearance_m"] < 5.0, line
    assert ps.verdict(rep, "social") == "ok"
