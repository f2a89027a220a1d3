"""The cues the guided person hears, ROS-free: each from the topic that knows it.

- starting and the distance: the first global plan of a new goal -> "starting, 24 metres to go"
  (its length along the plan);
- turns ahead: :func:`find_turns` on the global plan; a turn is said once, when the base is
  within the lead of it along the plan ("turn left in 2 metres"): ``turn_announce_m``, or on a
  faster walk the distance covered while the sentence is said and the person gets ready
  (speed x (``turn_speech_s`` + ``turn_reaction_s``)). A bend within ``turn_arm_m`` of the
  plan's start (the base inside a corner it is taking) or of its end (the last cells toward
  the goal's pose: on Willow the approach to hall east's -45 deg came and went between 1 Hz
  replans and was said "in 1 metre") is no turn to walk;
- holds from /obstacle_avoidance/status (ACTIVE with ``hold: <reason>``, the planner's and the
  TTC guard's texts) -> "waiting: someone is crossing", and "going on" when the hold ends;
- stops and slow-downs from /safety/state (``stop: <reasons>``, ``slow: ...``, ``estop``): the
  grip released -> "please take the handle", and so on (:func:`safety_sentence`);
- arrival and failure from the status (SUCCEEDED, ABORTED), unless a destination node is up
  (a /guide/places seen): it says those itself, with the place's name.

No cue (its key) is said again within ``repeat_window_s``. Each cue carries a priority of
:data:`~adaptive_guide.speech.params.PRIORITIES`; the node sends it as "[priority] text".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from adaptive_guide.geometry import wrap_angle
from adaptive_guide.speech.params import SpeechCuesParams

# actionlib_msgs/GoalStatus codes the planner uses
ACTIVE, SUCCEEDED, ABORTED = 1, 3, 4


@dataclass(frozen=True)
class Cue:
    """A sentence for /speech/say: ``key`` is what the repetition rule compares."""

    key: str
    priority: str
    text: str

    def message(self) -> str:
        """The /speech/say text: "[priority] text"."""
        return f"[{self.priority}] {self.text}"


@dataclass(frozen=True)
class Turn:
    """A turn of the plan: its arc length from the plan's start [m], where it is (plan frame,
    [m]) and its heading change [rad] (> 0 left, counter-clockwise, REP-103)."""

    s_m: float
    x_m: float
    y_m: float
    angle_rad: float

    @property
    def side(self) -> str:
        return "left" if self.angle_rad > 0 else "right"


def resample(xy: np.ndarray, spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    """A polyline (N, 2) as points every ``spacing_m`` along it, and their arc lengths [m]."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    seg = np.hypot(*np.diff(xy, axis=0).T) if len(xy) > 1 else np.zeros(0)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if len(xy) < 2 or s[-1] <= 0.0:
        return xy[:1], s[:1]
    grid = np.arange(0.0, s[-1], spacing_m)
    grid = np.append(grid, s[-1]) if s[-1] - grid[-1] > 1e-9 else grid
    return np.column_stack([np.interp(grid, s, xy[:, 0]), np.interp(grid, s, xy[:, 1])]), grid


