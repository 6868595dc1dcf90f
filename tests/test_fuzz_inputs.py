"""Property-based fuzzing of the loaders and the CLI (hypothesis).

A valid file with one value replaced anywhere by arbitrary JSON, or arbitrary bytes, must give either a loaded
object or ``BadInput`` (loaders), and an exit code of the documented set with exactly one line on stderr and no
traceback (CLI): never another exception.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from elvira_pddl.cli import main
from elvira_pddl.errors import BadInput
from elvira_pddl.hierarchy.builders import load_hierarchy
from elvira_pddl.history import read_history
from elvira_pddl.tasks import load_tasks
from elvira_pddl.world import World, load_world

ROOT = Path(__file__).resolve().parents[1]
TINY = json.loads((ROOT / "problems" / "tiny.json").read_text())
TINY_WORLD = load_world(ROOT / "problems" / "tiny.json")
TASKS = {"format": "elvira-tasks", "tasks": [{"name": "t1", "goal": ["(on b1 b3)"], "frequency": 1.0}]}
HIERARCHY = {"format": "elvira-hierarchy", "levels": [{p: TINY_WORLD.places[p].room for p in TINY_WORLD.places}]}
HISTORY_LINE = (ROOT / "problems" / "elvira-start-history.jsonl").read_text().splitlines()[0]
EXIT_CODES = {0, 1, 2, 3, 4, 5}

scalars = st.one_of(st.integers(-10**20, 10**20), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=12), st.booleans(), st.none())
json_values = st.one_of(scalars, st.lists(scalars, max_size=4), st.dictionaries(st.text(max_size=8), scalars, max_size=4))


def _paths(value: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path to a value inside nested lists and dicts."""
    found = [prefix]
    if isinstance(value, dict):
        for k, v in value.items():
            found += _paths(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            found += _paths(v, (*prefix, i))
    return found


def _replace(value: Any, path: tuple, new: Any) -> Any:
    if not path:
        return new
    copy = json.loads(json.dumps(value))
    target = copy
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = new
    return copy


@st.composite
def mutated(draw: st.DrawFn, valid: Any) -> Any:
    """``valid`` with the value at one path replaced; the depth is drawn first, so that the few top-level keys
    are hit as often as the many leaves."""
    by_depth: dict[int, list[tuple]] = {}
    for path in _paths(valid):
        by_depth.setdefault(len(path), []).append(path)
    depth = draw(st.sampled_from(sorted(by_depth)))
    path = draw(st.sampled_from(by_depth[depth]))
    return _replace(valid, path, draw(json_values))


FUZZ = settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@FUZZ
@given(mutated(TINY))
def test_world_loader_accepts_or_says_why(data: Any) -> None:
    try:
        World.from_dict(data, "w.json")
    except BadInput as exc:
        assert "\n" not in str(exc) and str(exc).startswith("w.json")


@FUZZ
@given(st.one_of(mutated(TASKS), mutated(HIERARCHY)))
def test_task_and_hierarchy_loaders_accept_or_say_why(tmp_path_factory: Any, data: Any) -> None:
    path = tmp_path_factory.mktemp("fuzz") / "f.json"
    path.write_text(json.dumps(data))
    loader = load_tasks if isinstance(data, dict) and data.get("format") == "elvira-tasks" else None
    try:
        if loader is not None:
            loader(path, TINY_WORLD)
        else:
            load_hierarchy(TINY_WORLD, path)
    except BadInput as exc:
        assert "\n" not in str(exc)


@FUZZ
@given(st.lists(st.one_of(mutated(json.loads(HISTORY_LINE)).map(json.dumps), st.text(max_size=40)), max_size=5))
def test_history_reader_keeps_good_lines_and_reports_bad_ones(tmp_path_factory: Any, lines: list[str]) -> None:
    path = tmp_path_factory.mktemp("fuzz") / "h.jsonl"
    path.write_text("\n".join([HISTORY_LINE, *lines, HISTORY_LINE]) + "\n", encoding="utf-8")
    result = read_history(path)
    assert len(result.records) >= 2
    assert all("\n" not in reason for _, reason in result.problems)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(mutated(TINY).map(json.dumps), st.binary(max_size=200).map(lambda b: b.decode("latin-1"))),
       st.sampled_from(["show", "plan", "graphml"]))
def test_cli_exit_codes_and_one_line_errors(tmp_path_factory: Any, text: str, command: str) -> None:
    folder = tmp_path_factory.mktemp("fuzz")
    path = folder / "w.json"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    args = {"show": ["world", "show", str(path)],
            "plan": ["plan", str(path), "--goal", "(hand-empty)", "--timeout", "20"],
            "graphml": ["world", "graphml", str(path), "--out", str(folder / "g.graphml")]}[command]
    result = CliRunner().invoke(main, args, catch_exceptions=False)
    assert result.exit_code in EXIT_CODES
    if result.exit_code == 3:
        assert len(result.stderr.strip().splitlines()) == 1
        assert not (folder / "g.graphml").exists()
    assert result.exit_code != 5, result.stderr
    assert "Traceback" not in result.stderr
