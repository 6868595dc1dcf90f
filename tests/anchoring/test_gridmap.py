"""Map input: map_server YAML + image, bare images, frames, and bad input."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from elvira_pddl.anchoring.gridmap import OccupancyGrid, load_map
from elvira_pddl.errors import BadInput


def _write_map(folder: Path, image: np.ndarray, meta: str, name: str = "m.pgm") -> Path:
    cv2.imwrite(str(folder / name), image)
    yaml_path = folder / "m.yaml"
    yaml_path.write_text(meta, encoding="utf-8")
    return yaml_path


def _grey_strip() -> np.ndarray:
    """One row of grey values 0 (occupied), 100, 205 (unknown), 230, 254 (free in map_server terms)."""
    return np.array([[0, 100, 205, 230, 254]], np.uint8)


def test_trinary_thresholds_follow_map_server(tmp_path: Path) -> None:
    meta = "image: m.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    grid = load_map(_write_map(tmp_path, _grey_strip(), meta))
    # p = (255 - v) / 255 < 0.196 holds for v = 230 and 254 only
    assert grid.free.tolist() == [[False, False, False, True, True]]
    assert grid.resolution == 0.1 and grid.origin == (1.0, 2.0, 0.0)


def test_negate_inverts_the_image(tmp_path: Path) -> None:
    meta = "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 1\n"
    grid = load_map(_write_map(tmp_path, _grey_strip(), meta))
    assert grid.free.tolist() == [[True, False, False, False, False]]


def test_raw_mode_reads_occupancy_percent(tmp_path: Path) -> None:
    meta = "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: raw\nfree_thresh: 0.2\n"
    grid = load_map(_write_map(tmp_path, np.array([[0, 19, 20, 100, 255]], np.uint8), meta))
    assert grid.free.tolist() == [[True, True, False, False, False]]


def test_png_image_and_colour_channels(tmp_path: Path) -> None:
    image = np.zeros((2, 3, 3), np.uint8)
    image[0] = 255
    meta = "image: m.png\nresolution: 0.05\norigin: [0, 0, 0]\n"
    grid = load_map(_write_map(tmp_path, image, meta, "m.png"))
    assert grid.free.tolist() == [[True, True, True], [False, False, False]]


def test_bare_image_uses_the_benchmark_threshold(tmp_path: Path) -> None:
    path = tmp_path / "bare.png"
    cv2.imwrite(str(path), np.array([[249, 250, 255]], np.uint8))
    grid = load_map(path, resolution=0.05)
    assert grid.free.tolist() == [[False, True, True]]
    assert grid.resolution == 0.05


def test_pixel_world_round_trip_and_lower_left_origin() -> None:
    grid = OccupancyGrid(np.ones((4, 6), bool), 0.5, origin=(10.0, 20.0, 0.0))
    # the lower-left pixel (last row, first column) has its centre half a cell from the origin
    assert grid.pixel_to_world(3, 0) == pytest.approx((10.25, 20.25))
    assert grid.pixel_to_world(0, 5) == pytest.approx((12.75, 21.75))
    for row, col in [(0, 0), (3, 5), (1, 2)]:
        assert grid.world_to_pixel(*grid.pixel_to_world(row, col)) == (row, col)


def test_rotated_origin() -> None:
    grid = OccupancyGrid(np.ones((2, 2), bool), 1.0, origin=(0.0, 0.0, math.pi / 2))
    x, y = grid.pixel_to_world(1, 1)  # u = 1.5, v = 0.5 rotated by 90 degrees
    assert (x, y) == pytest.approx((-0.5, 1.5))
    assert grid.world_to_pixel(x, y) == (1, 1)


@pytest.mark.parametrize(
    ("meta", "message"),
    [
        ("image: m.pgm\nresolution: 0.1\n", "missing key 'origin'"),
        ("resolution: 0.1\norigin: [0, 0, 0]\n", "missing key 'image'"),
        ("image: m.pgm\nresolution: -0.1\norigin: [0, 0, 0]\n", "positive"),
        ("image: m.pgm\nresolution: abc\norigin: [0, 0, 0]\n", "must be a number"),
        ("image: m.pgm\nresolution: 0.1\norigin: [0, 0]\nmode: fancy\n", "mode"),
        ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.7\n", "below occupied_thresh"),
        ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n", "negate"),
        ("image: m.pgm\nresolution: 0.1\norigin: [0, x, 0]\n", "origin"),
        ("image: missing.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "its image .*missing.pgm is missing"),
        ("image: m.pgm\nresolution: [0.1\n", "not valid YAML"),
        ("- just\n- a list\n", "mapping"),
    ],
)
def test_bad_yaml_raises_bad_input(tmp_path: Path, meta: str, message: str) -> None:
    path = _write_map(tmp_path, _grey_strip(), meta)
    with pytest.raises(BadInput, match=message) as info:
        load_map(path)
    assert "\n" not in str(info.value)


def test_missing_and_unreadable_files(tmp_path: Path) -> None:
    with pytest.raises(BadInput, match="cannot read"):
        load_map(tmp_path / "absent.yaml")
    broken = tmp_path / "broken.png"
    broken.write_bytes(b"not a png at all")
    with pytest.raises(BadInput, match="cannot decode the image"):
        load_map(broken, resolution=0.05)
    with pytest.raises(BadInput, match="no such image"):
        load_map(tmp_path / "absent.png", resolution=0.05)


def test_bare_image_needs_a_sane_resolution(tmp_path: Path) -> None:
    path = tmp_path / "bare.png"
    cv2.imwrite(str(path), np.full((3, 3), 255, np.uint8))
    with pytest.raises(BadInput, match="needs a resolution"):
        load_map(path)
    with pytest.raises(BadInput, match="positive"):
        load_map(path, resolution=0.0)
    with pytest.raises(BadInput, match="expected a map_server"):
        load_map(tmp_path / "map.txt")
