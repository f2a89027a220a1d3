"""scripts/guide's key handling (issue 14 item 4), ROS-free."""

from __future__ import annotations

import pytest

from adaptive_guide.guide.keys import (
    ENTER,
    ESCAPE,
    IGNORED,
    QUIT,
    SPACE,
    GuideKeys,
    split_keys,
)

NAMES = ["lab_west", "meeting_room", "hall_east"]


def test_listing_numbers_the_places_and_says_them():
    out = GuideKeys(NAMES).listing()
    assert out.print[1:4] == ["  1  lab west", "  2  meeting room", "  3  hall east"]
    assert out.say == [
        "Places: 1, lab west; 2, meeting room; 3, hall east. Press a number, then Enter. "
        "Space stops."
    ]
    assert out.send is None


def test_pick_then_enter_sends_the_name_once():
    k = GuideKeys(NAMES)
    out = k.on_key("2")
    assert out.send is None and out.say == ["2, meeting room. Enter to go, Escape to cancel."]
    out = k.on_key(ENTER)
    assert out.send == "meeting_room" and out.print == ["going to meeting room"]
    again = k.on_key(ENTER)  # the pick was used
    assert again.send is None and again.say == ["Pick a place by its number first."]


def test_escape_cancels_the_pick():
    k = GuideKeys(NAMES)
    k.on_key("3")
    out = k.on_key(ESCAPE)
    assert out.print == ["cancelled: hall east"] and out.say == ["Cancelled."]
    assert k.on_key(ENTER).send is None
    assert k.on_key(ESCAPE).print == ["nothing to cancel"]


def test_space_stops_at_once_and_drops_the_pick():
    k = GuideKeys(NAMES)
    k.on_key("1")
    assert k.on_key(SPACE).send == "stop"
    assert k.on_key(ENTER).send is None


def test_other_keys_are_answered_not_sent():
    k = GuideKeys(NAMES)
    for key in ("7", "z", "\x07"):
        out = k.on_key(key)
        assert out.send is None and "no place has it" in out.print[0]
    assert k.on_key(IGNORED).print == []
    assert k.on_key("q").quit and k.on_key(QUIT).quit


def test_more_than_ten_places_use_letters_and_no_q():
    names = [f"room_{i}" for i in range(40)]
    k = GuideKeys(names)
    assert len(k.places) == 35 and k.dropped == 5
    k.on_key("0")
    assert k.on_key(ENTER).send == "room_9"
    k.on_key("p")  # a, b, ..., o, p: o is the 25th, p (q skipped) the 26th place
    assert k.on_key(ENTER).send == "room_25"
    assert "5 more places have no key" in k.listing().print[-2]


@pytest.mark.parametrize(
    ("data", "keys"),
    [
        (b"2\r", ["2", ENTER]),
        (b"2\n", ["2", ENTER]),
        (b"\x1b", [ESCAPE]),
        (b"\x1b\x1b", [ESCAPE, ESCAPE]),
        (b"\x1b[A3", [IGNORED, "3"]),  # an arrow key is not an Escape
        (b"\x1b[15~ ", [IGNORED, SPACE]),
        (b"\x1bOP", [IGNORED]),
        (b"\x03", [QUIT]),
        (b"\xc3\xa9", [IGNORED, IGNORED]),
    ],
)
def test_split_keys(data, keys):
    assert split_keys(data) == keys