def find_turns(
    xy: np.ndarray, spacing_m: float = 0.2, arm_m: float = 1.0, min_turn_rad: float = 0.8
) -> list[Turn]:
    """The turns of a plan (N, 2) sharper than ``min_turn_rad``, in order along it.

    The plan is resampled every ``spacing_m``; at each point the bend is the angle between the
    chord over the ``arm_m`` before it and the chord over the ``arm_m`` after it (fewer near the
    ends), so that a grid planner's stair steps of a few cells average out. A run of points
    bent by over half of ``min_turn_rad`` with one sign is one bend: a grid path turns a corner
    in two 45° steps a metre apart, which a person walks as one turn. Its angle is the heading
    change from the chord before the run to the chord after it; a bend of at least
    ``min_turn_rad`` is a turn, placed at its sharpest point.
    """
    pts, s = resample(xy, spacing_m)
    n = len(pts)
    k = max(1, round(arm_m / spacing_m))
    if n < 5:
        return []

    def heading(a: int, b: int) -> float:
        d = pts[b] - pts[a]
        return math.atan2(d[1], d[0])

    delta = np.zeros(n)
    for i in range(2, n - 2):
        delta[i] = wrap_angle(heading(i, min(n - 1, i + k)) - heading(max(0, i - k), i))
    bend = 0.5 * min_turn_rad
    turns: list[Turn] = []
    i = 0
    while i < n:
        if abs(delta[i]) < bend:
            i += 1
            continue
        j, sign = i, np.sign(delta[i])
        while j + 1 < n and abs(delta[j + 1]) >= bend and np.sign(delta[j + 1]) == sign:
            j += 1
        angle = wrap_angle(heading(j, min(n - 1, j + k)) - heading(max(0, i - k), i))
        if abs(angle) >= min_turn_rad and np.sign(angle) == sign:
            m = i + int(np.argmax(np.abs(delta[i : j + 1])))
            turns.append(Turn(float(s[m]), float(pts[m, 0]), float(pts[m, 1]), float(angle)))
        i = j + 1
    return turns


def metres(d_m: float) -> str:
    """A spoken distance: "1 metre", "24 metres" (whole metres, at least 1)."""
    n = max(1, round(d_m))
    return f"{n} metre" if n == 1 else f"{n} metres"


# /safety/state reasons (safety/supervisor.py) -> what the person hears, in order of urgency
_SAFETY_REASONS = (
    ("grip released", "please take the handle"),
    ("hand force", "stopping: you are pulling hard"),
    ("person stopped", "stopping: you have stopped"),
    ("stepped aside", "stopping: you stepped aside"),
    ("tracker coasting", "slowing down: I can hardly see you"),
    ("tracker", "stopping: I cannot see you"),
    ("silent", "stopping: a sensor is not answering"),
)


#: said at once, without waiting ``announce_after_s``: the person can act on them now
IMMEDIATE = frozenset({"safety:grip released", "safety:estop"})


def safety_sentence(state: str) -> Cue | None:
    """A /safety/state text -> the cue for it (None for ``ok`` and the start-up's "no X yet")."""
    state = state.strip()
    if state == "estop":
        return Cue("safety:estop", "safety", "emergency stop")
    level, _, reasons = state.partition(":")
    if level not in ("stop", "slow"):
        return None
    parts = [r.strip() for r in reasons.split(";") if r.strip()]
    # "no scan_front yet": the graph is starting, nothing the person can act on
    parts = [r for r in parts if not (r.startswith("no ") and r.endswith(" yet"))]
    if not parts:
        return None
    for pattern, text in _SAFETY_REASONS:
        if any(pattern in r for r in parts):
            return Cue(f"safety:{pattern}", "safety" if level == "stop" else "guidance", text)
    return Cue(f"safety:{level}", "safety", "stopping" if level == "stop" else "slowing down")


def hold_sentence(text: str) -> str | None:
    """An ACTIVE status's hold or replanning text -> what the person hears (None: nothing)."""
    t = text.strip().lower()
    if t.startswith("hold:"):
        reason = t[len("hold:") :].strip()
        if reason.startswith("ttc guard releasing"):
            return None
        if "yielding" in reason:
            return "waiting: someone is crossing"
        if "in the way" in reason:
            return "waiting: someone is in the way"
        if reason.startswith("ttc"):
            return "waiting: someone is coming close"
        return "waiting"
    if "in collision" in t and "holding" in t:
        return "waiting: the way is blocked"
    if t.startswith("replanning"):
        return "finding another way"
    return None


@dataclass
class _Episode:
    """A stop, slow-down or hold in progress: said once it has lasted ``announce_after_s``."""

    cue: Cue | None = None  # what to say about it (the latest reason)
    since_s: float = 0.0  # when it began [s]
    said: str = ""  # the key of the cue said in this episode ("" = none yet)


