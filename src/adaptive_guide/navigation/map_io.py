"""map_server-format maps: a YAML file naming a PGM (or PNG) image, read and written without ROS.

The YAML keys are map_server's: ``image``, ``resolution`` [m/cell], ``origin`` [x, y, yaw]
(the lower-left pixel's pose in the map frame), ``negate``, ``occupied_thresh``,
``free_thresh`` and optionally ``mode`` (trinary, scale, raw). The result is an
:class:`OccupancyMap` with nav_msgs/OccupancyGrid values: -1 unknown, 0 free .. 100 occupied,
row 0 at the bottom (the image's last row), as map_server publishes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml


class MapError(ValueError):
    """A map file that cannot be read or is inconsistent; the message names the file."""


@dataclass
class OccupancyMap:
    """An occupancy grid: ``data[row, col]`` in -1 (unknown), 0..100, row 0 at ``origin_y_m``."""

    data: np.ndarray  # int8, shape (height, width)
    resolution_m: float
    origin_x_m: float
    origin_y_m: float
    frame_id: str = "map"
    # the grid's yaw in the map frame [rad] (map_server's origin[2]): cell (r, c) is at
    # origin + R(yaw) (c + 1/2, r + 1/2) res; only load_map(..., allow_rotated=True) makes
    # one != 0 (the planner's costmap needs an unrotated grid)
    origin_yaw_rad: float = 0.0

    @property
    def height(self) -> int:
        return int(self.data.shape[0])

    @property
    def width(self) -> int:
        return int(self.data.shape[1])


def _read_pnm(path: Path) -> np.ndarray:
    """An 8/16-bit P5 (binary) or P2 (ASCII) PGM image as an array, row 0 = top."""
    raw = path.read_bytes()
    magic = raw[:2]
    if magic not in (b"P5", b"P2"):
        raise MapError(f"{path}: not a PGM image (magic {magic!r})")
    # header: magic, width, height, maxval, separated by whitespace, '#' comments
    fields: list[bytes] = []
    i = 2
    while len(fields) < 3:
        while i < len(raw) and raw[i : i + 1].isspace():
            i += 1
        if i >= len(raw):
            raise MapError(f"{path}: truncated PGM header")
        if raw[i : i + 1] == b"#":
            while i < len(raw) and raw[i : i + 1] not in (b"\n", b"\r"):
                i += 1
            continue
        j = i
        while j < len(raw) and not raw[j : j + 1].isspace():
            j += 1
        fields.append(raw[i:j])
        i = j
    try:
        width, height, maxval = (int(f) for f in fields)
    except ValueError as e:
        raise MapError(f"{path}: bad PGM header {fields!r}") from e
    if width <= 0 or height <= 0 or not 0 < maxval < 65536:
        raise MapError(f"{path}: bad PGM size {width}x{height} maxval {maxval}")
    if magic == b"P2":
        values = np.array(raw[i:].split(), dtype=np.int64)
        if values.size < width * height:
            raise MapError(f"{path}: PGM has {values.size} of {width * height} pixels")
        img = values[: width * height].reshape(height, width)
    else:
        i += 1  # the single whitespace after maxval
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        n = width * height * dtype.itemsize
        if len(raw) - i < n:
            raise MapError(f"{path}: PGM has {len(raw) - i} of {n} pixel bytes")
        img = np.frombuffer(raw, dtype=dtype, count=width * height, offset=i).reshape(height, width)
    return img.astype(np.float64) / float(maxval)


def _read_image(path: Path) -> np.ndarray:
    """Pixel brightness in [0, 1] (row 0 = top): PGM natively, other formats with Pillow."""
    if not path.is_file():
        raise MapError(f"{path}: map image not found")
    if path.suffix.lower() in (".pgm", ".pnm"):
        return _read_pnm(path)
    try:
        from PIL import Image
    except ImportError as e:  # pragma: no cover - pillow ships with matplotlib
        raise MapError(f"{path}: only PGM images are supported without Pillow") from e
    try:
        img = Image.open(path)
        img = img.convert("LA") if img.mode not in ("L", "LA") else img
        arr = np.asarray(img, dtype=np.float64) / 255.0
    except Exception as e:
        raise MapError(f"{path}: cannot read image: {e}") from e
    return arr[..., 0] if arr.ndim == 3 else arr


def load_map(
    yaml_path: str | Path, frame_id: str = "map", allow_rotated: bool = False
) -> OccupancyMap:
    """Read a map_server YAML+image map; :class:`MapError` (naming the file) on any problem.

    A rotated origin (yaw != 0) is an error unless ``allow_rotated`` (the emulator's worlds
    and the map publisher handle it; the result's ``origin_yaw_rad`` is the yaw [rad])."""
    path = Path(yaml_path)
    try:
        meta = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError, UnicodeDecodeError) as e:
        raise MapError(f"{path}: cannot read map YAML: {e}") from e
    if not isinstance(meta, dict):
        raise MapError(f"{path}: map YAML must be a mapping")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapError(f"{path}: missing key '{key}'")
    try:
        res = float(meta["resolution"])
        origin = [float(v) for v in meta["origin"]]
        negate = bool(int(meta.get("negate", 0)))
        occ_th = float(meta.get("occupied_thresh", 0.65))
        free_th = float(meta.get("free_thresh", 0.196))
    except (TypeError, ValueError) as e:
        raise MapError(f"{path}: bad value: {e}") from e
    mode = str(meta.get("mode", "trinary"))
    if not (math.isfinite(res) and res > 0.0):
        raise MapError(f"{path}: resolution must be > 0, got {res}")
    if len(origin) != 3 or not all(math.isfinite(v) for v in origin):
        raise MapError(f"{path}: origin must be [x, y, yaw], got {meta['origin']!r}")
    if abs(origin[2]) > 1e-9 and not allow_rotated:
        raise MapError(f"{path}: a rotated origin (yaw {origin[2]}) is not supported")
    if not 0.0 <= free_th < occ_th <= 1.0:
        raise MapError(f"{path}: need 0 <= free_thresh < occupied_thresh <= 1")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(f"{path}: unknown mode '{mode}'")
    image = Path(str(meta["image"]))
    if not image.is_absolute():
        image = path.parent / image
    bright = _read_image(image)
    # map_server: occupancy p = (255 - pixel)/255 unless negate
    p = bright if negate else 1.0 - bright
    data = np.full(p.shape, -1, dtype=np.int8)
    if mode == "raw":
        data = np.clip(np.rint(bright * 255.0), -1, 100).astype(np.int8)
    else:
        data[p > occ_th] = 100
        data[p < free_th] = 0
        if mode == "scale":
            mid = (p >= free_th) & (p <= occ_th)
            data[mid] = np.rint(99.0 * (p[mid] - free_th) / (occ_th - free_th)).astype(np.int8)
    yaw = origin[2] if abs(origin[2]) > 1e-9 else 0.0
    return OccupancyMap(np.flipud(data).copy(), res, origin[0], origin[1], frame_id, yaw)


