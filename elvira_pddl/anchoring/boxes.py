"""Coloured boxes in camera images: detection, CamShift tracking between frames, projection onto the floor.

Camera model (pinhole, ground plane). The camera sits on the robot ``forward`` metres ahead of the robot's
centre, its optical centre ``height`` metres above the floor, its optical axis horizontal along the robot's
heading; ``fx, fy, cx, cy`` are its intrinsics in pixels (image ``x`` to the right, ``y`` down). Boxes are cubes
of side ``box_size`` standing on the floor. The lowest row ``v`` of a detected blob is where the box's front face
meets the floor, so that point lies ``z = fy * height / (v - cy)`` metres ahead of the camera (the blob must
reach below the horizon row ``cy``) and ``z * (u - cx) / fx`` metres to its right, ``u`` being the blob's
centre column; the box's centre is half a box further along the viewing ray.

Detection: a pixel has a colour when its HSV value lies in one of the colour's ranges (OpenCV HSV: H 0-179,
S and V 0-255); blobs of at least ``min_pixels`` pixels that no track claims start a track. A track keeps the
hue-saturation histogram of its first blob and follows the box from frame to frame with CamShift on the
back-projection of that histogram; the blob under CamShift's window is the box in the new frame (its bounding
box gives the rows and columns used above). A track ends when fewer than ``min_pixels`` matching pixels are
left under its window (occlusion, out of view). Two boxes of one colour that touch in the image are one blob.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

from elvira_pddl.errors import BadInput

HSV = tuple[int, int, int]


@dataclass(frozen=True)
class Colour:
    """A named colour: a union of HSV boxes ``(low, high)``, bounds included."""

    name: str
    ranges: tuple[tuple[HSV, HSV], ...]

    def mask(self, hsv: np.ndarray) -> np.ndarray:
        """255 where a pixel of the HSV image has this colour, else 0."""
        result = np.zeros(hsv.shape[:2], np.uint8)
        for low, high in self.ranges:
            result |= np.asarray(cv2.inRange(hsv, np.array(low, np.uint8), np.array(high, np.uint8)), np.uint8)
        return result


#: Red wraps around hue 0; both colours need some saturation and brightness.
DEFAULT_COLOURS = (
    Colour("red", (((0, 120, 70), (10, 255, 255)), ((170, 120, 70), (179, 255, 255)))),
    Colour("green", (((40, 80, 50), (85, 255, 255)),)),
)


@dataclass(frozen=True)
class Camera:
    """The pinhole, ground-plane camera model of this module's docstring (metres and pixels)."""

    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5
    height: float = 0.5
    forward: float = 0.0
    box_size: float = 0.3

    def floor_point(self, u: float, v: float) -> tuple[float, float] | None:
        """(ahead, right) metres from the camera of the floor point seen at pixel (u, v); None above the horizon."""
        if v <= self.cy + 1e-6:
            return None
        ahead = self.fy * self.height / (v - self.cy)
        return ahead, ahead * (u - self.cx) / self.fx

    def box_position(self, u: float, v_bottom: float, pose: tuple[float, float, float]) -> tuple[float, float] | None:
        """World (x, y) of the centre of a box whose blob is centred on column ``u`` and ends at row ``v_bottom``."""
        seen = self.floor_point(u, v_bottom)
        if seen is None:
            return None
        ahead, right = seen
        scale = 1.0 + 0.5 * self.box_size / math.hypot(ahead, right)
        ahead, right = ahead * scale, right * scale
        x, y, theta = pose
        c, s = math.cos(theta), math.sin(theta)
        ahead += self.forward
        return x + c * ahead + s * right, y + s * ahead - c * right


@dataclass(frozen=True)
class Detection:
    """A box seen in one frame: its track, colour and image window ``(x, y, w, h)``."""

    track: int
    colour: str
    window: tuple[int, int, int, int]
    pixels: int

    @property
    def bottom_centre(self) -> tuple[float, float]:
        """(u, v) of the middle of the window's lowest row."""
        x, y, w, h = self.window
        return x + (w - 1) / 2.0, float(y + h - 1)


