"""Incremental world changes as versioned, JSON-serialisable events, and the event log.

An event is one change of the symbolic model: a place or a connection added or removed, a box appearing,
moving or disappearing. ``apply_event`` checks it against the world and returns the changed world with its
``version`` bumped by one; an inapplicable event raises ``EventError`` and changes nothing. The event log is
JSON Lines, one ``LoggedEvent`` a line:
``{"t": 60.0, "version": 12, "source": "anchoring", "event": {"type": "remove-place", "id": "r3-p2"}}``.

>>> from elvira_pddl.world import World
>>> w = World.from_dict({"places": [{"id": "a", "x": 0, "y": 0, "room": "r"}], "connections": [], "robot": "a"})
>>> w = apply_event(w, AddPlace("b", 3.0, 4.0, "r"))
>>> w = apply_event(w, AddConnection("a", "b"))
>>> w.version, w.connections[0].length
(2, 5.0)
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, ClassVar

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import append_line, loads_json, read_text, write_text_atomic
from elvira_pddl.world import PLACE_KINDS, Box, Connection, Place, World


class EventError(BadInput):
    """An event that cannot be applied to the world (unknown ids, a box that is not clear...)."""


@dataclass(frozen=True)
class AddPlace:
    """A new distinctive place."""

    id: str
    x: float
    y: float
    room: str
    kind: str = "place"
    name: ClassVar[str] = "add-place"


@dataclass(frozen=True)
class RemovePlace:
    """A place that is gone, with its connections; no box may stand there and the robot may not be there."""

    id: str
    name: ClassVar[str] = "remove-place"


@dataclass(frozen=True)
class AddConnection:
    """A new connection; ``length`` None means the straight-line distance."""

    a: str
    b: str
    length: float | None = None
    name: ClassVar[str] = "add-connection"


@dataclass(frozen=True)
class RemoveConnection:
    """A connection that is gone (a closed door, a blocked passage)."""

    a: str
    b: str
    name: ClassVar[str] = "remove-connection"


@dataclass(frozen=True)
class AddBox:
    """A box that appears on the floor at ``at`` or on the clear box ``on``."""

    id: str
    colour: str
    at: str | None = None
    on: str | None = None
    name: ClassVar[str] = "add-box"


@dataclass(frozen=True)
class MoveBox:
    """A clear box seen somewhere else: on the floor at ``at`` or on the clear box ``on``."""

    id: str
    at: str | None = None
    on: str | None = None
    name: ClassVar[str] = "move-box"


@dataclass(frozen=True)
class RemoveBox:
    """A clear box that disappeared."""

    id: str
    name: ClassVar[str] = "remove-box"


Event = AddPlace | RemovePlace | AddConnection | RemoveConnection | AddBox | MoveBox | RemoveBox
EVENT_TYPES: dict[str, type] = {t.name: t for t in (AddPlace, RemovePlace, AddConnection, RemoveConnection,
                                                    AddBox, MoveBox, RemoveBox)}
GROUND_EVENTS = (AddPlace, RemovePlace, AddConnection, RemoveConnection)


def event_to_dict(event: Event) -> dict[str, Any]:
    """The JSON form: ``{"type": "add-place", "id": ..., ...}`` (None fields left out)."""
    return {"type": event.name, **{k: v for k, v in asdict(event).items() if v is not None}}


def event_from_dict(data: Any) -> Event:
    """Inverse of ``event_to_dict``; ``BadInput`` on an unknown type or fields."""
    if not isinstance(data, dict) or data.get("type") not in EVENT_TYPES:
        raise BadInput(f"not a world event: {data!r}")
    fields = {k: v for k, v in data.items() if k != "type"}
    try:
        return EVENT_TYPES[data["type"]](**fields)
    except TypeError as exc:
        raise BadInput(f"bad {data['type']} event {data!r}: {exc}") from None


def is_ground_event(event: Event) -> bool:
    """Whether the event changes the place graph (and so the ground level of every hierarchy)."""
    return isinstance(event, GROUND_EVENTS)


# --------------------------------------------------------------------- applying events
def _need(condition: bool, event: Event, reason: str) -> None:
    if not condition:
        raise EventError(f"cannot apply {event.name} {event_to_dict(event)}: {reason}")


def _clear(world: World, box: str) -> bool:
    return all(b.on != box for b in world.boxes.values())


def _support_ok(world: World, event: AddBox | MoveBox) -> None:
    _need((event.at is None) != (event.on is None), event, "exactly one of 'at' and 'on' is needed")
    if event.at is not None:
        _need(event.at in world.places, event, f"unknown place {event.at!r}")
    else:
        _need(event.on in world.boxes and event.on != event.id, event, f"cannot go on {event.on!r}")
        _need(_clear(world, str(event.on)), event, f"box {event.on!r} is not clear")


def apply_event(world: World, event: Event) -> World:
    """The world after ``event``, version + 1; ``EventError`` when the event does not apply."""
    places, boxes, connections = world.places, world.boxes, world.connections
    if isinstance(event, AddPlace):
        _need(event.id not in places and event.id not in boxes, event, "the id is taken")
        _need(event.kind in PLACE_KINDS and math.isfinite(event.x) and math.isfinite(event.y), event, "bad place")
        places = {**places, event.id: Place(event.id, float(event.x), float(event.y), event.room, event.kind)}
    elif isinstance(event, RemovePlace):
        _need(event.id in places, event, "unknown place")
        _need(world.robot != event.id, event, "the robot is there")
        _need(all(b.at != event.id for b in boxes.values()), event, "a box stands there")
        places = {k: v for k, v in places.items() if k != event.id}
        connections = [c for c in connections if event.id not in (c.a, c.b)]
    elif isinstance(event, AddConnection):
        _need(event.a in places and event.b in places and event.a != event.b, event, "needs two known places")
        _need(not world.graph().has_edge(event.a, event.b), event, "the connection exists")
        pa, pb = places[event.a], places[event.b]
        length = math.dist((pa.x, pa.y), (pb.x, pb.y)) if event.length is None else float(event.length)
        _need(math.isfinite(length) and length >= 0, event, "length must be finite and >= 0")
        connections = [*connections, Connection(event.a, event.b, length)]
    elif isinstance(event, RemoveConnection):
        _need(world.graph().has_edge(event.a, event.b), event, "no such connection")
        connections = [c for c in connections if {c.a, c.b} != {event.a, event.b}]
    elif isinstance(event, AddBox):
        _need(event.id not in boxes and event.id not in places, event, "the id is taken")
        _support_ok(world, event)
        boxes = {**boxes, event.id: Box(event.id, event.colour, event.at, event.on)}
    elif isinstance(event, MoveBox):
        _need(event.id in boxes, event, "unknown box")
        _need(_clear(world, event.id), event, "the box is not clear")
        _support_ok(world, event)
        boxes = {**boxes, event.id: Box(event.id, boxes[event.id].colour, event.at, event.on)}
    elif isinstance(event, RemoveBox):
        _need(event.id in boxes, event, "unknown box")
        _need(_clear(world, event.id), event, "the box is not clear")
        boxes = {k: v for k, v in boxes.items() if k != event.id}
    else:
        raise EventError(f"unknown event {event!r}")
    return world.with_changes(places=places, connections=connections, boxes=boxes)


def apply_events(world: World, events: Iterable[Event]) -> World:
    """Apply events in order (each bumps the version); the first that does not apply raises ``EventError``."""
    for event in events:
        world = apply_event(world, event)
    return world


# --------------------------------------------------------------------- the log
@dataclass(frozen=True)
class LoggedEvent:
    """An applied event: simulated time, the world version it produced and who reported it."""

    t: float
    version: int
    source: str
    event: Event

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "version": self.version, "source": self.source, "event": event_to_dict(self.event)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LoggedEvent:
        return cls(float(data["t"]), int(data["version"]), str(data["source"]), event_from_dict(data["event"]))


def append_logged(path: str | Path, entries: Iterable[LoggedEvent]) -> None:
    """Append entries to a JSON Lines event log."""
    text = "".join(json.dumps(e.to_dict()) + "\n" for e in entries)
    if text:
        append_line(path, text.encode("utf-8"))


def read_event_log(path: str | Path) -> list[LoggedEvent]:
    """Every entry of an event log; ``BadInput`` naming the line of a malformed one."""
    entries = []
    for number, line in enumerate(read_text(path).splitlines(), 1):
        if not line.strip():
            continue
        try:
            entries.append(LoggedEvent.from_dict(loads_json(line)))
        except (ValueError, KeyError, TypeError, RecursionError, BadInput) as exc:
            raise BadInput(f"{path}:{number}: bad event log line ({type(exc).__name__}: {exc})"[:300]) from None
    return entries


def truncate_event_log(path: str | Path, count: int) -> None:
    """Keep the first ``count`` entries of the log (resuming from a checkpoint that logged that many)."""
    entries = read_event_log(path) if Path(path).exists() else []
    write_text_atomic(path, "".join(json.dumps(e.to_dict()) + "\n" for e in entries[:count]))
