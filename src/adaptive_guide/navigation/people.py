"""People around the guided system: tracked from laser points, predicted over the horizon.

ROS-free. :class:`PredictedPerson` is what the planner (TEB), the time-to-collision guard and
the node's /obstacle_avoidance/people publisher share: a person's position and velocity at a
stamp, and a prediction at constant velocity whose uncertainty grows with the prediction time.

:class:`PeopleTracker` makes them from the planner's candidate laser points (not on the static
map, not on the robot, the handle or the guided person: ``NavigationPlanner._person_mask``):

1. DBSCAN (``legs.clustering.dbscan_labels``, the legs tracker's clustering, paper Sec. II-D)
   groups the points; clusters of ``leg_min_points..leg_max_points`` points at most
   ``leg_max_width_m`` wide are legs (one leg, or both legs seen as one cluster); wider ones
   are structure (walls, boxes) and stay costmap obstacles;
2. legs are associated with the tracked people (each person takes up to two legs, within
   ``gate_m`` of its predicted position; one-to-one by ``scipy.optimize.linear_sum_assignment``
   on the distances, as the legs tracker associates its legs); two legs within
   ``person_radius_m`` of each other are one person; a single visible leg is a person too (the
   other is hidden); legs left over start new people (paired within ``person_radius_m``);
3. every person is a constant-velocity Kalman filter (x, y, vx, vy with its covariance:
   ``legs.filter.ConstantVelocityFilter``), confirmed after ``confirm_hits`` measurements and
   dropped ``max_age_s`` after the last one;
4. a confirmed person slower than ``static_speed_mps`` for ``people_patience_s`` is *static*:
   an obstacle the global planner must plan around (its points are marked in the costmap),
   so a pedestrian who stops in a corridor cannot trap the robot in a hold; one that never
   moved since it was first seen is static at once (a post or a table leg is leg-sized too,
   and someone standing is an obstacle until they walk); faster than ``moving_speed_mps`` it
   moves again. The points of a moving confirmed person are not marked
   (the band predicts them); those of unconfirmed people are (as any obstacle).

The prediction's standard deviation is the filter's: sigma0 from the position covariance at
the stamp, and a linear growth, the chord of the exact constant-velocity propagation
``sqrt(P_pp + 2 t P_pv + t^2 P_vv + q t^4 / 4)`` (its largest eigenvalue) over
``prediction_horizon_s``; the chord of this convex function lies above it, so the linear
model is conservative within the horizon. ``sigma_max_m`` caps it (far predictions of a
walking person are not worth a wall of uncertainty).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import pdist

from adaptive_guide.legs.clustering import dbscan_labels
from adaptive_guide.legs.filter import ConstantVelocityFilter
from adaptive_guide.params import param


@dataclass(frozen=True)
class PredictedPerson:
    """One tracked person (never the guided one), in the planner's global frame."""

    id: int
    x: float  # [m] at stamp_s
    y: float  # [m]
    vx: float  # [m/s] filtered velocity
    vy: float  # [m/s]
    radius_m: float  # body radius incl. the tracker's padding [m]
    stamp_s: float  # time of the estimate [s]
    sigma0_m: float = 0.0  # position standard deviation at stamp_s [m]
    sigma_growth_mps: float = 0.0  # the standard deviation grows by this per second ahead [m/s]
    n_sigma: float = 0.0  # the predicted disc is radius_m + n_sigma * sigma(t)
    static: bool = False  # stood still for the patience time: an obstacle, no longer predicted
    sigma_max_m: float = math.inf  # sigma(t) is capped here [m]

    def sigma_m(self, dt_s: float) -> float:
        """Position standard deviation [m] ``dt_s`` [s] after stamp_s (0 before it)."""
        return min(self.sigma0_m + self.sigma_growth_mps * max(dt_s, 0.0), self.sigma_max_m)

    def at(self, dt_s: float) -> tuple[float, float, float]:
        """(x [m], y [m], radius [m]) predicted ``dt_s`` [s] after stamp_s at constant
        velocity; the radius is inflated by n_sigma standard deviations."""
        dt = max(dt_s, 0.0)
        r = self.radius_m + self.n_sigma * self.sigma_m(dt)
        return self.x + self.vx * dt, self.y + self.vy * dt, r

    @property
    def speed_mps(self) -> float:
        return math.hypot(self.vx, self.vy)


