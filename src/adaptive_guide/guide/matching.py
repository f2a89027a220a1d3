"""Which place a spoken or typed name means, ROS-free (issue 14 item 1).

A name is first made comparable (:func:`normalise`): Unicode NFKD with the combining marks
dropped (accents: "Café" -> "cafe"), case-folded, every run of characters other than letters
and digits (underscores, hyphens, spaces, tabs) made one space. Then, in this order
(:meth:`PlaceMatcher.match`):

1. a stop word ("stop", "halt" by default): :data:`STOP` (the destination node holds the robot);
2. the whole normalised name of one place: that place;
3. a prefix of the names: one place starts with it: that place; several: ambiguous, refused
   with them;
4. a near miss: difflib's ratio (2 M / T, M matching characters, T both lengths) of the query
   against each name, and against the name cut to the query's length (so that "meting" finds
   "meeting room"; the cut needs ``min_prefix_chars``), at least ``near_miss_cutoff`` (0.8 by
   default: "kitchn" against "kitchen" is 0.92, one wrong letter in eight is 0.875, "lab" against
   "hall east" 0.33): the best place, unless a second one scores within
   ``ambiguity_margin`` of it (then ambiguous);
5. otherwise unknown, refused with the ``max_suggestions`` places of the highest ratio.

Input that is no name at all is refused before matching, with its reason: empty (or only
spaces), longer than ``max_input_chars`` (a 10 kB string is not a place name), or with control
characters other than tab and line breaks (which count as spaces).
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass, field

from adaptive_guide.params import param

#: the destination "stop": hold the robot where it is
STOP = "stop"

# outcomes of PlaceMatcher.match
MATCHED = "matched"
STOPPED = "stop"
AMBIGUOUS = "ambiguous"
UNKNOWN = "unknown"
INVALID = "invalid"

_SEPARATORS = re.compile(r"[^0-9a-z]+")
_ALLOWED_CONTROL = "\t\n\r"


@dataclass(frozen=True)
class MatchParams:
    """How names are matched (module doc)."""

    near_miss_cutoff: float = param(0.8, lo=0.0, hi=1.0)  # difflib ratio for a near miss
    # a second place this close to the best ratio makes a near miss ambiguous
    ambiguity_margin: float = param(0.05, lo=0.0, hi=1.0)
    min_prefix_chars: int = param(4, lo=1, hi=100)  # the cut-name near miss needs this many
    max_input_chars: int = param(200, lo=1, hi=100000)  # longer input is refused unread
    max_suggestions: int = param(3, lo=1, hi=20)  # names spoken with a refusal
    stop_words: list[str] = param(["stop", "halt"])


@dataclass(frozen=True)
class Match:
    """The outcome of one query: ``kind`` (MATCHED, STOPPED, AMBIGUOUS, UNKNOWN, INVALID),
    the place (MATCHED), the candidates (AMBIGUOUS: the tied ones; UNKNOWN: the nearest),
    the reason (INVALID) and how it matched (MATCHED: exact, prefix, near miss)."""

    kind: str
    place: str | None = None
    candidates: tuple[str, ...] = field(default_factory=tuple)
    reason: str = ""
    how: str = ""
    score: float = 0.0


def normalise(text: str) -> str:
    """``text`` made comparable: no accents, case-folded, separators one space, stripped."""
    decomposed = unicodedata.normalize("NFKD", text)
    plain = "".join(c for c in decomposed if not unicodedata.combining(c))
    return _SEPARATORS.sub(" ", plain.casefold()).strip()


def spoken_name(name: str) -> str:
    """A place key as it is said: underscores and hyphens as spaces ("lab_west" -> "lab west")."""
    return " ".join(name.replace("_", " ").replace("-", " ").split())


def invalid_reason(text: str, max_chars: int) -> str | None:
    """Why ``text`` cannot be a name (empty, too long, control characters), or None."""
    if len(text) > max_chars:
        return f"too long ({len(text)} characters, at most {max_chars})"
    bad = [c for c in text if unicodedata.category(c) == "Cc" and c not in _ALLOWED_CONTROL]
    if bad:
        return f"control characters in the name ({len(bad)}, first {bad[0]!r})"
    if not normalise(text):
        return "empty (no letters or digits)"
    return None


class PlaceMatcher:
    """Matches queries against a fixed set of place names (module doc)."""

    def __init__(self, names: Iterable[str], params: MatchParams | None = None):
        self.p = params or MatchParams()
        self.names = list(names)
        if not self.names:
            raise ValueError("a place matcher needs at least one place name")
        self.norm = {n: normalise(n) for n in self.names}
        clash = _duplicates(self.norm)
        if clash:
            raise ValueError(f"places {clash} have the same name once normalised")
        self.stop_words = {normalise(w) for w in self.p.stop_words}

    def match(self, text: str) -> Match:
        """What ``text`` means (module doc)."""
        why = invalid_reason(text, self.p.max_input_chars)
        if why is not None:
            return Match(INVALID, reason=why)
        q = normalise(text)
        if q in self.stop_words:
            return Match(STOPPED, how="stop word")
        for name, n in self.norm.items():
            if n == q:
                return Match(MATCHED, name, how="exact", score=1.0)
        prefixed = [name for name, n in self.norm.items() if n.startswith(q)]
        if len(prefixed) == 1:
            return Match(MATCHED, prefixed[0], how="prefix", score=1.0)
        if prefixed:
            return Match(AMBIGUOUS, candidates=tuple(prefixed[: self.p.max_suggestions]))
        return self._near_miss(q)

    def score(self, q: str, name: str) -> float:
        """difflib ratio of normalised ``q`` against ``name`` (and its cut to len(q))."""
        n = self.norm[name]
        best = difflib.SequenceMatcher(None, q, n).ratio()
        if len(q) >= self.p.min_prefix_chars and len(n) > len(q):
            best = max(best, difflib.SequenceMatcher(None, q, n[: len(q)]).ratio())
        return best

    def _near_miss(self, q: str) -> Match:
        ranked = sorted(self.names, key=lambda name: -self.score(q, name))
        scores = [self.score(q, name) for name in ranked]
        best = scores[0]
        if best >= self.p.near_miss_cutoff:
            tied = [
                n for n, s in zip(ranked, scores, strict=True) if best - s < self.p.ambiguity_margin
            ]
            if len(tied) == 1:
                return Match(MATCHED, ranked[0], how="near miss", score=best)
            return Match(AMBIGUOUS, candidates=tuple(tied[: self.p.max_suggestions]), score=best)
        return Match(UNKNOWN, candidates=tuple(ranked[: self.p.max_suggestions]), score=best)


def _duplicates(norm: dict[str, str]) -> list[str]:
    seen: dict[str, str] = {}
    for name, n in norm.items():
        if n in seen:
            return [seen[n], name]
        seen[n] = name
    return []
