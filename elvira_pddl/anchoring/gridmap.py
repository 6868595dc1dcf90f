"""Occupancy grid input: ROS map_server maps (YAML + PGM/PNG) and bare images with a given resolution.

Conventions follow ROS ``map_server``: image row 0 is the top of the map, ``origin`` is the pose
``[x, y, yaw]`` of the lower-left pixel in metres/radians, and a pixel's occupancy probability is
``p = (255 - v) / 255`` for its grey value ``v`` (``v`` inverted first when ``negate`` is set). A pixel is free
when ``p < free_thresh`` in the modes ``trinary`` and ``scale``; in mode ``raw`` the grey value is the
occupancy in percent and a pixel is free when ``v < 100 * free_thresh``. A bare image (no YAML) uses the rule of
the room-segmentation benchmark: free when the grey value is at least 250.

Every problem with the input raises ``BadInput`` with a one-line message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from elvira_pddl.anchoring.imageio import read_image
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import read_text
from elvira_pddl.world import MAX_COORDINATE_M

#: Grey value from which a pixel of a bare image is free (the benchmark's rule).
BARE_FREE_GREY = 250
MODES = ("trinary", "scale", "raw")
IMAGE_SUFFIXES = (".png", ".pgm")
YAML_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class OccupancyGrid:
    """A free-space mask (row 0 at the top) with its metric frame."""

    free: np.ndarray
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str = "map"

    def __post_init__(self) -> None:
        """``BadInput`` when part of the map lies farther than a world file's coordinates may (its places would
        make a world that no command reads)."""
        ox, oy, _ = self.origin
        reach = math.hypot(*self.free.shape[:2]) * self.resolution
        if max(abs(ox), abs(oy)) + reach > MAX_COORDINATE_M:
            raise BadInput(f"{self.source}: the map reaches beyond {MAX_COORDINATE_M:g} m from (0, 0) "
                           f"(origin {ox:g}, {oy:g}), farther than a world's coordinates may lie")

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of the grid."""
        return self.free.shape[0], self.free.shape[1]

    def pixel_to_world(self, row: float, col: float) -> tuple[float, float]:
        """World (x, y) in metres of the centre of pixel (row, col)."""
        u = (col + 0.5) * self.resolution
        v = (self.shape[0] - row - 0.5) * self.resolution
        ox, oy, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        return ox + c * u - s * v, oy + s * u + c * v

    def world_to_pixel(self, x: float, y: float) -> tuple[int, int]:
        """The (row, col) of the pixel containing world point (x, y); may lie outside the grid."""
        ox, oy, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = x - ox, y - oy
        u, v = c * dx + s * dy, -s * dx + c * dy
        return self.shape[0] - 1 - math.floor(v / self.resolution), math.floor(u / self.resolution)

    def contains(self, row: int, col: int) -> bool:
        """True when (row, col) is inside the grid."""
        return 0 <= row < self.shape[0] and 0 <= col < self.shape[1]


def load_map(path: str | Path, resolution: float | None = None) -> OccupancyGrid:
    """Load a map_server YAML, or a bare PNG/PGM when ``resolution`` (metres per pixel) is given."""
    source = Path(path)
    suffix = source.suffix.lower()
    if suffix in YAML_SUFFIXES:
        if resolution is not None:
            raise BadInput(f"{source}: the resolution comes from the YAML file; do not give one")
        return load_map_yaml(source)
    if suffix in IMAGE_SUFFIXES:
        if resolution is None:
            raise BadInput(f"{source}: a bare image needs a resolution in metres per pixel")
        return load_map_image(source, resolution)
    raise BadInput(f"{source}: expected a map_server .yaml or a .png/.pgm image")


def load_map_image(path: str | Path, resolution: float, origin: Any = (0.0, 0.0, 0.0)) -> OccupancyGrid:
    """A bare image: free where the grey value is >= ``BARE_FREE_GREY``."""
    source = str(path)
    grey = _read_grey(Path(path))
    return OccupancyGrid(
        free=grey >= BARE_FREE_GREY,
        resolution=_positive(resolution, "resolution", source),
        origin=_origin(origin, source),
        source=source,
    )


def _read_meta(source: Path) -> dict[str, Any]:
    """The keys of a map_server YAML, with ``image``, ``resolution`` and ``origin`` present."""
    text = read_text(source)
    try:
        meta = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise BadInput(f"{source}: not valid YAML{where}") from None
    if not isinstance(meta, dict):
        raise BadInput(f"{source}: a map YAML holds a mapping of keys")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise BadInput(f"{source}: missing key {key!r}")
    if not isinstance(meta["image"], str) or not meta["image"].strip():
        raise BadInput(f"{source}: 'image' must be a file name")
    return meta