@dataclass(frozen=True)
class PeopleParams:
    """config/obstacle_avoidance.yaml ``people:`` (SI units)."""

    # DBSCAN on the candidate points (legs/clustering.py); the lasers' 0.5 deg beams are 5 cm
    # apart at 6 m, so a leg far away gives 2 points
    dbscan_eps_m: float = param(0.12, lo=0.0, lo_open=True, hi=1.0)
    dbscan_min_samples: int = param(2, lo=1, hi=100)
    leg_min_points: int = param(2, lo=1, hi=1000)
    leg_max_points: int = param(80, lo=1, hi=10000)
    # a cluster wider than this (largest point-to-point distance) is structure, not legs
    leg_max_width_m: float = param(0.45, lo=0.0, lo_open=True, hi=2.0)
    # a cluster at least this wide holds both legs (a full measurement of the person)
    merged_legs_min_width_m: float = param(0.15, lo=0.0, hi=2.0)
    # the laser sees a leg's near half: its centroid is moved this far away from the sensor
    # (as legs/clustering.py's leg_centre_offset_m)
    leg_centre_offset_m: float = param(0.04, lo=0.0, hi=0.2)
    # two legs this close are one person (the legs tracker's max_leg_separation_m: in the
    # emulator's gait at 1 m/s the legs are up to ~0.45 m apart, 0.45 split one walker in two)
    person_radius_m: float = param(0.6, lo=0.0, lo_open=True, hi=2.0)
    body_radius_m: float = param(0.25, lo=0.0, hi=2.0)  # the predicted person's disc [m]
    gate_m: float = param(0.5, lo=0.0, lo_open=True, hi=5.0)  # leg to predicted person [m]
    # measurements before a person is listed; one per scan (25 Hz per laser): 8 is ~0.3 s, as
    # 3 cycles were at 10 Hz; 3 scans (0.1 s) confirmed a walker before his velocity settled,
    # static at once (never moved) and marked: the sim corridor's pedestrian passed at 0.14 m
    confirm_hits: int = param(8, lo=1, hi=100)
    max_age_s: float = param(0.6, lo=0.0, hi=10.0)  # dropped this long after the last hit
    # constant-velocity Kalman filter (legs/filter.py): white acceleration, position noise
    accel_std_mps2: float = param(0.5, lo=0.0, lo_open=True, hi=100.0)
    meas_std_m: float = param(0.05, lo=0.0, lo_open=True, hi=1.0)
    one_leg_meas_std_factor: float = param(2.0, lo=1.0, hi=100.0)  # one leg: less trusted
    max_speed_mps: float = param(2.5, lo=0.0, lo_open=True, hi=20.0)
    # standing still (static after the patience time) below, moving again above [m/s]
    static_speed_mps: float = param(0.15, lo=0.0, hi=5.0)
    moving_speed_mps: float = param(0.3, lo=0.0, hi=5.0)
    # the prediction's uncertainty: disc radius + n_sigma sigma(t), linear chord over the
    # horizon, capped
    n_sigma: float = param(1.0, lo=0.0, hi=10.0)
    prediction_horizon_s: float = param(1.0, lo=0.1, hi=30.0)
    sigma_max_m: float = param(0.15, lo=0.0, hi=10.0)

    def __post_init__(self) -> None:
        if self.moving_speed_mps < self.static_speed_mps:
            raise ValueError("people: moving_speed_mps must not be below static_speed_mps")
        if self.leg_max_points < self.leg_min_points:
            raise ValueError("people: leg_max_points < leg_min_points")


