"""A world as GraphML and back, without loss (``world graphml`` and ``world import-graphml``).

The place graph is the GraphML graph (undirected): one node per place, with the place id as the node id, and
one edge per connection, in the world's order (``source`` is the connection's ``a``). Everything else is typed
GraphML data:

* graph: ``format`` (``elvira-world``), ``format_version``, ``name``, ``version`` (the world version), ``robot``,
  ``box_order`` (the box ids in the world file's order, a JSON list);
* node: ``x``, ``y`` (metres, doubles written exactly), ``room``, ``kind`` (``room-centre``, ``door``, ``place``,
  ``stairs``, ``lift``), ``building`` and ``floor`` (on a campus; omitted outdoors and elsewhere), ``stacks`` (the boxes standing at the place: a JSON list of stacks, each bottom first, each box
  ``{"id": ..., "colour": ...}``; omitted where no box stands) and ``boxes`` (how many boxes stand there);
* edge: ``length`` (metres).

Ids are XML attribute values, so ids with blanks, quotes or any other character XML 1.0 can hold survive.
``read_graphml`` reads such a file back, and also GraphML written by other tools (networkx, yEd, Gephi) as long
as every node has ``x``, ``y`` and ``room`` and the graph has a ``robot`` (``kind`` defaults to ``place``,
``length`` to the straight-line distance); the result goes through the world file's checks.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape, quoteattr

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import loads_json, read_text, write_text_atomic
from elvira_pddl.world import FORMAT, FORMAT_VERSION, World

NS = "http://graphml.graphdrawing.org/xmlns"
#: (id, domain, name, GraphML type) of every key written
KEYS = (
    ("g_format", "graph", "format", "string"),
    ("g_format_version", "graph", "format_version", "int"),
    ("g_name", "graph", "name", "string"),
    ("g_version", "graph", "version", "int"),
    ("g_robot", "graph", "robot", "string"),
    ("g_box_order", "graph", "box_order", "string"),
    ("n_x", "node", "x", "double"),
    ("n_y", "node", "y", "double"),
    ("n_room", "node", "room", "string"),
    ("n_kind", "node", "kind", "string"),
    ("n_building", "node", "building", "string"),
    ("n_floor", "node", "floor", "int"),
    ("n_stacks", "node", "stacks", "string"),
    ("n_boxes", "node", "boxes", "int"),
    ("e_length", "edge", "length", "double"),
)
_KEY_ID = {(domain, name): key for key, domain, name, _ in KEYS}
#: characters XML 1.0 cannot hold
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff\ud800-\udfff]")


def _check_xml(text: str, what: str) -> str:
    bad = _NOT_XML.search(text)
    if bad:
        raise BadInput(f"{what} {text!r} holds the character U+{ord(bad.group()):04X}, which GraphML (XML 1.0) "
                       f"cannot hold")
    return text


def _attr(text: str, what: str) -> str:
    return quoteattr(_check_xml(text, what), {"\n": "&#10;", "\r": "&#13;", "\t": "&#9;"})


def _data(domain: str, name: str, value: Any, what: str) -> str:
    text = repr(value) if isinstance(value, float) else str(value)
    return f'<data key="{_KEY_ID[(domain, name)]}">{escape(_check_xml(text, what), {chr(13): "&#13;"})}</data>'


def graphml_text(world: World) -> str:
    """The GraphML document of ``world`` (see the module docstring)."""
    above = {b.on: b for b in world.boxes.values() if b.on is not None}
    stacks: dict[str, list[list[dict[str, str]]]] = {}
    for box in world.boxes.values():
        if box.at is None:
            continue
        stack, current = [], box
        while True:
            stack.append({"id": current.id, "colour": current.colour})
            if current.id not in above:
                break
            current = above[current.id]
        stacks.setdefault(box.at, []).append(stack)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             (f'<graphml xmlns="{NS}" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
              f'xsi:schemaLocation="{NS} {NS}/1.0/graphml.xsd">')]
    for key, domain, name, kind in KEYS:
        lines.append(f'  <key id="{key}" for="{domain}" attr.name="{name}" attr.type="{kind}"/>')
    lines.append('  <graph id="G" edgedefault="undirected">')
    for name, value in (("format", FORMAT), ("format_version", FORMAT_VERSION), ("name", world.name),
                        ("version", world.version), ("robot", world.robot),
                        ("box_order", json.dumps(list(world.boxes), ensure_ascii=False))):
        lines.append("    " + _data("graph", name, value, f"world {name}"))
    for place in world.places.values():
        what = f"place id {place.id!r}:"
        data = [_data("node", "x", float(place.x), what), _data("node", "y", float(place.y), what),
                _data("node", "room", place.room, f"{what} room"), _data("node", "kind", place.kind, what)]
        if place.building is not None:
            data += [_data("node", "building", place.building, f"{what} building"),
                     _data("node", "floor", place.floor, what)]
        if place.id in stacks:
            here = stacks[place.id]
            for stack in here:
                for item in stack:
                    _check_xml(item["id"], "box id")
                    _check_xml(item["colour"], f"colour of box {item['id']!r}:")
            data.append(_data("node", "stacks", json.dumps(here, ensure_ascii=False), what))
            data.append(_data("node", "boxes", sum(len(s) for s in here), what))
        lines.append(f"    <node id={_attr(place.id, 'place id')}>" + "".join(data) + "</node>")
    for k, c in enumerate(world.connections):
        lines.append(f'    <edge id="e{k}" source={_attr(c.a, "place id")} target={_attr(c.b, "place id")}>'
                     + _data("edge", "length", float(c.length), "length") + "</edge>")
    lines += ["  </graph>", "</graphml>", ""]
    return "\n".join(lines)


def write_graphml(world: World, path: str | Path) -> None:
    """Write ``world`` as GraphML to ``path``, atomically."""
    write_text_atomic(path, graphml_text(world))


# --------------------------------------------------------------------------- reading
def _convert(text: str, kind: str, where: str) -> Any:
    try:
        if kind in ("int", "long"):
            return int(text.strip())
        if kind in ("float", "double"):
            return float(text.strip())
        if kind == "boolean":
            return text.strip().lower() in ("true", "1")
    except ValueError:
        raise BadInput(f"{where}: {text[:40]!r}{'...' if len(text) > 40 else ''} is not a GraphML {kind}") from None
    return text


class _Keys:
    """The ``<key>`` declarations of a document: data key id -> (name, type), and defaults per domain."""

    def __init__(self, root: ET.Element, source: str) -> None:
        self.by_id: dict[str, tuple[str, str, str]] = {}
        self.defaults: dict[str, dict[str, Any]] = {"graph": {}, "node": {}, "edge": {}}
        for key in root.findall(f"{{{NS}}}key"):
            kid, name = key.get("id"), key.get("attr.name") or key.get("id")
            if kid is None or name is None:
                continue
            domain, kind = key.get("for", "all"), key.get("attr.type", "string")
            self.by_id[kid] = (domain, name, kind)
            default = key.find(f"{{{NS}}}default")
            if default is not None and default.text is not None:
                for d in (("graph", "node", "edge") if domain == "all" else (domain,)):
                    if d in self.defaults:
                        self.defaults[d][name] = _convert(default.text, kind, f"{source}: default of {name!r}")

    def values(self, element: ET.Element, domain: str, where: str) -> dict[str, Any]:
        result = dict(self.defaults[domain])
        for data in element.findall(f"{{{NS}}}data"):
            known = self.by_id.get(data.get("key", ""))
            if known is None:
                continue
            _, name, kind = known
            result[name] = _convert(data.text or "", kind, f"{where}: {name!r}")
        return result


def _stacks(value: Any, where: str) -> list[list[dict[str, str]]]:
    try:
        stacks = loads_json(value)
    except (TypeError, ValueError):
        raise BadInput(f"{where}: 'stacks' is not a JSON list of stacks") from None
    if not isinstance(stacks, list) or not all(isinstance(s, list) and s for s in stacks):
        raise BadInput(f"{where}: 'stacks' must be a list of non-empty stacks")
    for stack in stacks:
        for box in stack:
            if not isinstance(box, dict) or not isinstance(box.get("id"), str):
                raise BadInput(f"{where}: every box of 'stacks' needs an 'id'")
    return stacks


def _box_order(value: Any, ids: list[str]) -> dict[str, int]:
    """Box id -> its position in the world file, from ``box_order`` when it lists exactly these boxes."""
    try:
        listed = loads_json(value) if isinstance(value, str) else None
    except ValueError:
        listed = None
    if isinstance(listed, list) and sorted(map(str, listed)) == sorted(ids):
        return {str(b): k for k, b in enumerate(listed)}
    return {b: k for k, b in enumerate(ids)}


def world_dict_from_graphml(text: str, source: str = "graphml") -> dict[str, Any]:
    """The world-file dictionary of a GraphML document (not yet checked: ``World.from_dict`` does that)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise BadInput(f"{source}: not valid XML ({exc})") from None
    if root.tag != f"{{{NS}}}graphml":
        raise BadInput(f"{source}: not a GraphML document (root element {root.tag!r})")
    graph = root.find(f"{{{NS}}}graph")
    if graph is None:
        raise BadInput(f"{source}: the GraphML document has no graph")
    keys = _Keys(root, source)
    meta = keys.values(graph, "graph", f"{source}: graph")
    if meta.get("format", FORMAT) != FORMAT:
        raise BadInput(f"{source}: format is {meta.get('format')!r}, expected {FORMAT!r}")
    if "robot" not in meta:
        raise BadInput(f"{source}: the graph has no 'robot' attribute (the place the robot is at)")
    places: list[dict[str, Any]] = []
    boxes: list[dict[str, Any]] = []
    for i, node in enumerate(graph.findall(f"{{{NS}}}node")):
        pid = node.get("id")
        where = f"{source}: node {pid!r}" if pid is not None else f"{source}: node {i}"
        if pid is None:
            raise BadInput(f"{where}: no id")
        values = keys.values(node, "node", where)
        for name in ("x", "y", "room"):
            if name not in values:
                raise BadInput(f"{where}: missing attribute {name!r}")
        place: dict[str, Any] = {"id": pid, "x": values["x"], "y": values["y"], "room": str(values["room"]),
                                 "kind": str(values.get("kind", "place"))}
        for name in ("building", "floor"):
            if name in values:
                place[name] = values[name]
        places.append(place)
        if values.get("stacks"):
            for stack in _stacks(values["stacks"], where):
                below = None
                for item in stack:
                    box = {"id": item["id"], "colour": str(item.get("colour", "unknown"))}
                    box.update({"at": pid} if below is None else {"on": below})
                    boxes.append(box)
                    below = item["id"]
    order = _box_order(meta.get("box_order"), [b["id"] for b in boxes])
    boxes.sort(key=lambda b: order.get(b["id"], len(order)))
    connections = []
    for i, edge in enumerate(graph.findall(f"{{{NS}}}edge")):
        a, b = edge.get("source"), edge.get("target")
        where = f"{source}: edge {i} ({a!r}-{b!r})"
        if a is None or b is None:
            raise BadInput(f"{where}: needs a source and a target")
        connection: dict[str, Any] = {"a": a, "b": b}
        values = keys.values(edge, "edge", where)
        if "length" in values:
            connection["length"] = values["length"]
        connections.append(connection)
    return {"format": FORMAT, "format_version": meta.get("format_version", FORMAT_VERSION),
            "name": str(meta.get("name", Path(source).stem)), "version": meta.get("version", 0),
            "robot": str(meta["robot"]), "places": places, "connections": connections, "boxes": boxes}


def world_from_graphml(text: str, source: str = "graphml") -> World:
    """The world of a GraphML document; ``BadInput`` with a one-line reason when it is not a valid world."""
    data = world_dict_from_graphml(text, source)
    if isinstance(data["version"], bool) or not isinstance(data["version"], int):
        raise BadInput(f"{source}: the graph's 'version' must be an integer")
    return World.from_dict(data, source)


def read_graphml(path: str | Path) -> World:
    """Read a world from a GraphML file (see ``world_from_graphml``)."""
    return world_from_graphml(read_text(path), str(path))
