"""The speech queue (speech/queue.py): priorities, rate limit, staleness, refusals."""

from __future__ import annotations

import dataclasses

import pytest

from adaptive_guide.params import ParamError, from_mapping, load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT
from adaptive_guide.speech import SpeechParams
from adaptive_guide.speech.queue import Refusal, Sentence, SpeechQueue, parse_say

P = SpeechParams()


def q(**kw) -> SpeechQueue:
    return SpeechQueue(dataclasses.replace(P, **kw))


def test_config_file_loads_every_key():
    p = load_yaml(SpeechParams, PACKAGE_ROOT / "config" / "speech.yaml", "/speech")
    assert p.default_priority == "info" and p.max_age_safety_s == 3.0


def test_bad_params_name_the_key():
    with pytest.raises(ParamError, match="/speech: default_priority"):
        from_mapping(SpeechParams, {"default_priority": "loud"}, "/speech")
    with pytest.raises(ParamError, match="/speech/rate_wpm"):
        from_mapping(SpeechParams, {"rate_wpm": 20}, "/speech")
    with pytest.raises(ParamError, match="language"):
        from_mapping(SpeechParams, {"language": "--help"}, "/speech")


def test_prefix_sets_priority_plain_text_takes_the_default():
    assert parse_say("[safety] please take the handle", "info", 300) == (
        "safety",
        "please take the handle",
    )
    assert parse_say("  [Guidance]turn left ", "info", 300) == ("guidance", "turn left")
    assert parse_say("going to the kitchen", "info", 300) == ("info", "going to the kitchen")
    # an unknown bracket is part of a plain sentence
    assert parse_say("[kitchen] is near", "guidance", 300) == ("guidance", "[kitchen] is near")


@pytest.mark.parametrize(
    "raw, why",
    [
        ("", "empty"),
        ("   ", "empty"),
        ("[safety]   ", "empty"),
        ("x" * 10_000, "more than max_chars"),
        ("stop\x00now", "U+0000"),
        ("turn\nleft", "U+000A"),
        ("bell\x07", "U+0007"),
        ("esc \x1b[31m red", "U+001B"),
        ("zero\u200bwidth", "U+200B"),
        ("?!...", "no letter"),
        (None, "not a string"),
    ],
)
def test_bad_texts_are_refused_with_a_reason(raw, why):
    out = parse_say(raw, "info", 300)
    assert isinstance(out, Refusal) and why in out.reason


def test_safety_first_then_guidance_then_info_oldest_first_within_one():
    s = q(min_gap_s=0.0)
    s.offer("info one", 0.0)
    s.offer("[guidance] guidance one", 0.1)
    s.offer("info two", 0.2)
    s.offer("[safety] safety one", 0.3)
    s.offer("[guidance] guidance two", 0.4)
    order = []
    t = 1.0
    while (n := s.pop_due(t)) is not None:
        order.append(n.text)
        s.started(n, t, 0.0)
    assert order == ["safety one", "guidance one", "guidance two", "info one", "info two"]


def test_next_sentence_waits_for_the_end_plus_the_gap():
    s = q(min_gap_s=0.3)
    s.offer("first", 0.0)
    s.offer("second", 0.0)
    first = s.pop_due(0.0)
    s.started(first, 0.0, 1.5)  # 1.5 s long
    assert s.pop_due(1.79) is None
    assert s.pop_due(1.81).text == "second"


def test_safety_cuts_in_while_a_less_urgent_sentence_plays():
    s = q()
    s.offer("a long info sentence", 0.0)
    s.started(s.pop_due(0.0), 0.0, 5.0)
    s.offer("[guidance] turn left now", 1.0)
    assert s.pop_due(1.0) is None  # guidance waits for the end
    s.offer("[safety] please take the handle", 1.0)
    assert s.pop_due(1.0).text == "please take the handle"


def test_rate_limit_holds_back_all_but_safety():
    s = q(max_per_minute=3, min_gap_s=0.0, max_age_info_s=600.0)
    t = 0.0
    for i in range(3):
        s.offer(f"info {i}", t)
        s.started(s.pop_due(t), t, 1.0)
        t += 2.0
    s.offer("info 3", t)
    assert s.pop_due(t) is None  # 3 started within 60 s
    s.offer("[safety] emergency stop", t)
    n = s.pop_due(t)
    assert n.text == "emergency stop"
    s.started(n, t, 1.0)  # safety does not count
    assert s.pop_due(59.9) is None  # the first start (t = 0) is still within the window
    assert s.pop_due(60.1).text == "info 3"


def test_stale_sentences_are_dropped_by_their_own_age():
    s = q()
    s.offer("[guidance] turn left in 2 metres", 0.0)
    s.offer("[safety] stopping", 0.0)
    s.offer("going to the kitchen", 0.0)
    s.started(Sentence("info", "x", 0.0), 0.0, 5.0)  # something else speaks for 5 s
    # at 5.3 s: safety (3 s) and guidance (4 s) went stale, info (15 s) did not
    got = s.pop_due(5.31)
    assert got.text == "going to the kitchen"
    dropped = {d.text: why for d, why in s.drain_dropped()}
    assert set(dropped) == {"turn left in 2 metres", "stopping"}
    assert "stale (5.3 s old)" in dropped["stopping"]
    assert s.drain_dropped() == []


def test_same_text_is_not_queued_twice_and_queue_full_drops_the_least_urgent():
    s = q(max_queue=3)
    assert isinstance(s.offer("hello", 0.0), Sentence)
    assert isinstance(s.offer("hello", 0.1), Refusal)
    s.offer("[guidance] g", 0.2)
    s.offer("[safety] s", 0.3)
    s.offer("[safety] s2", 0.4)  # a 4th: the info "hello" goes
    assert len(s) == 3
    assert [d.text for d, _ in s.drain_dropped()] == ["hello"]
    out = s.offer("newest info", 0.5)  # the least urgent itself: refused
    assert isinstance(out, Refusal) and "queue full" in out.reason


def test_clock_going_back_drops_waiting_and_clears_busy():
    s = q()
    s.offer("before the restart", 100.0)
    s.started(Sentence("info", "x", 100.0), 100.0, 2.0)
    assert s.pop_due(1.0) is None  # sim restarted at 0: the waiting one has an unknown age
    assert [why for _, why in s.drain_dropped()] == ["the clock went back"]
    s.offer("after", 1.0)
    assert s.pop_due(1.0).text == "after"  # not busy until t = 102


def test_pop_waiting_ignores_busy_and_rate_but_not_staleness():
    s = q(max_per_minute=1)
    s.offer("first", 0.0)
    s.started(s.pop_due(0.0), 0.0, 5.0)
    s.offer("[guidance] old", 0.0)
    s.offer("new", 4.5)
    assert s.pop_due(4.5) is None  # busy and rate limited
    assert s.pop_waiting(4.5).text == "new"  # the guidance one is 4.5 s old: stale
    assert [d.text for d, _ in s.drain_dropped()] == ["old"]
    assert s.pop_waiting(4.5) is None
