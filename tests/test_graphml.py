"""GraphML round trips: world -> GraphML -> world is the same world, for arbitrary worlds (hypothesis) and for
the bundled ones; GraphML from another tool imports; bad GraphML is one line and exit 3."""

from __future__ import annotations

import json
from pathlib import Path

import networkx as nx
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from elvira_pddl.cli import main
from elvira_pddl.errors import BadInput
from elvira_pddl.graphml import graphml_text, read_graphml, world_from_graphml, write_graphml
from elvira_pddl.world import Place, World, load_world, save_world

ROOT = Path(__file__).resolve().parents[1]
#: any text a world may hold (no control characters: the loader refuses them) that XML must escape or encode:
#: blanks, quotes, <, &, non-ASCII
TEXT = st.text(st.characters(blacklist_categories=("Cs", "Cc"), blacklist_characters="\ufffe\uffff",
                             min_codepoint=32), min_size=1, max_size=8)
NUMBER = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6)


@st.composite
def worlds(draw) -> World:
    ids = draw(st.lists(TEXT.filter(lambda s: s.strip()), min_size=1, max_size=8, unique=True))
    rooms = draw(st.lists(TEXT.filter(lambda s: s.strip()), min_size=1, max_size=3))
    places = [{"id": pid, "x": draw(NUMBER), "y": draw(NUMBER), "room": draw(st.sampled_from(rooms)),
               "kind": draw(st.sampled_from(["room-centre", "door", "place"]))} for pid in ids]
    pairs = [(a, b) for i, a in enumerate(ids) for b in ids[i + 1:]]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=12)) if pairs else []
    if pairs and not any(ids[0] in p for p in chosen):
        chosen.append(next(p for p in pairs if ids[0] in p))  # the robot's place has a connection
    connections = []
    for a, b in chosen:
        a, b = draw(st.sampled_from([(a, b), (b, a)]))
        entry = {"a": a, "b": b}
        if draw(st.booleans()):
            entry["length"] = draw(st.floats(min_value=0, max_value=1e4, allow_nan=False))
        connections.append(entry)
    box_ids = draw(st.lists(TEXT.filter(lambda s: s.strip()), max_size=5, unique=True))
    assume(not set(box_ids) & set(ids))
    boxes, tops = [], []
    for bid in box_ids:
        entry = {"id": bid, "colour": draw(TEXT)}
        if tops and draw(st.booleans()):
            under = draw(st.sampled_from(tops))
            tops.remove(under)
            entry["on"] = under
        else:
            entry["at"] = draw(st.sampled_from(ids))
        tops.append(bid)
        boxes.append(entry)
    data = {"format": "elvira-world", "name": draw(TEXT), "version": draw(st.integers(0, 10**6)), "robot": ids[0],
            "places": places, "connections": connections, "boxes": draw(st.permutations(boxes))}
    try:
        return World.from_dict(data, "drawn")
    except BadInput:  # e.g. two ids that become the same PDDL name
        assume(False)
        raise


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(worlds())
def test_any_world_round_trips_through_graphml(world: World) -> None:
    again = world_from_graphml(graphml_text(world), "drawn.graphml")
    assert again == world
    assert again.to_dict() == world.to_dict()
    assert [(c.a, c.b) for c in again.connections] == [(c.a, c.b) for c in world.connections]


@settings(max_examples=40, deadline=None)
@given(worlds())
def test_networkx_reads_what_we_write(world: World) -> None:
    g = nx.parse_graphml(graphml_text(world))
    assert set(g.nodes) == set(world.places)
    assert g.number_of_edges() == len(world.connections)
    assert g.graph["robot"] == world.robot and g.graph["version"] == world.version
    stacked = {b["id"] for n in g.nodes for s in json.loads(g.nodes[n].get("stacks", "[]")) for b in s}
    assert stacked == set(world.boxes)


@pytest.mark.parametrize("name", ["tiny", "elvira-start", "elvira-end"])
def test_bundled_worlds_round_trip_through_the_command_line(name: str, tmp_path: Path) -> None:
    runner = CliRunner()
    source = ROOT / "problems" / f"{name}.json"
    graphml = tmp_path / "w.graphml"
    assert runner.invoke(main, ["world", "graphml", str(source), "--out", str(graphml)]).exit_code == 0
    back = tmp_path / "back.json"
    result = runner.invoke(main, ["world", "import-graphml", str(graphml), "--out", str(back)])
    assert result.exit_code == 0, result.stderr
    assert load_world(back) == load_world(source)
    saved = tmp_path / "saved.json"
    save_world(load_world(source), saved)
    assert back.read_text() == saved.read_text()  # the same file, byte for byte


def test_characters_xml_cannot_hold_are_a_clear_error(tmp_path: Path) -> None:
    data = {"places": [{"id": "a\x01b", "x": 0, "y": 0, "room": "r"}], "connections": [], "robot": "a\x01b"}
    with pytest.raises(BadInput, match="control characters"):  # a world file cannot hold them
        World.from_dict(data)
    world = World("w", {"a\x01b": Place("a\x01b", 0.0, 0.0, "r")}, [], {}, "a\x01b")  # a world built in code
    with pytest.raises(BadInput, match="U\\+0001"):
        write_graphml(world, tmp_path / "w.graphml")
    assert not (tmp_path / "w.graphml").exists()


def test_graphml_from_another_tool_imports(tmp_path: Path) -> None:
    g = nx.Graph(robot="a")
    g.add_node("a", x=0.0, y=0.0, room="hall")
    g.add_node("b", x=3.0, y=4.0, room="hall", kind="door")
    g.add_node("c", x=3.0, y=6.0, room="lab", stacks=json.dumps([[{"id": "box 1", "colour": "red"}]]))
    g.add_edge("a", "b")
    g.add_edge("b", "c", length=2.5)
    path = tmp_path / "other.graphml"
    nx.write_graphml(g, path)
    world = read_graphml(path)
    assert world.places["a"].kind == "place" and world.places["b"].kind == "door"
    assert {(c.a, c.b): c.length for c in world.connections} == {("a", "b"): 5.0, ("b", "c"): 2.5}
    assert world.boxes["box 1"].at == "c" and world.name == "other"


@pytest.mark.parametrize(("text", "message"), [
    ("not xml", "not valid XML"),
    ("<a/>", "not a GraphML document"),
    ('<graphml xmlns="http://graphml.graphdrawing.org/xmlns"><graph/></graphml>', "no 'robot' attribute"),
    (('<graphml xmlns="http://graphml.graphdrawing.org/xmlns"><key id="r" for="graph" attr.name="robot" '
      'attr.type="string"/><graph><data key="r">a</data><node id="a"/></graph></graphml>'), "missing attribute 'x'"),
    (('<graphml xmlns="http://graphml.graphdrawing.org/xmlns"><key id="x" for="node" attr.name="x" '
      'attr.type="double"/><key id="r" for="graph" attr.name="robot" attr.type="string"/><graph>'
      '<data key="r">a</data><node id="a"><data key="x">left</data></node></graph></graphml>'),
     "not a GraphML double"),
])
def test_bad_graphml_is_one_line_and_exit_3(text: str, message: str, tmp_path: Path) -> None:
    path = tmp_path / "bad.graphml"
    path.write_text(text)
    result = CliRunner().invoke(main, ["world", "import-graphml", str(path), "--out", str(tmp_path / "w.json")])
    assert result.exit_code == 3, result.stderr
    assert len(result.stderr.splitlines()) == 1 and message in result.stderr
    assert not (tmp_path / "w.json").exists()