@dataclass
class _Legs:
    """The leg clusters of one update: centroids (K, 2) [m], widths (K,), point labels (N,)."""

    xy: np.ndarray
    width: np.ndarray
    labels: np.ndarray  # per point: the index of its leg cluster, -1 none


@dataclass
class TrackedPerson:
    """A person's filter and bookkeeping (internal to :class:`PeopleTracker`)."""

    id: int
    kf: ConstantVelocityFilter
    stamp_s: float  # time of the filter's state [s]
    last_hit_s: float
    hits: int = 1
    still_since_s: float | None = None
    static: bool = False
    has_moved: bool = False  # faster than moving_speed_mps at least once
    legs: list[int] = field(default_factory=list)  # this update's leg clusters


class PeopleTracker:
    """Legs -> people -> constant-velocity Kalman filters (see the module doc)."""

    def __init__(self, params: PeopleParams | None = None, patience_s: float = 3.0):
        self.p = params or PeopleParams()
        self.patience_s = patience_s
        self.people_tracks: list[TrackedPerson] = []
        self._next_id = 0
        self._last_stamp = -math.inf

    def reset(self) -> None:
        self.people_tracks = []
        self._last_stamp = -math.inf

    @property
    def last_stamp_s(self) -> float:
        """The newest scan stamp used so far [s] (-inf before the first)."""
        return self._last_stamp

    # ------------------------------------------------------------------ update
    def update(
        self, points: np.ndarray, stamp_s: float, sensor_xy: np.ndarray | None = None
    ) -> np.ndarray:
        """Feed one scan's candidate points (N, 2) [m] seen at ``stamp_s`` [s] from
        ``sensor_xy`` (the laser). Returns a mask (N,): the points of confirmed moving people
        (not to be marked in the costmap). NaN points and a bad stamp are ignored.

        One call per scan, each with its own stamp: the points of several scans merged under
        one stamp smear a walking leg along its path (12 scans at 25 Hz: 0.48 m at 1 m/s,
        wider than ``leg_max_width_m``), and the person is lost. A scan older than the last one
        used (another laser's, delivered late) is an out-of-sequence measurement: its legs are
        associated with the people moved back to its stamp at their velocity, each measurement
        moved forward by the same amount (its noise grown by the velocity's uncertainty over
        that time), and it starts no new people (their velocity is unknown; the next scan in
        sequence does)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        keep = np.zeros(len(pts), dtype=bool)
        if not math.isfinite(stamp_s):
            return keep
        late_s = max(self._last_stamp - stamp_s, 0.0)
        stamp_s = max(stamp_s, self._last_stamp)  # never predict backwards
        self._last_stamp = stamp_s
        finite = np.isfinite(pts).all(axis=1)
        origin = None if sensor_xy is None else np.asarray(sensor_xy, dtype=float)
        legs = self._legs(pts[finite], origin)
        for t in self.people_tracks:
            t.kf.predict(stamp_s - t.stamp_s)
            t.stamp_s = stamp_s
        free = self._associate(legs, late_s)
        if late_s == 0.0:
            self._start_people(legs, free, stamp_s)
        self.people_tracks = [
            t for t in self.people_tracks if stamp_s - t.last_hit_s <= self.p.max_age_s
        ]
        mine = np.zeros(len(legs.xy), dtype=bool)
        for t in self.people_tracks:
            self._update_still(t, stamp_s)
            if t.hits >= self.p.confirm_hits and not t.static:
                mine[t.legs] = True
        ok = legs.labels >= 0
        sub = np.zeros(len(legs.labels), dtype=bool)
        sub[ok] = mine[legs.labels[ok]]
        keep[finite] = sub
        return keep

    def _legs(self, pts: np.ndarray, sensor_xy: np.ndarray | None) -> _Legs:
        """Leg-like clusters (DBSCAN, then point count and width), centroids moved away from
        the sensor by leg_centre_offset_m."""
        p = self.p
        labels = dbscan_labels(pts, p.dbscan_eps_m, p.dbscan_min_samples)
        out_lab = np.full(len(pts), -1, dtype=int)
        xy, width = [], []
        for k in range(int(labels.max()) + 1 if labels.size else 0):
            idx = np.nonzero(labels == k)[0]
            if not p.leg_min_points <= len(idx) <= p.leg_max_points:
                continue
            w = float(pdist(pts[idx]).max()) if len(idx) > 1 else 0.0
            if w > p.leg_max_width_m:
                continue
            out_lab[idx] = len(xy)
            c = pts[idx].mean(axis=0)
            if sensor_xy is not None and np.all(np.isfinite(sensor_xy)):
                ray = c - sensor_xy
                dist = float(np.hypot(*ray))
                if dist > 1e-6:
                    c = c + ray / dist * p.leg_centre_offset_m
            xy.append(c)
            width.append(w)
        return _Legs(np.array(xy).reshape(-1, 2), np.array(width), out_lab)

    def _associate(self, legs: _Legs, late_s: float = 0.0) -> list[int]:
        """Legs to the tracked people (two slots each, gated, one-to-one); measurement updates.
        ``late_s`` [s]: the legs were seen this long before the filters' stamp (each person is
        compared where it was then). Returns the leg indices left over."""
        p = self.p
        tracks = self.people_tracks
        for t in tracks:
            t.legs = []
        K, M = len(legs.xy), len(tracks)
        if K == 0 or M == 0:
            return list(range(K))
        pred = np.array([t.kf.position - t.kf.velocity * late_s for t in tracks])
        d = np.hypot(*(legs.xy[:, None, :] - pred[None, :, :]).transpose(2, 0, 1))  # (K, M)
        # slot 2 of a person costs a little more: with enough people, one leg each first
        cost = np.hstack([d, d + 1e-3])
        big = 1e6
        rows, cols = linear_sum_assignment(np.where(cost <= p.gate_m, cost, big))
        used = set()
        for r, c in zip(rows, cols, strict=True):
            if cost[r, c] <= p.gate_m:
                tracks[c % M].legs.append(int(r))
                used.add(int(r))
        free = [k for k in range(K) if k not in used]
        for t in tracks:
            if len(t.legs) == 2 and np.hypot(*(legs.xy[t.legs[0]] - legs.xy[t.legs[1]])) > (
                p.person_radius_m
            ):
                at = t.kf.position - t.kf.velocity * late_s
                far = max(t.legs, key=lambda k: np.hypot(*(legs.xy[k] - at)))
                t.legs.remove(far)
                free.append(far)
            if len(t.legs) == 1:  # the other leg may have left the gate: within a person radius
                near = [
                    k
                    for k in free
                    if np.hypot(*(legs.xy[k] - legs.xy[t.legs[0]])) <= (p.person_radius_m)
                ]
                if near:
                    k = min(near, key=lambda k: np.hypot(*(legs.xy[k] - legs.xy[t.legs[0]])))
                    t.legs.append(k)
                    free.remove(k)
            if t.legs:
                self._measure(t, legs, late_s)
        return sorted(free)

    def _measure(self, t: TrackedPerson, legs: _Legs, late_s: float = 0.0) -> None:
        """Kalman update with the mean of the person's legs (Sigma_H-like, paper Sec. II-D);
        legs seen ``late_s`` [s] before the filter's stamp are moved forward at its velocity,
        their noise grown by the velocity's standard deviation times late_s."""
        z = legs.xy[t.legs].mean(axis=0) + t.kf.velocity * late_s
        both = len(t.legs) == 2 or legs.width[t.legs[0]] >= self.p.merged_legs_min_width_m
        factor = 1.0 if both else self.p.one_leg_meas_std_factor
        if late_s > 0.0:
            sv = math.sqrt(max(float(np.linalg.eigvalsh(t.kf.P[2:, 2:]).max()), 0.0))
            factor = math.hypot(factor, late_s * sv / self.p.meas_std_m)
        t.kf.update(z, factor)
        t.last_hit_s = t.stamp_s
        t.hits += 1

    def _start_people(self, legs: _Legs, free: list[int], stamp_s: float) -> None:
        """Leftover legs become new people: the closest pairs within person_radius_m, then
        single legs (the other hidden)."""
        p = self.p
        free = list(free)
        pairs = sorted(
            (float(np.hypot(*(legs.xy[a] - legs.xy[b]))), a, b)
            for i, a in enumerate(free)
            for b in free[i + 1 :]
        )
        groups: list[list[int]] = []
        taken: set[int] = set()
        for dist, a, b in pairs:
            if dist <= p.person_radius_m and a not in taken and b not in taken:
                groups.append([a, b])
                taken |= {a, b}
        groups += [[k] for k in free if k not in taken]
        for g in groups:
            kf = ConstantVelocityFilter(p.accel_std_mps2, p.meas_std_m, p.max_speed_mps)
            kf.reset(legs.xy[g].mean(axis=0))
            t = TrackedPerson(self._next_id, kf, stamp_s, stamp_s, legs=g)
            self._next_id += 1
            self.people_tracks.append(t)

    def _update_still(self, t: TrackedPerson, stamp_s: float) -> None:
        """Static after standing still (slower than static_speed_mps) for the patience time,
        or at once if it never moved since it was first seen (a post, a table leg, someone
        standing: obstacles until they walk); moving again above moving_speed_mps."""
        speed = float(np.hypot(*t.kf.velocity))
        if speed > self.p.moving_speed_mps:
            t.still_since_s, t.static, t.has_moved = None, False, True
        elif speed < self.p.static_speed_mps:
            if t.still_since_s is None:
                t.still_since_s = stamp_s
            if t.hits >= self.p.confirm_hits and (
                not t.has_moved or stamp_s - t.still_since_s >= self.patience_s
            ):
                t.static = True

    # ------------------------------------------------------------------ output
    def people(self, now_s: float) -> list[PredictedPerson]:
        """The confirmed people predicted to ``now_s`` [s] (their filters are not changed)."""
        return [
            self._predicted(t, now_s) for t in self.people_tracks if t.hits >= self.p.confirm_hits
        ]

    def _predicted(self, t: TrackedPerson, now_s: float) -> PredictedPerson:
        p = self.p
        dt = max(now_s - t.stamp_s, 0.0) if math.isfinite(now_s) else 0.0
        now = _ahead(t.kf, dt)
        x, s0 = now.x, _position_std(now.P)
        T = p.prediction_horizon_s
        sT = _position_std(_ahead(now, T).P)
        return PredictedPerson(
            id=t.id,
            x=float(x[0]),
            y=float(x[1]),
            vx=float(x[2]),
            vy=float(x[3]),
            radius_m=p.body_radius_m,
            stamp_s=t.stamp_s + dt,
            sigma0_m=s0,
            sigma_growth_mps=max(sT - s0, 0.0) / T,
            n_sigma=p.n_sigma,
            static=t.static,
            sigma_max_m=p.sigma_max_m,
        )


def _ahead(kf: ConstantVelocityFilter, dt_s: float) -> ConstantVelocityFilter:
    """A copy of the filter predicted ``dt_s`` [s] ahead (the original is not changed)."""
    f = copy.copy(kf)
    f.x, f.P = kf.x.copy(), kf.P.copy()
    f.predict(dt_s)
    return f


def _position_std(P: np.ndarray) -> float:
    """The largest standard deviation of the position block of P [m]."""
    return float(math.sqrt(max(float(np.linalg.eigvalsh(P[:2, :2]).max()), 0.0)))
