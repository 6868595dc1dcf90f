"""``elvira-pddl export``: what the files say, that other parsers accept them, and how names map back."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.generator import generate_world
from elvira_pddl.world import World, save_world

if str(Path(__file__).parent) not in sys.path:  # pytest --import-mode=importlib leaves tests/ off sys.path
    sys.path.insert(0, str(Path(__file__).parent))
import independent as ind
from worlds import ODD

DISTANCE = re.compile(r"\(= \(distance (\S+) (\S+)\) (\d+)\)")
CONNECTED = re.compile(r"\(connected (\S+) (\S+)\)")


def cli(*args: object):
    result = CliRunner().invoke(main, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result


def export(world_file: Path, out: Path, *options: str) -> tuple[str, str, dict]:
    result = cli("export", world_file, *options, "--out", out)
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""
    return ind.read_export(out)


def one_line_error(result, code: int) -> str:
    assert result.exit_code == code, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("elvira-pddl: error:") and "Traceback" not in result.stderr
    return lines[0]


@pytest.fixture(scope="module")
def gen(tmp_path_factory) -> tuple[Path, dict]:
    path = tmp_path_factory.mktemp("exp") / "w.json"
    save_world(generate_world(6, 103, 26, 4), path)
    return path, json.loads(path.read_text())




@pytest.fixture
def odd(tmp_path) -> Path:
    path = tmp_path / "odd.json"
    path.write_text(json.dumps(ODD))
    return path


# --------------------------------------------------------------------------- names
def test_valid_world_ids_are_unchanged(gen, tmp_path):
    path, data = gen
    _, problem, names = export(path, tmp_path / "x", "--goal", "(on b4 b1)", "--no-costs")
    ids = [p["id"] for p in data["places"]] + [b["id"] for b in data["boxes"]]
    assert names == {i: i for i in ids}
    objects = re.search(r"\(:objects(.*?)\)\n", problem, re.DOTALL).group(1).split()
    assert set(objects) - {"-", "location", "box"} == set(ids)
    assert "(:goal (and (on b4 b1)))" in problem


def test_odd_ids_are_sanitised_and_plans_map_back(odd, tmp_path):
    # a goal may name objects by world id or by PDDL name; an id with blanks only by its PDDL name
    goal = ["--goal", "(box-at box_1 at)", "--goal", "(robot-at lab_1__centre)"]
    domain, problem, names = export(odd, tmp_path / "x", *goal, "--no-costs")
    assert names == {"hall_a": "Hall A", "hall_door": "Hall/Door", "lab_1__door": "Lab(1) door",
                     "lab_1__centre": "Lab(1) centre", "n12": "12", "at_": "at", "box_1": "Box 1", "box_2": "Box#2",
                     "b3": "b3"}
    for name in names:
        assert re.fullmatch(r"[a-z][a-z0-9_-]*", name)
    assert "(:goal (and (box-at box_1 at_) (robot-at lab_1__centre)))" in problem
    result = cli("plan", odd, *goal, "--json")
    assert result.exit_code == 0, result.stderr
    out = json.loads(result.stdout)
    ids = {p["id"] for p in ODD["places"]} | {b["id"] for b in ODD["boxes"]}
    assert all(x in ids for step in out["plan"] for x in step[1:])  # the plan is in world ids
    assert any(x == "Lab(1) centre" for step in out["plan"] for x in step[1:])
    steps = ind.plan_to_names(out["plan"], names)
    ind.validate_pyperplan(domain, problem, steps)
    ind.validate_tarski(domain, problem, steps)
    ind.simulate_world_plan(ODD, out["plan"], [("box-at", "Box 1", "at"), ("robot-at", "Lab(1) centre")])
    assert out["cost"] == pytest.approx(ind.world_plan_length(ODD, out["plan"]), abs=1e-3)


def test_abstract_level_names_map_to_hierarchy_ids(odd, tmp_path):
    domain, problem, names = export(odd, tmp_path / "x", "--level", "1", "--goal", "(box-at b3 12)")
    assert names == {"main_hall": "Main Hall", "lab__1": "Lab #1", "box_1": "Box 1", "box_2": "Box#2", "b3": "b3"}
    assert "(box-at box_1 lab__1)" in problem and "(box-at box_2 lab__1)" in problem and "(box-at b3 main_hall)" in problem
    assert "(robot-at main_hall)" in problem
    assert "(:goal (and (box-at b3 lab__1)))" in problem
    from unified_planning.io import PDDLReader

    up = PDDLReader().parse_problem_string(domain, problem)
    assert {o.name for o in up.all_objects} == set(names)


# --------------------------------------------------------------------------- goals
def test_export_without_goal_has_an_empty_goal_that_parsers_accept(gen, tmp_path):
    path, _ = gen
    for options in ([], ["--no-costs"]):
        domain, problem, _ = export(path, tmp_path / f"x{len(options)}", *options)
        assert "(:goal (and ))" in problem
        from unified_planning.io import PDDLReader

        up = PDDLReader().parse_problem_string(domain, problem)
        assert all(g.is_true() or (g.is_and() and not g.args) for g in up.goals)
        if options:
            ind.validate_pyperplan(domain, problem, [])  # the empty plan solves the empty goal
            ind.validate_tarski(domain, problem, [])
            assert ind.solve_pyperplan(domain, problem) == []


def test_export_of_a_task_from_a_task_file(gen, tmp_path):
    path, _ = gen
    tasks = tmp_path / "tasks.json"
    tasks.write_text(json.dumps({"format": "elvira-tasks", "tasks": [
        {"name": "a", "goal": ["(on b4 b1)", "(robot-at r0-c)"]}, {"name": "b", "goal": ["(clear b1)"]}]}))
    _, problem, _ = export(path, tmp_path / "x", "--tasks", str(tasks), "--task", "a", "--no-costs")
    assert "(:goal (and (on b4 b1) (robot-at r0-c)))" in problem


# --------------------------------------------------------------------------- levels, pruning, costs
def test_level_out_of_range_is_a_usage_error(gen, tmp_path):
    path, _ = gen
    for hierarchy, depth in (("rooms", 3), ("flat", 2), ("groups", 4)):
        ok = cli("export", path, "--hierarchy", hierarchy, "--level", depth - 1, "--out", tmp_path / "ok")
        assert ok.exit_code == 0, ok.stderr
        assert "(:objects\n  universe - location" in (tmp_path / "ok" / "problem.pddl").read_text()
        line = one_line_error(cli("export", path, "--hierarchy", hierarchy, "--level", depth, "--out",
                                  tmp_path / "bad"), 2)
        assert "--level" in line
        assert not (tmp_path / "bad").exists()


def test_each_level_has_the_level_nodes(gen, tmp_path):
    from elvira_pddl.hierarchy.builders import rooms_hierarchy
    from elvira_pddl.world import load_world

    path, _ = gen
    h = rooms_hierarchy(load_world(path))
    for k in range(h.depth):
        _, _, names = export(path, tmp_path / f"l{k}", "--level", str(k), "--no-costs")
        locations = {n for n, i in names.items() if i in h.levels[k].graph}
        assert {names[n] for n in locations} == set(h.levels[k].graph.nodes)
        assert len(locations) + 4 == len(names)


def test_prune_keeps_whole_stacks(gen, tmp_path):
    path, _ = gen
    _, problem, names = export(path, tmp_path / "x", "--goal", "(clear b2)", "--prune", "--no-costs")
    assert set(names) - {p for p in names if p.startswith("r")} == {"b1", "b2", "b3"}
    assert "(on b2 b1)" in problem and "(on b3 b2)" in problem and "b4" not in problem
    _, problem, names = export(path, tmp_path / "y", "--goal", "(robot-at r3-c)", "--prune", "--no-costs")
    assert not any(n.startswith("b") for n in names) and " - box" not in problem


def test_costs_variant_has_action_costs_and_distances_only_for_edges(gen, tmp_path):
    path, data = gen
    domain, problem, _ = export(path, tmp_path / "c", "--goal", "(on b4 b1)")
    assert ":action-costs" in domain and "(total-cost)" in domain
    assert "(increase (total-cost) (distance ?from ?to))" in domain
    assert "(:metric minimize (total-cost))" in problem and "(= (total-cost) 0)" in problem
    found = {(a, b): int(c) for a, b, c in DISTANCE.findall(problem)}
    connected = set(CONNECTED.findall(problem))
    edges = {}
    for c in data["connections"]:
        edges[(c["a"], c["b"])] = edges[(c["b"], c["a"])] = round(c["length"] * 100)
    assert set(found) == connected == set(edges)
    assert len(found) == 2 * len(data["connections"])
    assert found == edges
    from unified_planning.io import PDDLReader

    up = PDDLReader().parse_problem_string(domain, problem)
    assert up.quality_metrics
    # the same world without costs: plain STRIPS, no distances, no metric
    domain, problem, _ = export(path, tmp_path / "n", "--goal", "(on b4 b1)", "--no-costs")
    assert ":action-costs" not in domain and "distance" not in domain and "total-cost" not in domain
    assert "distance" not in problem and ":metric" not in problem
    assert set(CONNECTED.findall(problem)) == set(edges)
    assert "(:requirements :strips :typing)" in domain


def test_abstract_distances_are_for_abstract_edges_only(gen, tmp_path):
    from elvira_pddl.hierarchy.builders import rooms_hierarchy
    from elvira_pddl.world import load_world

    path, _ = gen
    lv = rooms_hierarchy(load_world(path)).levels[1]
    _, problem, _ = export(path, tmp_path / "x", "--level", "1")
    found = {(a, b): int(c) for a, b, c in DISTANCE.findall(problem)}
    expected = {}
    for a, b, d in lv.graph.edges.data():
        expected[(a, b)] = expected[(b, a)] = round(d["length"] * 100)
    assert found == expected
    assert len(found) < len(lv.graph) * (len(lv.graph) - 1)  # not the complete graph


def test_names_json_covers_every_object_with_a_group_named_like_a_box(tmp_path):
    tiny = json.loads((Path(__file__).resolve().parents[1] / "problems" / "tiny.json").read_text())
    world = tmp_path / "tiny.json"
    world.write_text(json.dumps(tiny))
    rooms = {p["id"]: p["room"] for p in tiny["places"]}
    hierarchy = tmp_path / "h.json"
    hierarchy.write_text(json.dumps({"format": "elvira-hierarchy", "name": "clash",
                                     "levels": [rooms, {"r0": "b1", "r1": "b1", "r2": "h"}]}))
    _, problem, names = export(world, tmp_path / "x", "--hierarchy", str(hierarchy), "--level", "2")
    objects = re.search(r"\(:objects(.*?)\n \)", problem, re.DOTALL).group(1).split()
    for name in set(objects) - {"-", "location", "box"}:
        assert name in names, name
    result = cli("plan", world, "--goal", "(box-at b1 r2-p2)", "--hierarchy", str(hierarchy))
    assert result.exit_code == 0, result.stderr
    planned = cli("plan", world, "--goal", "(box-at b1 r2-p2)", "--hierarchy", str(hierarchy), "--json")
    assert planned.exit_code == 0, planned.stderr
    out = json.loads(planned.stdout)
    assert [line[1:-1].split() for line in result.stdout.splitlines()] == out["plan"]
    ind.check_world_plan(World.from_dict(tiny), [("box-at", "b1", "r2-p2")], out["plan"], cost=out["cost"])
