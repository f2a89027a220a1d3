"""map_server YAML+PGM maps: round trip, map_server's thresholds and negate, ASCII PGM, the
maps shipped in config/maps, and bad files (a clear MapError naming the file)."""

from __future__ import annotations

import numpy as np
import pytest

from adaptive_guide.navigation.map_io import (
    MapError,
    OccupancyMap,
    corridor_two_turns_map,
    load_map,
    save_map,
)
from adaptive_guide.robot_description import PACKAGE_ROOT


def test_round_trip(tmp_path):
    data = np.zeros((30, 50), dtype=np.int8)
    data[3, 7] = 100
    data[20:25, 40:45] = -1
    m = OccupancyMap(data, 0.1, -2.5, 1.25)
    m2 = load_map(save_map(m, tmp_path / "m.yaml"))
    np.testing.assert_array_equal(m2.data, data)
    assert (m2.resolution_m, m2.origin_x_m, m2.origin_y_m) == (0.1, -2.5, 1.25)


def _write(tmp_path, pixels: np.ndarray, extra: str = "", ascii_pgm: bool = False):
    h, w = pixels.shape
    img = tmp_path / "m.pgm"
    if ascii_pgm:
        body = "\n".join(" ".join(str(v) for v in row) for row in pixels)
        img.write_text(f"P2\n# comment\n{w} {h}\n255\n{body}\n")
    else:
        img.write_bytes(f"P5\n{w} {h}\n255\n".encode() + pixels.astype(np.uint8).tobytes())
    y = tmp_path / "m.yaml"
    y.write_text(f"image: m.pgm\nresolution: 0.05\norigin: [1.0, 2.0, 0.0]\n{extra}")
    return y


@pytest.mark.parametrize("ascii_pgm", [False, True])
def test_map_server_semantics(tmp_path, ascii_pgm):
    # top row of the image is the map's last row; dark = occupied, light = free, mid = unknown
    px = np.array([[0, 254, 205], [40, 200, 255]])
    m = load_map(
        _write(tmp_path, px, "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n", ascii_pgm)
    )
    np.testing.assert_array_equal(m.data, [[100, -1, 0], [100, 0, -1]])
    m = load_map(_write(tmp_path, px, "negate: 1\n", ascii_pgm))
    np.testing.assert_array_equal(m.data, [[0, 100, 100], [0, 100, 100]])  # p = pixel / 255


def test_shipped_corridor_map_matches_the_emulator_geometry():
    m = load_map(PACKAGE_ROOT / "config" / "maps" / "corridor_two_turns.yaml")
    np.testing.assert_array_equal(m.data, corridor_two_turns_map().data)
    # the corridor's start (0, 0) and goal (14, 6) are free; the wall at y = 1.2 is not
    for (x, y), v in (((0.0, 0.0), 0), ((14.0, 6.0), 0), ((3.0, 1.2), 100)):
        c = int((x - m.origin_x_m) / m.resolution_m)
        r = int((y - m.origin_y_m) / m.resolution_m)
        assert m.data[r, c] == v


@pytest.mark.parametrize(
    "yaml_text, words",
    [
        ("image: m.pgm\nresolution: 0.05\n", "missing key 'origin'"),
        ("image: nope.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", "map image not found"),
        ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "resolution must be > 0"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0.5]\n", "rotated origin"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n", "origin must be"),
        ("[1, 2", "cannot read map YAML"),
        ("- a list\n", "must be a mapping"),
    ],
)
def test_bad_map_files_raise_a_clear_error(tmp_path, yaml_text, words):
    (tmp_path / "m.pgm").write_bytes(b"P5\n2 2\n255\n\x00\x00\x00\x00")
    y = tmp_path / "m.yaml"
    y.write_text(yaml_text)
    with pytest.raises(MapError, match=words) as e:
        load_map(y)
    assert str(y) in str(e.value) or "nope.pgm" in str(e.value)


def test_truncated_pgm(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"P5\n4 4\n255\n\x00\x00")
    y = tmp_path / "m.yaml"
    y.write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError, match="pixel bytes"):
        load_map(y)
