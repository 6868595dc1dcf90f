"""The command line: exit codes, one-line errors, world commands and the plan's text form."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import networkx as nx
import pytest
from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.generator import generate_world
from elvira_pddl.tasks import load_tasks
from elvira_pddl.world import World, load_world, save_world

if str(Path(__file__).parent) not in sys.path:  # pytest --import-mode=importlib leaves tests/ off sys.path
    sys.path.insert(0, str(Path(__file__).parent))
import independent as ind

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "problems" / "tiny.json"
TINY_TASKS = ROOT / "problems" / "tiny-tasks.json"
ARITY = {"move": 2, "pick-up": 2, "put-down": 2, "stack": 3, "unstack": 3}
ACTION_LINE = re.compile(r"^\((move|pick-up|put-down|stack|unstack)((?: [^\s()]+)+)\)$")


def cli(*args: object):
    result = CliRunner().invoke(main, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result


def one_line_error(result, code: int, prefix: str = "elvira-pddl: error:") -> str:
    """The documented error form: exit ``code``, nothing on stdout, exactly one stderr line, no traceback."""
    assert result.exit_code == code, (result.exit_code, result.stdout, result.stderr)
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(prefix), lines[0]
    return lines[0]


@pytest.fixture
def tiny_copy(tmp_path) -> dict:
    return json.loads(TINY.read_text())


# --------------------------------------------------------------------------- bad input files: exit 3
def test_malformed_world_json(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "elvira-world", "places": [')
    line = one_line_error(cli("plan", bad, "--goal", "(robot-at r0-c)"), 3)
    assert "bad.json" in line and "JSON" in line
    assert cli("plan", bad, "--goal", "(robot-at r0-c)").stdout == ""
    one_line_error(cli("world", "show", bad), 3)
    one_line_error(cli("export", bad, "--out", tmp_path / "x"), 3)


def test_world_with_unknown_place_in_an_edge(tmp_path, tiny_copy):
    tiny_copy["connections"].append({"a": "r0-c", "b": "nowhere", "length": 1.0})
    path = tmp_path / "w.json"
    path.write_text(json.dumps(tiny_copy))
    line = one_line_error(cli("plan", path, "--goal", "(robot-at r0-c)"), 3)
    assert "nowhere" in line and "connections[" in line


@pytest.mark.parametrize("change,needle", [
    (lambda d: d["boxes"].append({"id": "b1", "at": "r0-c"}), "duplicate"),
    (lambda d: d["boxes"].append({"id": "bz", "on": "bz"}), "itself"),
    (lambda d: d.update(robot="mars"), "mars"),
    (lambda d: d["places"].append(dict(d["places"][0], id="R0-C")), "PDDL name"),
    (lambda d: d.update(format="something-else"), "format"),
], ids=["duplicate-box", "box-on-itself", "unknown-robot-place", "pddl-name-clash", "wrong-format"])
def test_inconsistent_worlds(tmp_path, tiny_copy, change, needle):
    change(tiny_copy)
    path = tmp_path / "w.json"
    path.write_text(json.dumps(tiny_copy))
    assert needle in one_line_error(cli("plan", path, "--goal", "(robot-at r0-c)"), 3)


def test_missing_world_file_and_bad_task_and_hierarchy_files(tmp_path):
    one_line_error(cli("plan", tmp_path / "none.json", "--goal", "(robot-at r0-c)"), 3)
    tasks = tmp_path / "tasks.json"
    tasks.write_text(json.dumps({"format": "elvira-tasks", "tasks": [{"name": "t", "goal": ["(robot-at mars)"]}]}))
    assert "mars" in one_line_error(cli("plan", TINY, "--tasks", tasks, "--task", "t"), 3)
    tasks.write_text("[1, 2")
    one_line_error(cli("plan", TINY, "--tasks", tasks, "--task", "t"), 3)
    hierarchy = tmp_path / "h.json"
    hierarchy.write_text(json.dumps({"format": "elvira-hierarchy", "levels": [{"r0-c": "r0"}]}))
    assert "no parent" in one_line_error(cli("plan", TINY, "--goal", "(robot-at r1-c)", "--hierarchy", hierarchy), 3)
    one_line_error(cli("plan", TINY, "--goal", "(robot-at r1-c)", "--hierarchy", tmp_path / "missing.json"), 3)


# --------------------------------------------------------------------------- usage errors: exit 2
@pytest.mark.parametrize("args,needle", [
    (["--goal", "(robot-at nowhere)"], "nowhere"),
    (["--goal", "(box-at b9 r0-c)"], "b9"),
    (["--goal", "(on b1)"], "on"),
    (["--goal", "on b1 b2"], "on b1 b2"),
    (["--goal", "(fly b1)"], "fly"),
    (["--goal", "(robot-at b1)"], "b1"),
    (["--goal", "(on b1 b1)"], "b1"),
    (["--task", "t1-stack-b2-on-b1"], "--tasks"),
    (["--tasks", str(TINY_TASKS), "--task", "no-such-task"], "no-such-task"),
    (["--tasks", str(TINY_TASKS)], "--task"),
    (["--goal", "(robot-at r1-c)", "--tasks", str(TINY_TASKS), "--task", "t2-goto-r1-p2"], "not both"),
    ([], "no goal"),
    (["--goal", "(robot-at r1-c)", "--search", "no-such-search"], "no-such-search"),
    (["--goal", "(robot-at r1-c)", "--engine", "up", "--search", "astar(blind())"], "up"),
], ids=["unknown-place", "unknown-box", "arity", "no-parentheses", "unknown-predicate", "box-as-place",
        "on-itself", "task-without-tasks", "unknown-task", "ambiguous-task", "goal-and-task", "no-goal",
        "unknown-search", "custom-search-on-up"])
def test_usage_errors(args, needle):
    line = one_line_error(cli("plan", TINY, *args), 2)
    assert needle in line


def test_usage_errors_of_export(tmp_path):
    one_line_error(cli("export", TINY, "--goal", "(on b1)", "--out", tmp_path / "x"), 2)
    one_line_error(cli("export", TINY, "--task", "t1", "--out", tmp_path / "x"), 2)
    one_line_error(cli("export", TINY, "--level", "9", "--out", tmp_path / "x"), 2)
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("args", [
    ("plan", TINY, "--goal", "(robot-at r1-c)", "--method", "nope"),
    ("plan", TINY, "--goal", "(robot-at r1-c)", "--no-such-option"),
    ("export", TINY, "--level", "-1", "--out", "x"),
    ("export", TINY),
    ("world", "generate", "--rooms", "3"),
    ("no-such-command",),
])
def test_click_usage_errors_are_one_line(args):
    one_line_error(cli(*args), 2)


# --------------------------------------------------------------------------- planner outcomes: exit 1 and 4
def test_unsolvable_goal_exit_1(tmp_path, tiny_copy):
    tiny_copy["places"].append({"id": "island", "x": 50, "y": 50, "room": "sea", "kind": "room-centre"})
    path = tmp_path / "w.json"
    path.write_text(json.dumps(tiny_copy))
    for options in ([], ["--method", "flat"]):
        result = cli("plan", path, "--goal", "(robot-at island)", *options)
        # the outcome line is 'elvira-pddl: unsolvable: ...', not 'elvira-pddl: error: ...'
        one_line_error(result, 1, prefix="elvira-pddl:")
        assert result.stdout == ""
        result = cli("plan", path, "--goal", "(robot-at island)", "--json", *options)
        assert result.exit_code == 1
        out = json.loads(result.stdout)
        assert out["status"] == "unsolvable" and out["plan"] == [] and out["cost"] is None


@pytest.fixture(scope="module")
def hard_world(tmp_path_factory) -> Path:
    """Twenty rooms, forty boxes: with --no-prune the flat problem takes the in-process engine about 15 s (ten
    rooms and twenty boxes took 0.12 s, too close to a 0.05 s limit once the command's caches are warm)."""
    path = tmp_path_factory.mktemp("hard") / "hard.json"
    save_world(generate_world(20, 7, None, 40), path)
    return path


def test_tiny_timeout_exit_4(hard_world):
    """Timing-dependent by nature, with a wide margin: the plan takes ~300x the 0.05 s limit on this machine."""
    args = ["plan", hard_world, "--goal", "(on b1 b20)", "--method", "flat", "--no-prune", "--timeout", "0.05"]
    result = cli(*args)
    one_line_error(result, 4, prefix="elvira-pddl:")
    assert "time" in result.stderr
    result = cli(*args, "--json")
    assert result.exit_code == 4
    assert json.loads(result.stdout)["status"] == "timeout"


def test_timeout_is_respected(tmp_path):
    """The real command (the limit counts from its process start), on a task far too big for the limit."""
    path = tmp_path / "big.json"
    save_world(generate_world(20, 7, None, 36), path)
    limit = 1.5
    start = time.monotonic()
    run = subprocess.run([str(Path(sys.executable).with_name("elvira-pddl")), "plan", str(path), "--goal",
                          "(on b1 b36)", "--method", "flat", "--no-prune", "--timeout", str(limit), "--json"],
                         capture_output=True, text=True, timeout=120, check=False)
    elapsed = time.monotonic() - start
    assert run.returncode == 4, run.stderr
    assert elapsed < limit + 1.5, elapsed  # the promised half second, and slack for a busy machine
    out = json.loads(run.stdout)
    # the limit, Fast Downward's kill margin (0.25 s) and generous slack
    assert out["planning_time_s"] < limit + 0.25 + 0.45, out["planning_time_s"]
    # the CPU time of the stopped work counts (ours, and the planner process's if it started)
    assert 0 < out["cpu_time_s"] <= out["planning_time_s"] + 0.05


# --------------------------------------------------------------------------- world commands
def test_world_generate_show_graphml(tmp_path):
    path = tmp_path / "gen.json"
    result = cli("world", "generate", "--rooms", "5", "--seed", "3", "--boxes", "4", "--places", "20", "--out", path)
    assert result.exit_code == 0, result.stderr
    data = json.loads(path.read_text())
    assert data["format"] == "elvira-world"
    assert f"{len(data['places'])} places" in result.stdout
    again = tmp_path / "again.json"
    cli("world", "generate", "--rooms", "5", "--seed", "3", "--boxes", "4", "--places", "20", "--out", again)
    assert again.read_text() == path.read_text()  # seeded: the same world
    other = tmp_path / "other.json"
    cli("world", "generate", "--rooms", "5", "--seed", "4", "--boxes", "4", "--places", "20", "--out", other)
    assert other.read_text() != path.read_text()

    shown = cli("world", "show", path, "--json")
    assert shown.exit_code == 0
    summary = json.loads(shown.stdout)
    rooms = {p["room"] for p in data["places"]}
    assert summary["places"] == len(data["places"]) and summary["rooms"] == len(rooms) == 5
    assert summary["connections"] == len(data["connections"]) and summary["boxes"] == len(data["boxes"]) == 4
    assert summary["robot"] == data["robot"] and summary["connected"] is True
    assert summary["total_length_m"] == pytest.approx(sum(c["length"] for c in data["connections"]), abs=0.01)
    assert sorted(b for s in summary["stacks"] for b in s) == sorted(b["id"] for b in data["boxes"])
    assert sum(summary["kinds"].values()) == len(data["places"])
    text = cli("world", "show", path)
    assert text.exit_code == 0 and "places" in text.stdout
    kinds = ", ".join(f"{kind} {count}" for kind, count in summary["kinds"].items())
    assert f"kinds: {kinds}" in text.stdout  # words, not a Python dict
    one = cli("world", "generate", "--rooms", "1", "--seed", "3", "--boxes", "1", "--out", tmp_path / "one.json")
    assert one.exit_code == 0 and " 1 room, " in one.stdout and one.stdout.rstrip().endswith(" 1 box")

    graphml = tmp_path / "g.graphml"
    result = cli("world", "graphml", path, "--out", graphml)
    assert result.exit_code == 0
    g = nx.read_graphml(graphml)
    assert set(g.nodes) == {p["id"] for p in data["places"]}
    assert g.number_of_edges() == len(data["connections"])
    for c in data["connections"]:
        assert g.edges[c["a"], c["b"]]["length"] == pytest.approx(c["length"])
    assert g.graph["robot"] == data["robot"]
    for p in data["places"]:
        assert g.nodes[p["id"]]["room"] == p["room"] and g.nodes[p["id"]]["kind"] == p["kind"]


def test_graphml_lists_every_box(tmp_path):
    path = tmp_path / "gen.json"
    cli("world", "generate", "--rooms", "5", "--seed", "3", "--boxes", "4", "--places", "20", "--out", path)
    graphml = tmp_path / "g.graphml"
    cli("world", "graphml", path, "--out", graphml)
    g = nx.read_graphml(graphml)  # another tool reads it: every box is in the stacks of its place
    stacks = {n: json.loads(g.nodes[n]["stacks"]) for n in g.nodes if "stacks" in g.nodes[n]}
    listed = {box["id"] for here in stacks.values() for stack in here for box in stack}
    assert listed == {"b1", "b2", "b3", "b4"}
    assert all(g.nodes[n]["boxes"] == sum(len(s) for s in here) for n, here in stacks.items())


def test_world_generate_errors(tmp_path):
    one_line_error(cli("world", "generate", "--rooms", "2", "--seed", "1", "--boxes", "500", "--out",
                       tmp_path / "w.json"), 2)
    assert not (tmp_path / "w.json").exists()


# --------------------------------------------------------------------------- the plan's text form
def test_plan_text_output_one_action_a_line(tmp_path):
    for options in ([], ["--method", "flat"], ["--hierarchy", "groups", "--refinement", "whole"]):
        text = cli("plan", TINY, "--goal", "(box-at b2 r2-p2)", *options)
        assert text.exit_code == 0, text.stderr
        lines = text.stdout.splitlines()
        assert lines, "no plan printed"
        for line in lines:
            m = ACTION_LINE.match(line)
            assert m, line
            assert len(m.group(2).split()) == ARITY[m.group(1)], line
        info = text.stderr.splitlines()
        assert len(info) == 1 and info[0].startswith("; cost ") and f"{len(lines)} actions" in info[0]
        out = json.loads(cli("plan", TINY, "--goal", "(box-at b2 r2-p2)", "--json", *options).stdout)
        assert lines == ["(" + " ".join(step) + ")" for step in out["plan"]]
        ind.check_world_plan(load_world(TINY), [("box-at", "b2", "r2-p2")], [line[1:-1].split() for line in lines],
                             cost=out["cost"])


def test_plan_from_a_task_file():
    result = cli("plan", TINY, "--tasks", TINY_TASKS, "--task", "t2-goto-r1-p2")
    assert result.exit_code == 0
    assert result.stdout.splitlines()[-1].endswith(" r1-p2)")
    world = load_world(TINY)
    task = next(t for t in load_tasks(TINY_TASKS, world) if t.name == "t2-goto-r1-p2")
    ind.check_world_plan(world, task.goal, [line[1:-1].split() for line in result.stdout.splitlines()])


def test_plan_text_is_readable_with_ids_that_are_not_pddl_names(tmp_path):
    data = {"format": "elvira-world", "name": "odd", "robot": "Hall A",
            "places": [{"id": "Hall A", "x": 0, "y": 0, "room": "h", "kind": "room-centre"},
                       {"id": "at", "x": 0, "y": 2, "room": "h", "kind": "place"}],
            "connections": [{"a": "Hall A", "b": "at"}], "boxes": []}
    path = tmp_path / "odd.json"
    path.write_text(json.dumps(data))
    result = cli("plan", path, "--goal", "(robot-at at)")
    assert result.exit_code == 0
    for line in result.stdout.splitlines():
        m = ACTION_LINE.match(line)
        assert m and len(m.group(2).split()) == ARITY[m.group(1)], line
    out = json.loads(cli("plan", path, "--goal", "(robot-at at)", "--json").stdout)
    assert out["status"] == "solved" and len(out["plan"]) == len(result.stdout.splitlines())
    ind.check_world_plan(World.from_dict(data), [("robot-at", "at")], out["plan"], cost=out["cost"])
