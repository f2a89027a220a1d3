"""The emulator node's real-time pacing (emulator/pacing.py): sleep to real_time_factor, never
sprint to catch up after falling behind."""

from __future__ import annotations

import pytest

from adaptive_guide.emulator.pacing import RESYNC_BEHIND_S, RealTimePacer


def test_sleeps_so_that_sim_runs_at_the_real_time_factor():
    pacer = RealTimePacer(2.0, sim_s=10.0, wall_s=100.0)
    # 1 sim s at 2x wants 0.5 wall s; 0.2 s have passed: sleep 0.3 s
    assert pacer.sleep_s(11.0, 100.2) == pytest.approx(0.3)
    assert pacer.sleep_s(11.0, 100.5) == pytest.approx(0.0)  # on time
    assert pacer.sleep_s(11.0, 100.55) == 0.0  # a little behind: no sleep, no re-anchor
    assert pacer.sleep_s(12.0, 100.55) == pytest.approx(0.45)  # still the first anchor


def test_falling_behind_re_anchors_instead_of_sprinting():
    pacer = RealTimePacer(1.0, sim_s=0.0, wall_s=0.0)
    behind = RESYNC_BEHIND_S + 0.4
    assert pacer.sleep_s(1.0, 1.0 + behind) == 0.0  # 0.5 s behind: re-anchored here
    # from the new anchor the next sim second takes a wall second again
    assert pacer.sleep_s(2.0, 1.0 + behind) == pytest.approx(1.0)


def test_zero_factor_runs_as_fast_as_possible():
    pacer = RealTimePacer(0.0, sim_s=0.0, wall_s=0.0)
    assert pacer.sleep_s(100.0, 0.0) == 0.0
