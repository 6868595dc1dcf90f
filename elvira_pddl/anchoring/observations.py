"""Inputs of box anchoring: the observation stream (JSON lines) and the optional YAML configuration.

Observation file: one JSON object per line, ``{"t": seconds, "pose": [x, y, theta], "image": "frame.png"}``
with the image path relative to the observation file; blank lines are ignored. Bad lines are reported with
their line number and skipped.

Configuration (all keys optional)::

    camera: {fx: 525, fy: 525, cx: 319.5, cy: 239.5, height: 0.5, forward: 0.0, box_size: 0.3}
    colours:                      # replaces the default red and green
      red: [[[0, 120, 70], [10, 255, 255]], [[170, 120, 70], [179, 255, 255]]]
    same_box: 0.2                 # metres
    min_pixels: 40                # smallest blob taken for a box
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import yaml

from elvira_pddl.anchoring.boxes import DEFAULT_COLOURS, Camera, Colour
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import loads_json, read_text


@dataclass(frozen=True)
class Frame:
    """One observation: time (s), robot pose (m, m, rad), image path and its line in the file."""

    t: float
    pose: tuple[float, float, float]
    image: Path
    line: int


@dataclass(frozen=True)
class BoxConfig:
    """Camera model, colours and matching thresholds of box anchoring."""

    camera: Camera = field(default_factory=Camera)
    colours: tuple[Colour, ...] = DEFAULT_COLOURS
    same_box: float = 0.2
    min_pixels: int = 40


def read_observations(path: str | Path) -> tuple[list[Frame], list[str]]:
    """The frames of an observation file and one message per bad line (``FILE:LINE: reason``)."""
    source = Path(path)
    lines = read_text(source).splitlines()
    frames, problems = [], []
    for number, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        try:
            frames.append(_frame(text, source.parent, number))
        except ValueError as exc:
            problems.append(f"{source}:{number}: {exc}; line skipped")
    return frames, problems


def _frame(text: str, folder: Path, number: int) -> Frame:
    try:
        entry = loads_json(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise ValueError("JSON nested too deeply") from None
    if not isinstance(entry, dict):
        raise ValueError("expected a JSON object")  # noqa: TRY004 - reported as a bad line, not a type bug
    for key in ("t", "pose", "image"):
        if key not in entry:
            raise ValueError(f"missing key {key!r}")
    t = entry["t"]
    if not _number(t):
        raise ValueError(f"'t' must be a number, got {t!r}")
    pose = entry["pose"]
    if not isinstance(pose, list) or len(pose) != 3 or not all(_number(v) for v in pose):
        raise ValueError(f"'pose' must be [x, y, theta], got {pose!r}")
    image = entry["image"]
    if not isinstance(image, str) or not image.strip():
        raise ValueError(f"'image' must be a file name, got {image!r}")
    return Frame(float(t), (float(pose[0]), float(pose[1]), float(pose[2])), folder / image, number)


def _number(value: Any) -> bool:
    """True for a finite number a float holds (YAML reads integers of any number of digits)."""
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def load_box_config(path: str | Path | None) -> BoxConfig:
    """The configuration in a YAML file (defaults for missing keys); ``None`` gives the defaults."""
    if path is None:
        return BoxConfig()
    source = Path(path)
    try:
        data = yaml.safe_load(source.read_text(encoding="utf-8")) or {}
    except OSError as exc:
        raise BadInput(f"{source}: cannot read ({exc.strerror or exc})") from None
    except (yaml.YAMLError, UnicodeDecodeError):
        raise BadInput(f"{source}: not a valid YAML file") from None
    if not isinstance(data, dict):
        raise BadInput(f"{source}: the configuration must be a mapping")
    unknown = set(data) - {"camera", "colours", "same_box", "min_pixels"}
    if unknown:
        raise BadInput(f"{source}: unknown key(s) {', '.join(sorted(unknown))}")
    config = BoxConfig()
    camera = _camera(data.get("camera", {}), source)
    colours = _colours(data["colours"], source) if "colours" in data else config.colours
    same_box = data.get("same_box", config.same_box)
    min_pixels = data.get("min_pixels", config.min_pixels)
    if not _number(same_box) or same_box <= 0:
        raise BadInput(f"{source}: 'same_box' must be a positive number of metres")
    if not isinstance(min_pixels, int) or isinstance(min_pixels, bool) or min_pixels < 1:
        raise BadInput(f"{source}: 'min_pixels' must be a positive integer")
    return BoxConfig(camera, colours, float(same_box), min_pixels)


def _camera(data: Any, source: Path) -> Camera:
    if not isinstance(data, dict):
        raise BadInput(f"{source}: 'camera' must be a mapping")
    names = {f.name for f in fields(Camera)}
    unknown = set(data) - names
    if unknown:
        raise BadInput(f"{source}: unknown camera key(s) {', '.join(sorted(unknown))}")
    for key, value in data.items():
        if not _number(value):
            raise BadInput(f"{source}: camera {key!r} must be a finite number, got {repr(value)[:40]}")
    camera = Camera(**{key: float(value) for key, value in data.items()})
    if min(camera.fx, camera.fy, camera.height, camera.box_size) <= 0:
        raise BadInput(f"{source}: camera fx, fy, height and box_size must be positive")
    return camera


def _colours(data: Any, source: Path) -> tuple[Colour, ...]:
    if not isinstance(data, dict) or not data:
        raise BadInput(f"{source}: 'colours' must map colour names to HSV ranges")
    colours = []
    for name, ranges in data.items():
        where = f"{source}: colour {name!r}"
        if not isinstance(ranges, list) or not ranges:
            raise BadInput(f"{where}: expected a list of [[h, s, v], [h, s, v]] ranges")
        parsed = []
        for pair in ranges:
            if not (isinstance(pair, list) and len(pair) == 2 and all(_hsv(v) for v in pair)):
                raise BadInput(f"{where}: bad range {pair!r} (H 0-179, S and V 0-255)")
            low, high = ((int(v[0]), int(v[1]), int(v[2])) for v in pair)
            parsed.append((low, high))
        colours.append(Colour(str(name), tuple(parsed)))
    return tuple(colours)


def _hsv(value: Any) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 3
        and all(isinstance(x, int) and not isinstance(x, bool) for x in value)
        and 0 <= value[0] <= 179
        and 0 <= value[1] <= 255
        and 0 <= value[2] <= 255
    )