def save_map(m: OccupancyMap, yaml_path: str | Path) -> Path:
    """Write ``m`` as map_server YAML + binary PGM (trinary: 0 black, 254 white, 205 unknown)."""
    path = Path(yaml_path)
    pgm = path.with_suffix(".pgm")
    img = np.full(m.data.shape, 205, dtype=np.uint8)
    img[m.data == 0] = 254
    img[m.data >= 65] = 0
    img = np.flipud(img)
    header = f"P5\n# adaptive_guide map\n{m.width} {m.height}\n255\n".encode()
    pgm.write_bytes(header + img.tobytes())
    meta = {
        "image": pgm.name,
        "resolution": float(m.resolution_m),
        "origin": [
            round(float(m.origin_x_m), 6),
            round(float(m.origin_y_m), 6),
            float(m.origin_yaw_rad),
        ],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    path.write_text(yaml.safe_dump(meta, default_flow_style=None, sort_keys=False))
    return path


def map_from_geometry(
    walls: list[tuple[float, float, float, float, float]],
    boxes: list[tuple[float, float, float, float, float]],
    resolution_m: float = 0.05,
    margin_m: float = 0.5,
    frame_id: str = "map",
) -> OccupancyMap:
    """A map of straight walls (x0, y0, x1, y1, thickness) and yawed boxes
    (x, y, size_x, size_y, yaw) [m, rad], with ``margin_m`` of free space around them; a cell
    is occupied when its centre lies inside a wall or box (the emulator's scenario geometry)."""
    pts = [(w[0], w[1]) for w in walls] + [(w[2], w[3]) for w in walls]
    pts += [(b[0], b[1]) for b in boxes]
    if not pts:
        raise MapError("map_from_geometry: no walls or boxes")
    pts_a = np.array(pts, dtype=float)
    reach = max([w[4] for w in walls] + [math.hypot(b[2], b[3]) for b in boxes] + [0.0])
    lo = np.floor((pts_a.min(axis=0) - margin_m - reach) / resolution_m) * resolution_m
    hi = np.ceil((pts_a.max(axis=0) + margin_m + reach) / resolution_m) * resolution_m
    w = int(round((hi[0] - lo[0]) / resolution_m))
    h = int(round((hi[1] - lo[1]) / resolution_m))
    X, Y = np.meshgrid(
        lo[0] + (np.arange(w) + 0.5) * resolution_m, lo[1] + (np.arange(h) + 0.5) * resolution_m
    )
    occ = np.zeros((h, w), dtype=bool)
    for x0, y0, x1, y1, t in walls:
        ax, ay = x1 - x0, y1 - y0
        L2 = max(ax * ax + ay * ay, 1e-12)
        u = np.clip(((X - x0) * ax + (Y - y0) * ay) / L2, 0.0, 1.0)
        # a wall is a thick segment: square ends (the projection is clipped to the segment)
        occ |= np.hypot(X - (x0 + u * ax), Y - (y0 + u * ay)) <= t / 2.0
    for bx, by, sx, sy, yaw in boxes:
        c, s_ = math.cos(yaw), math.sin(yaw)
        lx = c * (X - bx) + s_ * (Y - by)
        ly = -s_ * (X - bx) + c * (Y - by)
        occ |= (np.abs(lx) <= sx / 2.0) & (np.abs(ly) <= sy / 2.0)
    data = np.where(occ, 100, 0).astype(np.int8)
    return OccupancyMap(data, resolution_m, float(lo[0]), float(lo[1]), frame_id)


def axis_aligned(m: OccupancyMap, samples: int = 4) -> OccupancyMap:
    """``m`` on an unrotated grid of the same resolution (``m`` itself when it is unrotated),
    for consumers that need one (the planner's costmap). Each source cell is sampled at
    ``samples`` x ``samples`` points and each output cell takes the highest value that lands
    in it (occupied over free over unknown: a wall is never lost); cells nothing lands in
    are unknown (-1)."""
    if m.origin_yaw_rad == 0.0:
        return m
    res, c, s = m.resolution_m, math.cos(m.origin_yaw_rad), math.sin(m.origin_yaw_rad)

    def to_map(gx: np.ndarray, gy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return m.origin_x_m + c * gx - s * gy, m.origin_y_m + s * gx + c * gy

    # the output grid: the rotated grid's bounding box, snapped to whole cells
    corners_gx = np.array([0.0, m.width, m.width, 0.0]) * res
    corners_gy = np.array([0.0, 0.0, m.height, m.height]) * res
    cx, cy = to_map(corners_gx, corners_gy)
    x0 = math.floor((float(cx.min()) + 1e-9) / res) * res
    y0 = math.floor((float(cy.min()) + 1e-9) / res) * res
    w = int(math.ceil((float(cx.max()) - x0) / res - 1e-9))
    h = int(math.ceil((float(cy.max()) - y0) / res - 1e-9))
    out = np.full((h, w), -1, dtype=np.int8)
    u = (np.arange(samples) + 0.5) / samples
    gx = (np.arange(m.width)[:, None] + u[None, :]).ravel() * res  # grid x of every sample
    block = max(1, 2**20 // max(1, gx.size * samples))  # source rows per pass (memory bound)
    for r0 in range(0, m.height, block):
        rows = (np.arange(r0, min(m.height, r0 + block))[:, None] + u[None, :]).ravel() * res
        x, y = to_map(gx[None, :], rows[:, None])
        oc = np.clip(np.floor((x - x0) / res).astype(np.int64), 0, w - 1)
        orow = np.clip(np.floor((y - y0) / res).astype(np.int64), 0, h - 1)
        values = np.repeat(np.repeat(m.data[r0 : r0 + block], samples, axis=0), samples, axis=1)
        np.maximum.at(out, (orow.ravel(), oc.ravel()), values.ravel())
    return OccupancyMap(out, res, x0, y0, m.frame_id)


def map_from_scenario(scenario, resolution_m: float = 0.05) -> OccupancyMap:
    """The static map of an emulator Scenario: its ``map:`` (unrotated by
    :func:`axis_aligned`) when it names one, else its walls and boxes rasterised
    (pedestrians are in neither). Walls and boxes beside a map are not added to it: they are
    what the map does not know (furniture moved since the survey)."""
    grid = getattr(scenario, "grid", None)
    if grid is not None:
        return axis_aligned(grid)
    walls = [(w.x0_m, w.y0_m, w.x1_m, w.y1_m, w.thickness_m) for w in scenario.walls]
    boxes = [(b.x_m, b.y_m, b.size_x_m, b.size_y_m, b.yaw_rad) for b in scenario.boxes]
    return map_from_geometry(walls, boxes, resolution_m)


#: The emulator's corridor with two 90° turns (config/scenarios/corridor_two_turns.yaml):
#: 2.4 m wide legs east along y = 0, north along x = 8, east along y = 6; start (0, 0, 0),
#: goal (14, 6, 0). Walls (x0, y0, x1, y1, thickness) and boxes (x, y, sx, sy, yaw) [m].
CORRIDOR_WALLS = [
    (-2.5, -1.2, 9.2, -1.2, 0.1),
    (9.2, -1.2, 9.2, 4.8, 0.1),
    (-2.5, 1.2, 6.8, 1.2, 0.1),
    (6.8, 1.2, 6.8, 7.2, 0.1),
    (6.8, 7.2, 16.0, 7.2, 0.1),
    (9.2, 4.8, 16.0, 4.8, 0.1),
    (-2.5, -1.2, -2.5, 1.2, 0.1),
    (16.0, 4.8, 16.0, 7.2, 0.1),
]
CORRIDOR_BOXES = [
    (4.0, 0.85, 0.6, 0.5, 0.0),
    (8.75, 2.8, 0.6, 0.6, 0.0),
    (12.0, 5.15, 0.8, 0.5, 0.0),
]


def corridor_two_turns_map(resolution_m: float = 0.05, boxes: bool = True) -> OccupancyMap:
    """The corridor with two 90° turns (see CORRIDOR_WALLS), optionally without its boxes."""
    return map_from_geometry(CORRIDOR_WALLS, CORRIDOR_BOXES if boxes else [], resolution_m)
