"""The world model: places, connections, boxes and the robot, with a validated JSON format.

The JSON world file (``"format": "elvira-world"``) is documented in the README. ``load_world`` rejects bad
input with ``BadInput`` carrying a one-line message; ``save_world`` writes atomically.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import networkx as nx

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import check_format, read_json, write_json_atomic
from elvira_pddl.names import build_name_map

FORMAT = "elvira-world"
FORMAT_VERSION = 1
#: format versions this loader reads
SUPPORTED_FORMAT_VERSIONS = (1,)
PLACE_KINDS = ("room-centre", "door", "place")
#: bounds that keep every derived number meaningful (centimetre integer costs, float coordinates)
MAX_LENGTH_M = 1.0e6
MAX_COORDINATE_M = 1.0e7
MAX_TEXT = 256


@dataclass(frozen=True)
class Place:
    """A distinctive place: a room centre, a door (connection point) or another place in a room."""

    id: str
    x: float
    y: float
    room: str
    kind: str = "place"


@dataclass(frozen=True)
class Connection:
    """An undirected, navigable connection between two places, ``length`` in metres."""

    a: str
    b: str
    length: float


@dataclass(frozen=True)
class Box:
    """A box on the floor at place ``at`` or stacked on box ``on`` (exactly one of the two is set)."""

    id: str
    colour: str
    at: str | None = None
    on: str | None = None


@dataclass
class World:
    """A validated world; build it with ``World.from_dict`` or ``load_world`` to get the checks."""

    name: str
    places: dict[str, Place]
    connections: list[Connection]
    boxes: dict[str, Box]
    robot: str
    version: int = 0
    _graph: nx.Graph | None = field(default=None, repr=False, compare=False)
    _pddl_names: dict[str, str] | None = field(default=None, repr=False, compare=False)

    # ----------------------------------------------------------------- queries
    def graph(self) -> nx.Graph:
        """The place graph: nodes carry ``x``, ``y``, ``room``, ``kind``; edges carry ``length``."""
        if self._graph is None:
            g = nx.Graph()
            for p in self.places.values():
                g.add_node(p.id, x=p.x, y=p.y, room=p.room, kind=p.kind)
            for c in self.connections:
                g.add_edge(c.a, c.b, length=c.length)
            self._graph = g
        return self._graph

    def box_place(self, box_id: str) -> str:
        """The place a box is at, following the stack down to the box on the floor."""
        box = self.boxes[box_id]
        while box.on is not None:
            box = self.boxes[box.on]
        assert box.at is not None
        return box.at

    def stacks(self) -> list[list[str]]:
        """Every stack of boxes, bottom first, in box-id order of the bottom box."""
        above = {b.on: b.id for b in self.boxes.values() if b.on is not None}
        result = []
        for box in sorted(self.boxes.values(), key=lambda b: b.id):
            if box.at is None:
                continue
            stack = [box.id]
            while stack[-1] in above:
                stack.append(above[stack[-1]])
            result.append(stack)
        return result

    def rooms(self) -> dict[str, list[str]]:
        """Room id -> ids of its places, in place order."""
        result: dict[str, list[str]] = {}
        for p in self.places.values():
            result.setdefault(p.room, []).append(p.id)
        return result

    def pddl_names(self) -> dict[str, str]:
        """World id (place or box) -> PDDL object name; ids that are valid PDDL names map to themselves."""
        if self._pddl_names is None:
            self._pddl_names = build_name_map(list(self.places) + list(self.boxes), "place/box")
        return self._pddl_names

    def with_changes(self, **changes: Any) -> World:
        """A copy with fields replaced and the version bumped (the derived graph and names are dropped)."""
        changes.setdefault("version", self.version + 1)
        return replace(self, _graph=None, _pddl_names=None, **changes)

    # ----------------------------------------------------------------- (de)serialisation
    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready form of the world (the world file format)."""
        boxes = []
        for b in self.boxes.values():
            entry: dict[str, Any] = {"id": b.id, "colour": b.colour}
            if b.on is not None:
                entry["on"] = b.on
            else:
                entry["at"] = b.at
            boxes.append(entry)
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "name": self.name,
            "version": self.version,
            "robot": self.robot,
            "places": [
                {"id": p.id, "x": round(p.x, 4), "y": round(p.y, 4), "room": p.room, "kind": p.kind}
                for p in self.places.values()
            ],
            "connections": [{"a": c.a, "b": c.b, "length": round(c.length, 4)} for c in self.connections],
            "boxes": boxes,
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "world") -> World:
        """Build and validate a world from its JSON form; raise ``BadInput`` with a one-line reason."""
        return _parse_world(data, source)


