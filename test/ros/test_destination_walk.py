"""A walk started by a place name (issue 14): `scripts/bringup --scenario willow_walk
--destination "hall east"` through the whole ROS graph reaches the place, and nodes/destination
said the accepted and the arrival sentences in that order. About 3 minutes of wall time on a
loaded 2-core machine (sim 106 s): marked long_walk, out of `make test`; run it with
`make test-destination`."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pytest

from adaptive_guide.robot_description import PACKAGE_ROOT

WILLOW = (PACKAGE_ROOT / "../shared/data/maps/willow-full-0.05.yaml").resolve()

pytestmark = [
    pytest.mark.long_walk,
    pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not here"),
]


def test_bringup_destination_reaches_hall_east(tmp_path):
    out = tmp_path / "run"
    cmd = [
        sys.executable, str(PACKAGE_ROOT / "scripts" / "bringup"), "--scenario", "willow_walk",
        "--destination", "hall east", "--rtf", "0", "--no-bag", "--no-plots",
        "--timeout", "200", "--out-dir", str(out),
    ]  # fmt: skip
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=1500, env=env)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    report = json.loads((out / "report.json").read_text())
    assert report["reached"] is True and report["collisions"] == 0
    assert report["goal"] == [43.75, 17.25, -0.7854]  # hall_east in the places file
    log = (out / "logs" / "destination.log").read_text()
    said = re.findall(r"destination: say: (.*)", log)
    assert said[:2] == ["Going to hall east, 24 metres.", "Arrived at hall east."], said
    speech = out / "speech.jsonl"  # nodes/speech's record, when that node ran in the graph
    if speech.exists():
        texts = [json.loads(line)["text"] for line in speech.read_text().splitlines() if line]
        i = texts.index("Going to hall east, 24 metres.")
        assert "Arrived at hall east." in texts[i + 1 :]
