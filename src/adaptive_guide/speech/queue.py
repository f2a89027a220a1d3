"""The speech node's sentence queue, ROS-free: what is said next, and what is refused or dropped.

A /speech/say text is plain (spoken with ``default_priority``) or starts with a priority
prefix ``[safety] ``, ``[guidance] `` or ``[info] `` (any other bracket is plain text). The
queue serves the most urgent priority first, the oldest first within one; it starts a
sentence only when the previous one has ended plus ``min_gap_s``, and, except for safety
sentences, only while fewer than ``max_per_minute`` have started in the last 60 s (the rate
limit). A sentence still waiting ``max_age_<priority>_s`` after its arrival is stale and
dropped: "turn left in 2 metres" heard late is worse than not heard. A text already waiting
is not queued twice. Refused: empty, longer than ``max_chars``, control characters.

Times are the graph's clock (sim time) in seconds; the time a sentence takes to say is its
WAV's length, counted on the same clock.
"""

from __future__ import annotations

import heapq
import itertools
import unicodedata
from collections import deque
from dataclasses import dataclass, field

from adaptive_guide.speech.params import PRIORITIES, SpeechParams

RATE_WINDOW_S = 60.0  # max_per_minute counts the starts within this window


@dataclass(frozen=True)
class Sentence:
    """One sentence to say: its priority (see PRIORITIES), text and arrival time [s]."""

    priority: str
    text: str
    received_s: float

    @property
    def rank(self) -> int:
        """0 = most urgent."""
        return PRIORITIES.index(self.priority)


@dataclass(frozen=True)
class Refusal:
    """A /speech/say text that is not spoken, and why (for the log line)."""

    reason: str


def parse_say(raw: object, default_priority: str, max_chars: int) -> tuple[str, str] | Refusal:
    """A /speech/say text -> (priority, text) or the reason it is refused.

    "[safety] stop" -> ("safety", "stop"); "hello" -> (default_priority, "hello"). The text is
    stripped of surrounding blanks; control characters (tabs and newlines too: one sentence is
    one line) anywhere are refused rather than cleaned, so that nothing unseen reaches espeak-ng.
    """
    if not isinstance(raw, str):
        return Refusal(f"not a string ({type(raw).__name__})")
    if len(raw) > max_chars + 16:  # before any scan: a 10 kB text costs nothing more
        return Refusal(f"{len(raw)} characters, more than max_chars {max_chars}")
    priority, text = default_priority, raw.strip()
    if text.startswith("["):
        tag, _, rest = text[1:].partition("]")
        if tag.strip().lower() in PRIORITIES:
            priority, text = tag.strip().lower(), rest.strip()
    bad = [c for c in text if unicodedata.category(c) in ("Cc", "Cf", "Cs", "Co", "Cn")]
    if bad:
        return Refusal(f"control or unassigned character U+{ord(bad[0]):04X} in the text")
    if not text:
        return Refusal("empty text")
    if len(text) > max_chars:
        return Refusal(f"{len(text)} characters, more than max_chars {max_chars}")
    if not any(c.isalnum() for c in text):
        return Refusal("no letter or digit to say")
    return priority, text


@dataclass
class SpeechQueue:
    """The queue's state; :meth:`offer` adds, :meth:`pop_due` hands out the next sentence."""

    p: SpeechParams
    _heap: list[tuple[int, float, int, Sentence]] = field(default_factory=list)
    _seq: itertools.count = field(default_factory=itertools.count)
    _starts: deque[float] = field(default_factory=deque)  # start times within RATE_WINDOW_S
    busy_until_s: float = -float("inf")  # the current sentence's end + min_gap_s
    speaking: str = ""  # the priority of the sentence started last
    _last_start_s: float = -float("inf")
    dropped: list[tuple[Sentence, str]] = field(default_factory=list)  # (sentence, why): drain

    def offer(self, raw: object, now_s: float) -> Sentence | Refusal:
        """Queue a /speech/say text received at ``now_s``; the queued sentence or a refusal."""
        parsed = parse_say(raw, self.p.default_priority, self.p.max_chars)
        if isinstance(parsed, Refusal):
            return parsed
        priority, text = parsed
        if any(s.text == text for *_, s in self._heap):
            return Refusal("the same text is already waiting")
        s = Sentence(priority, text, now_s)
        heapq.heappush(self._heap, (s.rank, now_s, next(self._seq), s))
        if len(self._heap) > self.p.max_queue:
            worst = max(self._heap, key=lambda e: (e[0], -e[1]))  # least urgent, newest
            self._heap.remove(worst)
            heapq.heapify(self._heap)
            self.dropped.append((worst[3], f"queue full ({self.p.max_queue})"))
            if worst[3] is s:
                return Refusal(f"queue full ({self.p.max_queue}) with more urgent sentences")
        return s

    def __len__(self) -> int:
        return len(self._heap)

    def _drop_stale(self, now_s: float) -> None:
        keep = []
        for e in self._heap:
            s = e[3]
            age = now_s - s.received_s
            if age > self.p.max_age_s(s.priority):
                self.dropped.append((s, f"stale ({age:.1f} s old)"))
            elif age < -1.0:  # the clock went back (a sim restart): its age is unknown
                self.dropped.append((s, "the clock went back"))
            else:
                keep.append(e)
        if len(keep) != len(self._heap):
            self._heap = keep
            heapq.heapify(self._heap)

    def rate_limited(self, now_s: float) -> bool:
        """True while max_per_minute sentences have started in the last 60 s."""
        while self._starts and (now_s - self._starts[0] > RATE_WINDOW_S or self._starts[0] > now_s):
            self._starts.popleft()
        return len(self._starts) >= self.p.max_per_minute

    def pop_due(self, now_s: float) -> Sentence | None:
        """The sentence to start now, or None (nothing waiting, still speaking, rate limit).

        Stale sentences are dropped first (into ``dropped``). While the rate limit holds, only
        a safety sentence may start; the others wait (and may go stale).
        """
        self._drop_stale(now_s)
        if now_s < self._last_start_s:  # the clock went back (a sim restart): not busy
            self.busy_until_s, self._last_start_s = now_s, now_s
        if not self._heap:
            return None
        head = self._heap[0][3]
        # a safety sentence cuts in on a less urgent one (the worker stops its playback)
        preempts = head.priority == "safety" and self.speaking != "safety"
        if now_s < self.busy_until_s and not preempts:
            return None
        if self.rate_limited(now_s) and head.priority != "safety":
            return None
        return heapq.heappop(self._heap)[3]

    def pop_waiting(self, now_s: float) -> Sentence | None:
        """The most urgent sentence still fresh, whether or not it is due (the last ones at
        shutdown: written, not heard)."""
        self._drop_stale(now_s)
        return heapq.heappop(self._heap)[3] if self._heap else None

    def started(self, s: Sentence, now_s: float, duration_s: float) -> None:
        """``s`` started at ``now_s`` and lasts ``duration_s`` [s]: the next waits for it.
        Safety sentences do not count toward the rate limit."""
        if s.priority != "safety":
            self._starts.append(now_s)
        self.speaking, self._last_start_s = s.priority, now_s
        self.busy_until_s = now_s + max(0.0, duration_s) + self.p.min_gap_s

    def drain_dropped(self) -> list[tuple[Sentence, str]]:
        """The sentences dropped since the last call (for the log)."""
        out, self.dropped = self.dropped, []
        return out