# --------------------------------------------------------------------- parsing and checks
def _need(entry: Any, key: str, kinds: type | tuple[type, ...], where: str) -> Any:
    if not isinstance(entry, dict):
        raise BadInput(f"{where}: expected an object, got {type(entry).__name__}")
    if key not in entry:
        raise BadInput(f"{where}: missing key {key!r}")
    value = entry[key]
    if isinstance(value, bool) or not isinstance(value, kinds):
        raise BadInput(f"{where}: {key!r} has the wrong type ({type(value).__name__})")
    return value


def check_text(value: str, what: str) -> str:
    """``value`` if it is printable text of at most ``MAX_TEXT`` characters (no control characters: they would
    forge lines in text output and cannot be written in XML), else ``BadInput``."""
    if len(value) > MAX_TEXT:
        raise BadInput(f"{what} is longer than {MAX_TEXT} characters")
    if any(ord(c) < 32 or 127 <= ord(c) < 160 for c in value):
        raise BadInput(f"{what} {value!r} contains control characters")
    return value


def _ident(entry: Any, key: str, where: str) -> str:
    value = _need(entry, key, str, where)
    if not value.strip():
        raise BadInput(f"{where}: {key!r} is empty")
    return check_text(value, f"{where}: {key!r}")


def _number(entry: Any, key: str, where: str, bound: float) -> float:
    value = float(_need(entry, key, (int, float), where))
    if not math.isfinite(value) or abs(value) > bound:
        raise BadInput(f"{where}: {key!r} must be a finite number of at most {bound:g} in size, got {value!r}")
    return value


