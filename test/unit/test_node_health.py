"""node_health.NodeHealth: the /diagnostics health of a node (issue 15 item 4)."""

from __future__ import annotations

import pytest

from adaptive_guide.node_health import OK, WARN, NodeHealth


def values(report) -> dict[str, str]:
    return dict(report.values)


def test_rate_over_the_window_and_stale_after_silence():
    h = NodeHealth("n", window_s=5.0)
    h.add_input("/scan", stale_s=0.5)
    for i in range(101):  # 25 Hz for 4 s
        h.arrived("/scan", 10.0 + i * 0.04)
    r = h.report(14.1)
    assert h.rate_hz("/scan", 14.1) == pytest.approx(25.0)
    assert r.level == OK and r.message == "ok" and r.stale == []
    assert values(r)["/scan age_s"] == "0.10" and values(r)["/scan count"] == "101"
    # 0.6 s of silence: stale; the window still holds 4.5 s of the old arrivals
    r = h.report(14.6)
    assert r.level == WARN and r.stale == ["/scan"] and r.message == "stale: /scan"
    # after the window, no rate at all
    assert h.rate_hz("/scan", 20.0) == 0.0


def test_a_stream_never_heard_is_stale_an_event_input_never():
    h = NodeHealth("n")
    h.add_input("/odom", stale_s=0.2)
    h.add_input("/move_base_simple/goal")  # event input
    r = h.report(3.0)
    assert r.stale == ["/odom"] and values(r)["/odom age_s"] == "never"
    assert values(r)["/move_base_simple/goal rate_hz"] == "0.00"
    h.arrived("/odom", 3.0)
    assert h.report(3.1).level == OK


def test_an_error_is_held_then_released_and_stays_the_last_error():
    h = NodeHealth("n", error_hold_s=10.0)
    h.error("non-finite pose\nrefused", 5.0)
    r = h.report(6.0)
    assert r.level == WARN and r.message == "error: non-finite pose refused"
    assert values(r)["errors"] == "1" and values(r)["last_error_age_s"] == "1.00"
    r = h.report(15.5)
    assert r.level == OK and values(r)["last_error"] == "non-finite pose refused"
    h.error("x" * 500, 16.0)
    assert len(h.last_error) == 200 and h.errors == 2


def test_a_clock_that_goes_back_clears_the_arrivals():
    h = NodeHealth("n", window_s=5.0)
    h.add_input("/clock_fed", stale_s=1.0)
    for t in (100.0, 100.1, 100.2):
        h.arrived("/clock_fed", t)
    h.arrived("/clock_fed", 0.5)  # the emulator restarted its clock
    assert h.rate_hz("/clock_fed", 0.5) == 0.0
    h.arrived("/clock_fed", 0.6)
    assert h.rate_hz("/clock_fed", 0.6) == pytest.approx(10.0)
    h.arrived("/clock_fed", float("nan"))  # ignored
    assert h.inputs["/clock_fed"].count == 5


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="window_s"):
        NodeHealth("n", window_s=0.0)
    with pytest.raises(ValueError, match="stale_s"):
        NodeHealth("n").add_input("/x", stale_s=-1.0)