@dataclass
class _Track:
    colour: Colour
    histogram: np.ndarray
    window: tuple[int, int, int, int]


@dataclass
class BoxTracker:
    """Finds coloured blobs and follows them between frames with CamShift; ``step`` once per frame."""

    colours: tuple[Colour, ...] = DEFAULT_COLOURS
    min_pixels: int = 40
    _tracks: dict[int, _Track] = field(default_factory=dict, repr=False)
    _next: int = field(default=1, repr=False)

    def step(self, image: np.ndarray) -> list[Detection]:
        """The boxes seen in a BGR image: continued tracks first, then new blobs."""
        if image.ndim != 3 or image.shape[2] != 3:
            raise BadInput("box images must be 3-channel colour images")
        hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
        masks = {colour.name: colour.mask(hsv) for colour in self.colours}
        blobs = {
            name: cv2.connectedComponentsWithStats(mask, connectivity=8)[1:3] for name, mask in masks.items()
        }
        claimed: set[tuple[str, int]] = set()
        detections = self._follow(hsv, masks, blobs, claimed)
        for colour in self.colours:
            _, stats = blobs[colour.name]
            for blob in range(1, len(stats)):
                x, y, w, h, area = (int(v) for v in stats[blob])
                if area < self.min_pixels or (colour.name, blob) in claimed:
                    continue
                hist = _histogram(hsv, masks[colour.name], (x, y, w, h))
                self._tracks[self._next] = _Track(colour, hist, (x, y, w, h))
                detections.append(Detection(self._next, colour.name, (x, y, w, h), area))
                self._next += 1
        return detections

    def _follow(
        self,
        hsv: np.ndarray,
        masks: dict[str, np.ndarray],
        blobs: dict[str, tuple[np.ndarray, np.ndarray]],
        claimed: set[tuple[str, int]],
    ) -> list[Detection]:
        """Move every track with CamShift; it takes the blob under its new window, or ends."""
        criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 1)
        found = []
        for track_id in list(self._tracks):
            track = self._tracks[track_id]
            name = track.colour.name
            back = np.asarray(cv2.calcBackProject([hsv], [0, 1], track.histogram, [0, 180, 0, 256], 1), np.uint8)
            back &= masks[name]
            _, window = cv2.CamShift(back, track.window, criteria)
            x, y, w, h = _clip(window, back.shape)
            labels, stats = blobs[name]
            under = labels[y : y + h, x : x + w][back[y : y + h, x : x + w] > 0]
            votes = np.bincount(under, minlength=len(stats))
            votes[0] = 0
            for colour_name, blob in claimed:
                if colour_name == name:
                    votes[blob] = 0
            best = int(np.argmax(votes))
            if votes[best] < self.min_pixels:
                del self._tracks[track_id]
                continue
            claimed.add((name, best))
            bx, by, bw, bh, area = (int(v) for v in stats[best])
            track.window = (bx, by, bw, bh)
            found.append(Detection(track_id, name, track.window, area))
        return found


def _histogram(hsv: np.ndarray, mask: np.ndarray, window: tuple[int, int, int, int]) -> np.ndarray:
    x, y, w, h = window
    hist = cv2.calcHist([hsv[y : y + h, x : x + w]], [0, 1], mask[y : y + h, x : x + w], [30, 32], [0, 180, 0, 256])
    cv2.normalize(hist, hist, 0, 255, cv2.NORM_MINMAX)
    return hist


def _clip(window: Any, shape: tuple[int, ...]) -> tuple[int, int, int, int]:
    x, y, w, h = (int(v) for v in window)
    x0, y0 = max(0, x), max(0, y)
    x1, y1 = min(shape[1], x + w), min(shape[0], y + h)
    return x0, y0, max(0, x1 - x0), max(0, y1 - y0)