def _parse_world(data: Any, source: str) -> World:
    if not isinstance(data, dict):
        raise BadInput(f"{source}: a world file holds one JSON object")
    check_format(data, source, FORMAT, SUPPORTED_FORMAT_VERSIONS)
    places: dict[str, Place] = {}
    for i, entry in enumerate(_need(data, "places", list, source)):
        where = f"{source}: places[{i}]"
        pid = _ident(entry, "id", where)
        if pid in places:
            raise BadInput(f"{where}: duplicate place id {pid!r}")
        x = _number(entry, "x", where, MAX_COORDINATE_M)
        y = _number(entry, "y", where, MAX_COORDINATE_M)
        room = _ident(entry, "room", where)
        kind = entry.get("kind", "place")
        if kind not in PLACE_KINDS:
            raise BadInput(f"{where}: kind {kind!r} of {pid!r} is not one of {', '.join(PLACE_KINDS)}")
        places[pid] = Place(pid, x, y, room, kind)
    if not places:
        raise BadInput(f"{source}: the world has no places")

    connections: list[Connection] = []
    seen_edges: set[frozenset[str]] = set()
    for i, entry in enumerate(_need(data, "connections", list, source)):
        where = f"{source}: connections[{i}]"
        a, b = _ident(entry, "a", where), _ident(entry, "b", where)
        for end in (a, b):
            if end not in places:
                raise BadInput(f"{where}: unknown place {end!r}")
        if a == b:
            raise BadInput(f"{where}: connection from {a!r} to itself")
        key = frozenset((a, b))
        if key in seen_edges:
            raise BadInput(f"{where}: duplicate connection {a!r}-{b!r}")
        seen_edges.add(key)
        if "length" in entry:
            length = _number(entry, "length", where, MAX_LENGTH_M)
        else:
            length = math.dist((places[a].x, places[a].y), (places[b].x, places[b].y))
        if not 0 <= length <= MAX_LENGTH_M:
            raise BadInput(f"{where}: length {length!r} must be a number from 0 to {MAX_LENGTH_M:g} metres")
        connections.append(Connection(a, b, length))

    boxes: dict[str, Box] = {}
    box_entries = data.get("boxes", [])
    if not isinstance(box_entries, list):
        raise BadInput(f"{source}: 'boxes' must be a list, got {type(box_entries).__name__}")
    for i, entry in enumerate(box_entries):
        where = f"{source}: boxes[{i}]"
        bid = _ident(entry, "id", where)
        if bid in boxes:
            raise BadInput(f"{where}: duplicate box id {bid!r}")
        if bid in places:
            raise BadInput(f"{where}: box id {bid!r} is also a place id")
        colour = check_text(_need(entry, "colour", str, where), f"{where}: 'colour'") if "colour" in entry \
            else "unknown"
        at, on = entry.get("at"), entry.get("on")
        for field_name, value in (("at", at), ("on", on)):
            if value is not None and not isinstance(value, str):
                raise BadInput(f"{where}: {field_name!r} must be an id (a string), got {type(value).__name__}")
        if (at is None) == (on is None):
            raise BadInput(f"{where}: box {bid!r} needs exactly one of 'at' (a place) or 'on' (a box)")
        if at is not None and at not in places:
            raise BadInput(f"{where}: box {bid!r} is at unknown place {at!r}")
        if on == bid:
            raise BadInput(f"{where}: box {bid!r} is on itself")
        boxes[bid] = Box(bid, colour, at, on)
    _check_stacks(boxes, source)

    robot = _ident(data, "robot", source)
    if robot not in places:
        raise BadInput(f"{source}: robot is at unknown place {robot!r}")
    name = data.get("name", "world")
    if not isinstance(name, str):
        raise BadInput(f"{source}: 'name' must be a string, got {type(name).__name__}")
    check_text(name, f"{source}: 'name'")
    version = data.get("version", 0)
    if isinstance(version, bool) or not isinstance(version, int) or version < 0:
        raise BadInput(f"{source}: 'version' must be an integer >= 0, got {version!r}")
    world = World(
        name=name,
        places=places,
        connections=connections,
        boxes=boxes,
        robot=robot,
        version=version,
    )
    if len(places) > 1 and world.graph().degree(robot) == 0:
        raise BadInput(f"{source}: robot place {robot!r} has no connection to any other place")
    try:
        world.pddl_names()
    except BadInput as exc:
        raise BadInput(f"{source}: {exc}") from None
    return world


def _check_stacks(boxes: dict[str, Box], source: str) -> None:
    supporters: dict[str, str] = {}
    for box in boxes.values():
        if box.on is None:
            continue
        if box.on not in boxes:
            raise BadInput(f"{source}: box {box.id!r} is on unknown box {box.on!r}")
        if box.on in supporters:
            raise BadInput(f"{source}: boxes {supporters[box.on]!r} and {box.id!r} are both on {box.on!r}")
        supporters[box.on] = box.id
    for box in boxes.values():
        seen = {box.id}
        current = box
        while current.on is not None:
            current = boxes[current.on]
            if current.id in seen:
                raise BadInput(f"{source}: boxes stacked in a cycle through {box.id!r}")
            seen.add(current.id)


def load_world(path: str | Path) -> World:
    """Read and validate a world file; ``BadInput`` on anything unreadable or inconsistent."""
    return World.from_dict(read_json(path), str(path))


def save_world(world: World, path: str | Path) -> None:
    """Write the world file atomically."""
    write_json_atomic(path, world.to_dict())


def reachable_places(world: World, start: str | None = None) -> set[str]:
    """Places reachable from ``start`` (default: the robot's place)."""
    return set(nx.node_connected_component(world.graph(), start or world.robot))


def iter_box_ids(world: World) -> Iterable[str]:
    """Box ids in a stable order."""
    return sorted(world.boxes)


def world_summary(world: World) -> dict[str, Any]:
    """Counts and stacks of a world (what ``world show`` prints)."""
    g = world.graph()
    return {
        "name": world.name, "version": world.version, "places": len(world.places), "rooms": len(world.rooms()),
        "connections": len(world.connections), "boxes": len(world.boxes), "robot": world.robot,
        "connected": nx.is_connected(g),
        "total_length_m": round(sum(c.length for c in world.connections), 2),
        "stacks": world.stacks(),
        "kinds": {k: sum(1 for p in world.places.values() if p.kind == k) for k in PLACE_KINDS},
    }