@dataclass
class SpeechCues:
    """The cue logic; each ``on_*`` returns the cues to say now (after the repetition rule).
    :meth:`on_tick` (the node's timer) says the stops and holds that have lasted long enough."""

    p: SpeechCuesParams
    destination_node: bool = False  # a /guide/places seen: it says the goal events
    _said: dict[str, float] = field(default_factory=dict)  # key -> last time said [s]
    _goal: str = ""  # the goal id in progress
    _status: int | None = None
    _waiting_plan: bool = False  # a new goal's first plan gives "starting, N metres to go"
    _hold: _Episode = field(default_factory=_Episode)  # from /obstacle_avoidance/status
    _stop: _Episode = field(default_factory=_Episode)  # from /safety/state
    _safety_ok_seen: bool = False  # /safety/state has been "ok" once: start-up is over
    _plan: np.ndarray | None = None  # resampled (M, 2) in the plan's frame
    _plan_s: np.ndarray | None = None
    _turns: list[Turn] = field(default_factory=list)
    _announced: list[Turn] = field(default_factory=list)  # turns said (plan frame)
    plan_frame: str = ""
    _plan_time_s: float = -math.inf  # when the last plan arrived
    _last_pose: tuple[float, float, float] | None = None  # t [s], x [m], y [m] (plan frame)
    speed_mps: float = 0.0  # the base's speed, a mean over speed_window_s [m/s]

    def _emit(self, now_s: float, cues: list[Cue]) -> list[Cue]:
        out = []
        for c in cues:
            last = self._said.get(c.key)
            if last is not None and 0.0 <= now_s - last < self.p.repeat_window_s:
                continue
            self._said[c.key] = now_s
            out.append(c)
        return out

    def _begin(self, ep: _Episode, now_s: float, cue: Cue) -> None:
        if ep.cue is None:
            ep.since_s = now_s
        ep.cue = cue

    def _end(self, ep: _Episode, going_on: bool = True) -> list[Cue]:
        """The episode is over: "going on" if anything was said about it."""
        was_said = ep.said
        ep.cue, ep.said = None, ""
        return [Cue("going on", "guidance", "going on")] if was_said and going_on else []

    def _due(self, ep: _Episode, now_s: float) -> list[Cue]:
        c = ep.cue
        if c is None or c.key == ep.said:
            return []
        if c.key not in IMMEDIATE and now_s - ep.since_s < self.p.announce_after_s:
            return []
        out = self._emit(now_s, [c])
        if out:
            ep.said = c.key
        return out

    def on_tick(self, now_s: float) -> list[Cue]:
        """The stops and holds due now (they have lasted ``announce_after_s``)."""
        return self._due(self._stop, now_s) + self._due(self._hold, now_s)

    def on_places(self) -> None:
        """A destination node is up (it published /guide/places)."""
        self.destination_node = True

    def on_status(self, now_s: float, goal_id: str, status: int, text: str) -> list[Cue]:
        """The current goal's /obstacle_avoidance/status (GoalStatus code, text)."""
        cues: list[Cue] = []
        goal_events = self.p.announce_goal_events and not self.destination_node
        if goal_id != self._goal:  # a new goal: its first plan says the distance
            self._goal, self._waiting_plan = goal_id, status == ACTIVE
            self._end(self._hold, going_on=False)
            self._announced, self._status = [], None
            recent = self._plan_s is not None and 0.0 <= now_s - self._plan_time_s < 1.0
            if self._waiting_plan and recent:
                cues += self._start_cue()  # its plan came just before its first status
        if status == ACTIVE:
            said = hold_sentence(text)
            if said is not None:
                self._begin(self._hold, now_s, Cue(f"hold:{said}", "guidance", said))
            else:
                cues += self._end(self._hold)
        else:
            self._waiting_plan = False
            self._end(self._hold, going_on=False)
            if status != self._status and goal_events and status == SUCCEEDED:
                cues.append(Cue(f"arrived:{goal_id}", "info", "you have arrived"))
            elif status != self._status and goal_events and status == ABORTED:
                cues.append(Cue(f"aborted:{goal_id}", "info", "I cannot get there: stopping"))
        self._status = status
        return self._emit(now_s, cues) + self._due(self._hold, now_s)

    def on_safety_state(self, now_s: float, state: str) -> list[Cue]:
        """A /safety/state text; "going on" once a stop or slow-down that was said ends."""
        cue = safety_sentence(state)
        if cue is not None and (self._safety_ok_seen or cue.key in IMMEDIATE):
            self._begin(self._stop, now_s, cue)
            return self._due(self._stop, now_s)
        # before the first "ok" the graph is starting (the tracker still searching): only the
        # grip and the e-stop are worth a sentence then
        if state.strip() == "ok":
            self._safety_ok_seen = True
            return self._emit(now_s, self._end(self._stop))
        return []

    def on_plan(self, now_s: float, xy: np.ndarray, frame: str) -> list[Cue]:
        """A global plan (N, 2) in ``frame``: its turns; a new goal's first: the distance."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if len(xy) == 0 or not np.all(np.isfinite(xy)):
            self._plan = self._plan_s = None
            self._turns = []
            return []
        self._plan, self._plan_s = resample(xy, self.p.plan_spacing_m)
        turns = find_turns(xy, self.p.plan_spacing_m, self.p.turn_arm_m, self.p.turn_min_rad)
        # a bend within an arm of the plan's start is the base inside a corner it is already
        # taking (a replan mid-turn starts at its pose), said before from an earlier plan; one
        # within an arm of its end is the last cells toward the goal's pose, measured on a
        # chord shorter than the arm: it comes and goes between replans (module doc)
        end_s = float(self._plan_s[-1])
        arm = self.p.turn_arm_m
        self._turns = [t for t in turns if arm <= t.s_m <= end_s - arm]
        self.plan_frame, self._plan_time_s = frame, now_s
        return self._emit(now_s, self._start_cue()) if self._waiting_plan else []

    def _start_cue(self) -> list[Cue]:
        self._waiting_plan = False
        # a destination node has said the place and its distance ("Going to hall east, 24
        # metres."): the distance is not said twice
        dist = metres(float(self._plan_s[-1]))
        text = "starting" if self.destination_node else f"starting, {dist} to go"
        return [Cue(f"start:{self._goal}", "info", text)]

    def _known(self, t: Turn) -> bool:
        return any(
            a.side == t.side and math.hypot(a.x_m - t.x_m, a.y_m - t.y_m) <= self.p.turn_merge_m
            for a in self._announced
        )

    def lead_m(self) -> float:
        """How far ahead along the plan a turn is said [m] (module doc)."""
        p = self.p
        return max(p.turn_announce_m, self.speed_mps * (p.turn_speech_s + p.turn_reaction_s))

    def _track_speed(self, now_s: float, x_m: float, y_m: float) -> None:
        last = self._last_pose
        self._last_pose = (now_s, x_m, y_m)
        if last is None:
            return
        dt = now_s - last[0]
        if dt <= 0.0 or dt > 5.0 * self.p.speed_window_s:  # a clock jump, a long gap: restart
            self.speed_mps = 0.0 if dt > 0.0 else self.speed_mps
            return
        v = math.hypot(x_m - last[1], y_m - last[2]) / dt
        a = min(1.0, dt / self.p.speed_window_s)
        self.speed_mps += a * (v - self.speed_mps)

    def on_pose(self, now_s: float, x_m: float, y_m: float) -> list[Cue]:
        """The base's position in the plan's frame [m]: the next turn, once it is close."""
        if not math.isfinite(x_m + y_m):
            return []
        self._track_speed(now_s, x_m, y_m)
        if self._plan is None or self._status != ACTIVE:
            return []
        d = np.hypot(self._plan[:, 0] - x_m, self._plan[:, 1] - y_m)
        i = int(np.argmin(d))
        if d[i] > self.p.max_plan_offset_m:
            return []  # off the plan: a new one is coming
        here_s = float(self._plan_s[i])
        lead = self.lead_m()
        for t in self._turns:
            ahead = t.s_m - here_s
            if ahead < 0.0 or self._known(t):
                continue
            if ahead > lead:
                break  # the next turn is not close yet: it is said when it is
            self._announced.append(t)
            text = f"turn {t.side} now" if ahead < 0.75 else f"turn {t.side} in {metres(ahead)}"
            key = f"turn:{t.side}:{t.x_m:.0f}:{t.y_m:.0f}"
            return self._emit(now_s, [Cue(key, "guidance", text)])
        return []