def _image_of(source: Path, meta: dict[str, Any]) -> Path:
    image = Path(meta["image"])
    return image if image.is_absolute() else source.parent / image


def map_image(path: str | Path | None) -> Path | None:
    """The image a map_server YAML names (relative to the YAML's folder), for commands that must not write over
    it; None for a bare image, and for a YAML that cannot be read (loading it says why)."""
    if path is None or Path(path).suffix.lower() not in YAML_SUFFIXES:
        return None
    try:
        return _image_of(Path(path), _read_meta(Path(path)))
    except BadInput:
        return None


def load_map_yaml(path: str | Path) -> OccupancyGrid:
    """A ROS map_server map: YAML metadata and the image it names (relative to the YAML's folder)."""
    source = Path(path)
    meta = _read_meta(source)
    resolution = _positive(meta["resolution"], "resolution", str(source))
    origin = _origin(meta["origin"], str(source))
    negate = meta.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise BadInput(f"{source}: 'negate' must be 0 or 1, got {negate!r}")
    occupied = _fraction(meta.get("occupied_thresh", 0.65), "occupied_thresh", str(source))
    free_thresh = _fraction(meta.get("free_thresh", 0.196), "free_thresh", str(source))
    if free_thresh >= occupied:
        raise BadInput(f"{source}: free_thresh {free_thresh} must be below occupied_thresh {occupied}")
    mode = meta.get("mode", "trinary")
    if mode not in MODES:
        raise BadInput(f"{source}: mode {mode!r} is not one of {', '.join(MODES)}")
    image = _image_of(source, meta)
    if not image.is_file():
        raise BadInput(f"{source}: its image {image} is {'a folder' if image.is_dir() else 'missing'}")
    # the rule applied to the 256 grey values once, then looked up: no float image of the map's size
    values = np.arange(256, dtype=np.float64)
    if mode == "raw":
        rule = values < 100.0 * free_thresh
    else:
        if negate:
            values = 255.0 - values
        rule = (255.0 - values) / 255.0 < free_thresh
    free = rule[_read_grey(image)]
    return OccupancyGrid(free=free, resolution=resolution, origin=origin, source=str(source))


def _read_grey(path: Path) -> np.ndarray:
    """The image as 8-bit grey (colour channels averaged, alpha ignored), as map_server reads it."""
    if not path.is_file():
        raise BadInput(f"{path}: no such image file")
    raw = read_image(path, cv2.IMREAD_UNCHANGED)
    if raw.dtype == np.uint16:
        raw = (raw // 257).astype(np.uint8)
    if raw.dtype != np.uint8:
        raise BadInput(f"{path}: unsupported pixel type {raw.dtype}")
    if raw.ndim == 3:
        raw = raw[:, :, :3].mean(axis=2).round().astype(np.uint8)
    return raw


MIN_RESOLUTION_M = 1.0e-4  # the range of anchor map's --resolution
MAX_RESOLUTION_M = 10.0


def _float(value: float) -> float:
    """``value`` as a float; an integer beyond any float (YAML reads any number of digits) is infinite."""
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _positive(value: Any, key: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadInput(f"{source}: {key!r} must be a number, got {_shown(value)}")
    number = _float(value)
    if not math.isfinite(number) or number <= 0:
        raise BadInput(f"{source}: {key!r} must be a positive number, got {_shown(value)}")
    if not MIN_RESOLUTION_M <= number <= MAX_RESOLUTION_M:
        raise BadInput(f"{source}: {key!r} must be from {MIN_RESOLUTION_M:g} to {MAX_RESOLUTION_M:g} metres per "
                       f"pixel, got {_shown(value)}")
    return number


def _shown(value: Any) -> str:
    """``repr(value)``, cut to a readable length (a YAML number may have thousands of digits)."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _fraction(value: Any, key: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
        raise BadInput(f"{source}: {key!r} must be a number in [0, 1], got {value!r}")
    return float(value)


def _origin(value: Any, source: str) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) not in (2, 3):
        raise BadInput(f"{source}: 'origin' must be [x, y, yaw], got {value!r}")
    numbers = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(_float(item)):
            raise BadInput(f"{source}: 'origin' must hold finite numbers, got {_shown(value)}")
        numbers.append(float(item))
    if len(numbers) == 2:
        numbers.append(0.0)
    return numbers[0], numbers[1], numbers[2]
