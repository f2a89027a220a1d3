"""scripts/experiment end to end on 2 subjects x 2 conditions on the short trajectory (one
90 deg turn), 2 processes: adaptive pulling lowers the lateral deviation and does not leave the
footprint more than the baseline; every file of the run folder exists and parses."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from adaptive_guide.robot_description import BASE_WIDTH_M, PACKAGE_ROOT

REPORT_KEYS = (
    "scenario", "subject", "condition", "reached", "duration_s", "collisions",
    "min_clearance_m", "outside_footprint_pct", "mean_abs_py_m", "max_abs_py_m",
    "max_hand_force_n",
)  # fmt: skip


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("exp")
    env = dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, str(PACKAGE_ROOT / "scripts" / "experiment"), "--subjects", "2",
         "--short", "--jobs", "2", "--out", str(out), "--no-progress"],
        capture_output=True, text=True, timeout=300, env=env, cwd=PACKAGE_ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    last = proc.stdout.strip().splitlines()[-1]
    return Path(last), proc.stdout


def test_the_last_line_is_the_run_folder_with_every_file(run):
    folder, stdout = run
    assert folder.is_dir() and "validation: 4 trials" in stdout
    for name in ("experiment.json", "report.md", "fig4_xy.png", "fig5_time.png",
                 "fig6_deviation.png"):  # fmt: skip
        assert (folder / name).stat().st_size > 0, name
    for png in folder.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    exp = json.loads((folder / "experiment.json").read_text())
    for k in ("trials", "by_condition", "sign_test_p", "paper"):
        assert k in exp
    assert len(exp["trials"]) == 4
    assert exp["paper"]["outside_footprint_pct"]["baseline"] == 22.84
    for cond in ("adaptive", "baseline"):
        for f in ("outside_footprint_pct", "mean_abs_py_m", "max_hand_force_n"):
            assert set(exp["by_condition"][cond][f]) == {"mean", "median"}
    trials = sorted((folder / "trials").glob("*/report.json"))
    assert len(trials) == 4
    for t in trials:
        rep = json.loads(t.read_text())
        assert all(k in rep for k in REPORT_KEYS)
        assert (t.parent / "trace.npz").exists()
    md = (folder / "report.md").read_text()
    assert "22.84" in md and "sign test" in md


def test_adaptive_pulling_lowers_the_deviation_and_the_footprint_exits(run):
    folder, _ = run
    exp = json.loads((folder / "experiment.json").read_text())
    by = {(r["subject"], r["condition"]): r for r in exp["trials"]}
    for s in (1, 2):
        a, b = by[(s, "adaptive")], by[(s, "baseline")]
        assert a["reached"] and b["reached"]
        assert a["collisions"] == 0 and b["collisions"] == 0
        assert a["mean_abs_py_m"] < b["mean_abs_py_m"], (s, a["mean_abs_py_m"], b["mean_abs_py_m"])
        assert a["outside_footprint_walking_pct"] <= b["outside_footprint_walking_pct"]
        # with adaptive pulling the person stays within the base's width of the path
        assert a["max_abs_py_m"] < BASE_WIDTH_M / 2
        # the guidance moves the person along the whole path (not left standing)
        assert a["human_path_length_m"] > 0.8 * a["path_length_m"]
    assert exp["sign_test"]["adaptive_lower"] == 2
