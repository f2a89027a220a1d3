"""scripts/guide's keys, ROS-free (issue 14 item 4): a few keys in, what to print, say and send.

The places are numbered in the file's order; place i (1-based) has key ``PICK_KEYS[i - 1]``:
1..9, 0 for the tenth, then the letters a..z without q (quit). One key picks a place (it is
printed and said: "3, corridor south middle. Enter to go, Escape to cancel."), Enter confirms
it (the place's name is sent on /guide/destination), Escape cancels the pick, space sends
"stop" at any time (no confirmation: stopping must be one key), ``?`` reads the places again,
q quits. Other keys are answered with a short line, never an error.

:func:`split_keys` turns the bytes of a terminal in cbreak mode into these key names: Enter is
CR or LF, Escape a lone ESC; an escape sequence (arrow and function keys: ESC [ ... or ESC O x)
is one ignored key, not an Escape.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from adaptive_guide.guide.matching import spoken_name

PICK_KEYS = "1234567890abcdefghijklmnoprstuvwxyz"
ENTER, ESCAPE, SPACE, QUIT, HELP, IGNORED = "enter", "escape", "space", "quit", "help", "ignored"
STOP_COMMAND = "stop"


@dataclass
class KeyOutput:
    """What one key does: lines to print, sentences to say, a /guide/destination text to send
    (or None), and whether to quit."""

    print: list[str] = field(default_factory=list)
    say: list[str] = field(default_factory=list)
    send: str | None = None
    quit: bool = False


class GuideKeys:
    """The pick / confirm / cancel / stop state (module doc)."""

    def __init__(self, places: list[str]):
        if not places:
            raise ValueError("no places to choose from")
        self.places = list(places)[: len(PICK_KEYS)]
        self.dropped = len(places) - len(self.places)  # places without a key (more than 35)
        self.picked: int | None = None

    def listing(self) -> KeyOutput:
        """The places with their keys, printed and said."""
        lines = [f"  {PICK_KEYS[i]}  {spoken_name(n)}" for i, n in enumerate(self.places)]
        if self.dropped:
            lines.append(f"  ({self.dropped} more places have no key: say their name instead)")
        lines.append("  key: pick   Enter: go   Esc: cancel   space: STOP   ?: list   q: quit")
        items = "; ".join(f"{PICK_KEYS[i]}, {spoken_name(n)}" for i, n in enumerate(self.places))
        said = f"Places: {items}. Press a number, then Enter. Space stops."
        return KeyOutput(print=["Places:", *lines], say=[said])

    def on_key(self, key: str) -> KeyOutput:
        """One key: a character, or ENTER, ESCAPE, SPACE, QUIT, IGNORED."""
        if key == SPACE:
            self.picked = None
            return KeyOutput(print=["STOP sent"], send=STOP_COMMAND)
        if key == QUIT or key == "q":
            return KeyOutput(print=["bye"], quit=True)
        if key == ENTER:
            return self._confirm()
        if key == ESCAPE:
            if self.picked is None:
                return KeyOutput(print=["nothing to cancel"])
            name = spoken_name(self.places[self.picked])
            self.picked = None
            return KeyOutput(print=[f"cancelled: {name}"], say=["Cancelled."])
        if key in ("?", HELP):
            return self.listing()
        k = key.lower()
        if len(k) == 1 and k in PICK_KEYS[: len(self.places)]:
            self.picked = PICK_KEYS.index(k)
            name = spoken_name(self.places[self.picked])
            return KeyOutput(
                print=[f"picked {k}: {name}  (Enter: go, Esc: cancel)"],
                say=[f"{k}, {name}. Enter to go, Escape to cancel."],
            )
        if key == IGNORED:
            return KeyOutput()
        shown = key if key.isprintable() else repr(key)
        return KeyOutput(print=[f"key {shown}: no place has it (? lists them)"])

    def _confirm(self) -> KeyOutput:
        if self.picked is None:
            return KeyOutput(
                print=["pick a place first (? lists them)"],
                say=["Pick a place by its number first."],
            )
        name = self.places[self.picked]
        self.picked = None
        return KeyOutput(print=[f"going to {spoken_name(name)}"], send=name)


def split_keys(data: bytes) -> list[str]:
    """Terminal bytes (cbreak mode) -> key names (module doc); undecodable bytes are IGNORED."""
    keys: list[str] = []
    i = 0
    while i < len(data):
        b = data[i]
        if b == 0x1B:
            j = _escape_end(data, i)
            keys.append(ESCAPE if j == i + 1 else IGNORED)
            i = j
            continue
        if b in (0x0D, 0x0A):
            keys.append(ENTER)
        elif b == 0x20:
            keys.append(SPACE)
        elif b in (0x03, 0x04):  # Ctrl-C, Ctrl-D
            keys.append(QUIT)
        elif 0x21 <= b < 0x7F:
            keys.append(chr(b))
        else:
            keys.append(IGNORED)
        i += 1
    return keys


def _escape_end(data: bytes, i: int) -> int:
    """The index after the escape sequence that starts at ``data[i]`` (ESC), i + 1 alone."""
    if i + 1 >= len(data):
        return i + 1
    nxt = data[i + 1]
    if nxt == ord("["):  # CSI: parameters, then a final byte 0x40..0x7e
        j = i + 2
        while j < len(data) and not 0x40 <= data[j] <= 0x7E:
            j += 1
        return min(j + 1, len(data))
    if nxt == ord("O"):  # SS3: one more byte (F1-F4, some arrow keys)
        return min(i + 3, len(data))
    return i + 1
