"""Grounding: the same reachable actions as Fast Downward's translator; statics evaluated; scopes; mutex groups."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import taskography
from toy import DOMAIN, MAPPING, problem

from elvira_pddl.pddl.ground import ground
from elvira_pddl.pddl.project import prune_unreachable
from elvira_pddl.pddl.reader import parse_domain, parse_problem, read_domain, read_problem
from elvira_pddl.pddl.sas import encode
from elvira_pddl.pddl.scenegraph import mapping_from_dict, scene_graph
from elvira_pddl.pddl.writer import problem_text, restrict
from elvira_pddl.planner.downward import downward_binary


def _translator_operators(domain: Path, problem_path: Path, workdir: Path) -> set[str]:
    driver = Path(downward_binary()).parents[3] / "fast-downward.py"
    subprocess.run([sys.executable, str(driver), "--translate", str(domain), str(problem_path)], cwd=workdir,
                   check=True, capture_output=True, timeout=300)
    lines = (workdir / "output.sas").read_text().splitlines()
    return {lines[i + 1] for i, line in enumerate(lines) if line == "begin_operator"}


def _our_operators(domain_text: str, problem_text_: str) -> set[str]:
    domain = parse_domain(domain_text, "d")
    task = encode(ground(domain, parse_problem(problem_text_, domain, "p"))).task
    return {op.name for op in task.operators}


@pytest.mark.parametrize("shape", [(3, 3, [(0, 1, 2, 2), (2, 1, 0, 2)]), (4, 2, [(1, 1, 3, 1)])])
def test_toy_operators_as_fast_downward(tmp_path: Path, shape: tuple) -> None:
    text = problem(*shape).replace("(door sh_0)", "(door sh_0) (sealed sh_0)")
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(text)
    ours = _our_operators(DOMAIN, text)
    assert ours == _translator_operators(tmp_path / "d.pddl", tmp_path / "p.pddl", tmp_path)
    assert any(op.startswith("cross robot s1_0 s2_0") for op in ours)
    assert not any(op.startswith("cross robot s0_0 sh_0") for op in ours)  # sealed: a false static condition
    assert not any(op.split()[2] == op.split()[3] for op in ours if op.startswith("step"))  # (not (= ...))


def test_taskography_part_as_fast_downward(tmp_path: Path) -> None:
    """Two rooms of a real problem (written out with the writer) ground as Fast Downward grounds them."""
    domain_path, problem_path = taskography("tiny1", 3)
    domain = read_domain(domain_path)
    full = read_problem(problem_path, domain)
    graph = scene_graph(domain, full, mapping_from_dict(
        {"levels": ["location", "place", "room"], "parent": {"location": "locationinplace", "place": "placeinroom"},
         "adjacent": ["roomsconnected"], "anchors": ["atlocation"]}, domain, "m"))
    robot_room = graph.ancestor(graph.anchor["robot"], graph.top) if "robot" in graph.anchor else None
    assert robot_room is not None
    rooms = [robot_room, min(graph.neighbours.get(robot_room, ()) or graph.nodes[graph.top])]
    keep = {o for o in full.objects if o not in graph.level_of}
    for r in rooms:
        keep.update(graph.descendants(r))
    part = restrict(full, keep)
    target = next(n for n in graph.descendants(rooms[1]) if graph.level_of[n] == 0)
    part = type(part)(part.name, part.domain_name, part.objects, part.init, (("atlocation", ("robot", target)),),
                      (), part.source, part.declared)
    (tmp_path / "p.pddl").write_text(problem_text(part, domain))
    ours = {op.name for op in encode(ground(domain, read_problem(tmp_path / "p.pddl", domain))).task.operators}
    theirs = _translator_operators(domain_path, tmp_path / "p.pddl", tmp_path)
    assert ours == theirs
    assert any(op.startswith("gotoroom") for op in ours) and any(op.startswith("gotolocation") for op in ours)


def test_scope_and_image_collapse_rooms() -> None:
    domain = parse_domain(DOMAIN, "d")
    p = parse_problem(problem(3, 2, [(0, 1, 2, 1)]), domain, "p")
    graph = scene_graph(domain, p, mapping_from_dict(MAPPING, domain, "m"))
    image = graph.image(1)
    assert image["s1_1"] == "r1" and image["sh_0"] == "hub"
    g = ground(domain, p, image=image)
    names = {a.name for a in g.actions}
    assert "cross robot r0 r1 r0 r1" in names and "pick robot b0 r0" in names
    assert not any(a.schema == "step" for a in g.actions)  # (not (= ?from ?to)) fails once spots collapse
    assert g.goal_possible and g.goal_pos == [("boxat", ("b0", "r2"))]
    scoped = ground(domain, p, scope={"robot", "b0", "r0", "s0_0", "s0_1", "hub", "sh_0"})
    assert not scoped.goal_possible  # the goal's spot is out of scope


def test_mutex_groups_become_variables() -> None:
    domain = parse_domain(DOMAIN, "d")
    p = parse_problem(problem(2, 3, [(0, 1, 1, 1), (1, 2, 0, 2)]), domain, "p")
    enc = encode(ground(domain, p))
    sizes = sorted(len(v) for v in enc.task.variables)
    robot_var = {enc.fact_value[f][0] for f in enc.fact_value if f[0] == "at"}
    assert len(robot_var) == 1  # the robot's spot: one variable, one value per spot (and none)
    assert max(sizes) == 7 + 1
    holding = {enc.fact_value[f][0] for f in enc.fact_value if f[0] == "holding"}
    assert len(holding) == 2  # holding is asked false by no one but never exclusive: binary variables
    enc.task.check()


def test_projection_drops_impossible_picks() -> None:
    """Taskography's pick-from-receptacle grounds for every receptacle location; one item's own facts rule out
    all but those where the receptacle is."""
    domain_path, problem_path = taskography("tiny1", 0)
    domain = read_domain(domain_path)
    p = read_problem(problem_path, domain)
    item = p.goal_pos[0][1][0]
    keep = {o for o, t in p.objects.items() if t not in ("item", "receptacle")} | {item}
    keep |= {a for f in p.init if item in f[1] for a in f[1]} | {a for f in p.goal_pos for a in f[1]}
    g = ground(domain, p, scope=keep)
    pruned = prune_unreachable(g, keep)
    where = {f[1][0]: f[1][1] for f in p.init if f[0] == "receptacleatlocation"}
    start = {f[1] for f in p.init if f[0] in ("itematlocation", "inreceptacle") and f[1][0] == item}
    picks = [a for a in pruned.actions if a.schema.startswith("pickupitemin")]
    # from where the item starts, or from a receptacle where the robot stands
    assert picks and all(where[a.args[2]] == a.args[3] or {(item, a.args[2]), (item, a.args[3])} <= start
                         for a in picks)
    assert len(picks) < len([a for a in g.actions if a.schema.startswith("pickupitemin")])
    assert len(pruned.actions) < len(g.actions)
