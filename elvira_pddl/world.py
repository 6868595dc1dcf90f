"""The world model: places, connections, boxes and the robot, with a validated JSON format.

The JSON world file (``"format": "elvira-world"``) is documented in the README. ``load_world`` rejects bad
input with ``BadInput`` carrying a one-line message; ``save_world`` writes atomically.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, cast

from elvira_pddl.capacity import paused_gc
from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import check_format, read_json, write_json_atomic
from elvira_pddl.graphs import Graph, is_connected, node_connected_component
from elvira_pddl.names import build_name_map
from elvira_pddl.sites import check_sites

FORMAT = "elvira-world"
FORMAT_VERSION = 1
#: format versions this loader reads
SUPPORTED_FORMAT_VERSIONS = (1,)
PLACE_KINDS = ("room-centre", "door", "place", "stairs", "lift")
#: bounds that keep every derived number meaningful (centimetre integer costs, float coordinates)
MAX_LENGTH_M = 1.0e6
MAX_COORDINATE_M = 1.0e7
MAX_TEXT = 256


@dataclass(frozen=True)
class Place:
    """A distinctive place: a room centre, a door (connection point), a stairs or lift landing, or another place
    in a room. ``building`` and ``floor`` (set together or not at all) say where it is on a campus."""

    id: str
    x: float
    y: float
    room: str
    kind: str = "place"
    building: str | None = None
    floor: int | None = None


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
    _graph: Graph | None = field(default=None, repr=False, compare=False)
    _pddl_names: dict[str, str] | None = field(default=None, repr=False, compare=False)

    # ----------------------------------------------------------------- queries
    def graph(self) -> Graph:
        """The place graph: nodes carry ``x``, ``y``, ``room``, ``kind``; edges carry ``length``."""
        if self._graph is None:
            g = Graph()
            with paused_gc():
                g.add_nodes_from((p.id, _node_attributes(p)) for p in self.places.values())
                g.add_edges_from((c.a, c.b, {"length": c.length}) for c in self.connections)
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
            "places": [_place_dict(p) for p in self.places.values()],
            "connections": [{"a": c.a, "b": c.b, "length": round(c.length, 4)} for c in self.connections],
            "boxes": boxes,
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "world") -> World:
        """Build and validate a world from its JSON form; raise ``BadInput`` with a one-line reason."""
        with paused_gc():
            return _parse_world(data, source)


def _node_attributes(p: Place) -> dict[str, Any]:
    if p.building is None:
        return {"x": p.x, "y": p.y, "room": p.room, "kind": p.kind}
    return {"x": p.x, "y": p.y, "room": p.room, "kind": p.kind, "building": p.building, "floor": p.floor}


def _place_dict(p: Place) -> dict[str, Any]:
    entry: dict[str, Any] = {"id": p.id, "x": round(p.x, 4), "y": round(p.y, 4), "room": p.room, "kind": p.kind}
    if p.building is not None:
        entry["building"] = p.building
        entry["floor"] = p.floor
    return entry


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
    given = _need(entry, key, (int, float), where)
    try:
        value = float(given)
    except OverflowError:  # an integer beyond any float (from GraphML, or a dictionary made in Python)
        raise BadInput(f"{where}: {key!r} must be a finite number of at most {bound:g} in size, "
                       f"got an integer of {len(str(abs(given))) if abs(given) < 10 ** 4000 else 'over 4000'} digits") from None
    if not math.isfinite(value) or abs(value) > bound:
        raise BadInput(f"{where}: {key!r} must be a finite number of at most {bound:g} in size, got {value!r}")
    return value


def _parse_world(data: Any, source: str) -> World:
    if not isinstance(data, dict):
        raise BadInput(f"{source}: a world file holds one JSON object")
    check_format(data, source, FORMAT, SUPPORTED_FORMAT_VERSIONS)
    places = _parse_places(_need(data, "places", list, source), source)
    if not places:
        raise BadInput(f"{source}: the world has no places")
    connections = _parse_connections(_need(data, "connections", list, source), places, source)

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
    if len(places) > 1 and not any(c.a == robot or c.b == robot for c in connections):
        raise BadInput(f"{source}: robot place {robot!r} has no connection to any other place")
    try:
        check_sites({p.id: (p.room, p.kind, p.building, p.floor) for p in places.values()},
                    [(c.a, c.b) for c in connections], robot)
    except BadInput as exc:
        raise BadInput(f"{source}: {exc}") from None
    try:
        world.pddl_names()
    except BadInput as exc:
        raise BadInput(f"{source}: {exc}") from None
    return world


_NUMBERS = (int, float)


def _plain(text: str) -> bool:
    """Whether ``text`` surely passes ``_ident``'s checks (not blank, printable, short); when not, the slow path
    decides and names the problem."""
    return 0 < len(text) <= MAX_TEXT and text.isprintable() and not text.isspace()


def _parse_places(entries: list[Any], source: str) -> dict[str, Place]:
    """The places of a world file; the common, well-formed entry takes a fast path, anything else
    ``_parse_place``, which names the problem."""
    places: dict[str, Place] = {}
    kinds = frozenset(PLACE_KINDS)
    for i, entry in enumerate(entries):
        if type(entry) is dict:
            pid, x, y, room = entry.get("id"), entry.get("x"), entry.get("y"), entry.get("room")
            kind, building, floor = entry.get("kind", "place"), entry.get("building"), entry.get("floor")
            if (type(pid) is str and type(room) is str and type(x) in _NUMBERS and type(y) in _NUMBERS
                    and type(kind) is str and kind in kinds and pid not in places and _plain(pid) and _plain(room)
                    and ((building is None and floor is None and "building" not in entry and "floor" not in entry)
                         or (type(building) is str and type(floor) is int and _plain(building)))
                    and abs(cast(float, x)) <= MAX_COORDINATE_M and abs(cast(float, y)) <= MAX_COORDINATE_M):
                places[pid] = Place(pid, float(cast(float, x)), float(cast(float, y)), room, kind, building, floor)
                continue
        place = _parse_place(entry, places, f"{source}: places[{i}]")
        places[place.id] = place
    return places


def _parse_place(entry: Any, places: dict[str, Place], where: str) -> Place:
    pid = _ident(entry, "id", where)
    if pid in places:
        raise BadInput(f"{where}: duplicate place id {pid!r}")
    x = _number(entry, "x", where, MAX_COORDINATE_M)
    y = _number(entry, "y", where, MAX_COORDINATE_M)
    room = _ident(entry, "room", where)
    kind = entry.get("kind", "place")
    if not isinstance(kind, str) or kind not in PLACE_KINDS:
        raise BadInput(f"{where}: kind {kind!r} of {pid!r} is not one of {', '.join(PLACE_KINDS)}")
    building, floor = _site(entry, pid, where)
    return Place(pid, x, y, room, kind, building, floor)


def _parse_connections(entries: list[Any], places: dict[str, Place], source: str) -> list[Connection]:
    """The connections of a world file (fast path for well-formed entries, as ``_parse_places``)."""
    connections: list[Connection] = []
    seen: set[tuple[str, str]] = set()
    for i, entry in enumerate(entries):
        if type(entry) is dict:
            a, b, length = entry.get("a"), entry.get("b"), entry.get("length")
            if type(a) is str and type(b) is str and type(length) in _NUMBERS and a in places and b in places:
                key = (a, b) if a < b else (b, a)
                if a != b and key not in seen and 0 <= cast(float, length) <= MAX_LENGTH_M:  # an int of any size too
                    seen.add(key)
                    connections.append(Connection(a, b, float(cast(float, length))))
                    continue
        connections.append(_parse_connection(entry, places, seen, f"{source}: connections[{i}]"))
    return connections


def _parse_connection(entry: Any, places: dict[str, Place], seen: set[tuple[str, str]], where: str) -> Connection:
    a, b = _ident(entry, "a", where), _ident(entry, "b", where)
    for end in (a, b):
        if end not in places:
            raise BadInput(f"{where}: unknown place {end!r}")
    if a == b:
        raise BadInput(f"{where}: connection from {a!r} to itself")
    key = (a, b) if a < b else (b, a)
    if key in seen:
        raise BadInput(f"{where}: duplicate connection {a!r}-{b!r}")
    seen.add(key)
    if "length" in entry:
        length = _number(entry, "length", where, MAX_LENGTH_M)
    else:
        length = math.dist((places[a].x, places[a].y), (places[b].x, places[b].y))
    if not 0 <= length <= MAX_LENGTH_M:
        raise BadInput(f"{where}: length {length!r} must be a number from 0 to {MAX_LENGTH_M:g} metres")
    return Connection(a, b, length)


def _site(entry: dict[str, Any], pid: str, where: str) -> tuple[str | None, int | None]:
    """The optional ``building`` and ``floor`` of a place entry (both or neither)."""
    has_building, has_floor = "building" in entry, "floor" in entry
    if has_building != has_floor:
        raise BadInput(f"{where}: place {pid!r} needs both 'building' and 'floor', or neither")
    if not has_building:
        return None, None
    building = _ident(entry, "building", where)
    floor = _need(entry, "floor", int, where)
    return building, int(floor)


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
    with paused_gc():
        return World.from_dict(read_json(path), str(path))


def save_world(world: World, path: str | Path) -> None:
    """Write the world file atomically."""
    write_json_atomic(path, world.to_dict())


def reachable_places(world: World, start: str | None = None) -> set[str]:
    """Places reachable from ``start`` (default: the robot's place)."""
    return node_connected_component(world.graph(), start or world.robot)


def iter_box_ids(world: World) -> Iterable[str]:
    """Box ids in a stable order."""
    return sorted(world.boxes)


def world_summary(world: World) -> dict[str, Any]:
    """Counts and stacks of a world (what ``world show`` prints)."""
    g = world.graph()
    return {
        "name": world.name, "version": world.version, "places": len(world.places), "rooms": len(world.rooms()),
        "connections": len(world.connections), "boxes": len(world.boxes), "robot": world.robot,
        "connected": is_connected(g),
        "total_length_m": round(sum(c.length for c in world.connections), 2),
        "stacks": world.stacks(),
        "kinds": {k: sum(1 for p in world.places.values() if p.kind == k) for k in PLACE_KINDS},
        "buildings": len({p.building for p in world.places.values() if p.building is not None}),
        "floors": len({(p.building, p.floor) for p in world.places.values() if p.building is not None}),
    }
