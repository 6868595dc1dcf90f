"""Anchors of boxes: find, track and reacquire them over a stream of observations; put them in the world.

An anchor links a box symbol (``b1``, ``b2``...) to its colour and last map position. Per frame every
detection is projected onto the floor (``boxes.Camera``) and then:

- *track*: the detection continues a CamShift track whose anchor is known -> that anchor moves there;
- *reacquire*: otherwise the nearest anchor of the same colour closer than ``same_box`` metres (20 cm) takes
  it, whether it was seen in the previous frame or long ago (an anchor out of view keeps its last position);
- *find*: otherwise a new anchor is created.

Two observations less than ``same_box`` apart are the same box, in one frame or over time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from elvira_pddl.anchoring.boxes import BoxTracker, Camera
from elvira_pddl.names import sanitise
from elvira_pddl.world import Box, World

FIND, TRACK, REACQUIRE = "find", "track", "reacquire"


@dataclass
class Anchor:
    """A box anchor: symbol, colour, last seen map position (m) and time (s)."""

    id: str
    colour: str
    x: float
    y: float
    last_seen: float
    sightings: int = 1


@dataclass(frozen=True)
class AnchorEvent:
    """What happened to an anchor at time ``t``: ``find``, ``track`` or ``reacquire``."""

    t: float
    kind: str
    anchor: str


@dataclass
class AnchorStore:
    """All anchors, with the CamShift track -> anchor links of the current tracks."""

    same_box: float = 0.2
    anchors: dict[str, Anchor] = field(default_factory=dict)
    _track_anchor: dict[int, str] = field(default_factory=dict, repr=False)

    def update(self, t: float, seen: list[tuple[int, str, float, float]]) -> list[AnchorEvent]:
        """Match the observations ``(track, colour, x, y)`` of one frame to anchors; return the events."""
        events: list[AnchorEvent] = []
        updated: set[str] = set()
        for track, colour, x, y in seen:
            anchor_id = self._track_anchor.get(track)
            if anchor_id is not None and anchor_id not in updated:
                kind = TRACK
            else:
                anchor_id = self._nearest(colour, x, y)
                if anchor_id in updated:
                    self._track_anchor[track] = anchor_id
                    continue
                kind = REACQUIRE if anchor_id is not None else FIND
            if anchor_id is None:
                anchor_id = f"b{len(self.anchors) + 1}"
                self.anchors[anchor_id] = Anchor(anchor_id, colour, x, y, t)
            else:
                anchor = self.anchors[anchor_id]
                anchor.x, anchor.y, anchor.last_seen = x, y, t
                anchor.sightings += 1
            self._track_anchor[track] = anchor_id
            updated.add(anchor_id)
            events.append(AnchorEvent(t, kind, anchor_id))
        live = {track for track, _, _, _ in seen}
        self._track_anchor = {k: v for k, v in self._track_anchor.items() if k in live}
        return events

    def _nearest(self, colour: str, x: float, y: float) -> str | None:
        best, best_distance = None, self.same_box
        for anchor in self.anchors.values():
            distance = math.hypot(anchor.x - x, anchor.y - y)
            if anchor.colour == colour and distance < best_distance:
                best, best_distance = anchor.id, distance
        return best


@dataclass
class BoxAnchoring:
    """The whole box pipeline: images and robot poses in, anchors out."""

    camera: Camera = field(default_factory=Camera)
    tracker: BoxTracker = field(default_factory=BoxTracker)
    store: AnchorStore = field(default_factory=AnchorStore)

    def observe(self, t: float, pose: tuple[float, float, float], image: np.ndarray) -> list[AnchorEvent]:
        """Process one camera frame taken at time ``t`` from robot pose ``(x, y, theta)``."""
        seen = []
        for detection in self.tracker.step(image):
            u, v = detection.bottom_centre
            position = self.camera.box_position(u, v, pose)
            if position is not None:
                seen.append((detection.track, detection.colour, position[0], position[1]))
        return self.store.update(t, seen)


def box_ids(world: World, anchors: dict[str, Anchor]) -> dict[str, str]:
    """Anchor id -> the id of its box in ``world``: the anchor's, prefixed with ``box-`` while a place has that
    id or PDDL name."""
    taken = set(world.places) | {sanitise(p) for p in world.places}
    result = {}
    for anchor_id in anchors:
        box_id = anchor_id
        while box_id in taken or sanitise(box_id) in taken:
            box_id = f"box-{box_id}"
        result[anchor_id] = box_id
    return result


def boxes_in_world(world: World, anchors: dict[str, Anchor], room_of: dict[str, str] | None = None) -> World:
    """The world with its boxes replaced by the anchors, each at the nearest place of the room it is in.

    ``room_of`` gives the room of an anchor when known (from the segmentation); otherwise the room is that
    of the nearest room centre or distinctive place (door places sit on room borders and are skipped). A box
    takes its anchor's id, prefixed with ``box-`` when a place already has that id or PDDL name.
    """
    places = list(world.places.values())
    inner = [p for p in places if p.kind != "door"] or places
    ids = box_ids(world, anchors)
    boxes = {}
    for anchor in sorted(anchors.values(), key=lambda a: int(a.id[1:])):
        box_id = ids[anchor.id]
        room = (room_of or {}).get(anchor.id)
        if room is None:
            room = min(inner, key=lambda p: math.hypot(p.x - anchor.x, p.y - anchor.y)).room
        candidates = [p for p in places if p.room == room] or places
        at = min(candidates, key=lambda p: (math.hypot(p.x - anchor.x, p.y - anchor.y), p.id))
        boxes[box_id] = Box(box_id, anchor.colour, at=at.id)
    return world.with_changes(boxes=boxes)
