"""Malformed inputs, impossible options and unwritable outputs: a documented exit code and one line, always.

Each case runs a command the way a user would (in-process through click's runner, or as a real process where
file descriptors matter: broken pipes, messages printed by C libraries) and asserts the exit code, exactly one
line on stderr, no traceback and no file left behind.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from click.testing import CliRunner

from elvira_pddl.cli import main
from elvira_pddl.history import read_history
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.kinds import CostKind

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "problems" / "tiny.json"
CLI = [str(Path(sys.executable).with_name("elvira-pddl"))]


def run(args: list[str]) -> tuple[int, str, str]:
    result = CliRunner().invoke(main, args, catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def assert_one_line(code: int, err: str, expected: int) -> None:
    assert code == expected, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err


def tiny() -> dict:
    return json.loads(TINY.read_text())


def _mutated(mutate: Callable[[dict], object]) -> dict:
    data = tiny()
    mutate(data)
    return data


WORLD_MUTATIONS: dict[str, Callable[[dict], object]] = {
    "version-text": lambda d: d.__setitem__("version", "abc"),
    "version-null": lambda d: d.__setitem__("version", None),
    "boxes-number": lambda d: d.__setitem__("boxes", 5),
    "at-list": lambda d: d["boxes"][0].__setitem__("at", [d["boxes"][0].get("at")]),
    "length-huge": lambda d: d["connections"][0].__setitem__("length", 1e308),
    "format-version": lambda d: d.__setitem__("format_version", 99),
    "id-control": lambda d: d["places"][0].__setitem__("room", "r\u0007"),
    "name-newline": lambda d: d.__setitem__("name", "x\ny"),
}


@pytest.mark.parametrize("command", ["plan", "show"])
@pytest.mark.parametrize("case", sorted(WORLD_MUTATIONS))
def test_malformed_world_fields(tmp_path: Path, command: str, case: str) -> None:
    path = tmp_path / "w.json"
    path.write_text(json.dumps(_mutated(WORLD_MUTATIONS[case])))
    args = ["plan", str(path), "--goal", "(hand-empty)"] if command == "plan" else ["world", "show", str(path)]
    code, _, err = run(args)
    assert_one_line(code, err, 3)
    assert str(path) in err


def test_deeply_nested_json_is_bad_input(tmp_path: Path) -> None:
    path = tmp_path / "w.json"
    path.write_text("[" * 100_000)
    for args in (["plan", str(path), "--goal", "(hand-empty)"], ["world", "show", str(path)]):
        code, _, err = run(args)
        assert_one_line(code, err, 3)


def test_a_deeply_nested_history_line_is_skipped(tmp_path: Path) -> None:
    good = (ROOT / "problems" / "elvira-start-history.jsonl").read_text().splitlines()[0]
    path = tmp_path / "h.jsonl"
    path.write_text(good + "\n" + "[" * 100_000 + "\n" + good + "\n")
    result = read_history(path)
    assert len(result.records) == 2
    assert [(line, reason) for line, reason in result.problems] == [(2, "JSON nested too deeply")]


def test_a_history_of_corrupt_lines_names_ten_and_counts_the_rest(tmp_path: Path) -> None:
    path = tmp_path / "h.jsonl"
    path.write_text("".join(f"not json {i}\n" for i in range(1, 31)))
    code, _, err = run(["optimize", str(TINY), "--history", str(path), "--generations", "1"])
    lines = err.splitlines()
    assert code == 3 and "Traceback" not in err
    warnings = [line for line in lines if line.startswith("elvira-pddl: warning: ")]
    assert [w.split(": ")[2] for w in warnings[:10]] == [f"{path}:{i}" for i in range(1, 11)]
    assert warnings[10] == "elvira-pddl: warning: 20 more lines skipped (30 in all)"
    assert len(warnings) == 11 and lines[-1] == "elvira-pddl: error: the history has no usable task record"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["plan", str(TINY), "--goal", "(hand-empty)", "--timeout", "inf"], "finite"),
        (["plan", str(TINY), "--goal", "(hand-empty)", "--timeout", "nan"], "finite"),
        (["world", "generate", "--rooms", "3", "--seed", "-1", "--out", "{tmp}/w.json"], "--seed"),
        (["world", "generate", "--rooms", "100000000", "--seed", "1", "--out", "{tmp}/w.json"], "too large"),
        (["anchor", "map", "{tmp}/m.png", "--resolution", "1e-300", "--out", "{tmp}/w.json"], "range"),
        (["anchor", "map", "{tmp}/m.png", "--resolution", "1e300", "--out", "{tmp}/w.json"], "range"),
    ],
)
def test_impossible_options_are_usage_errors(tmp_path: Path, args: list[str], message: str) -> None:
    code, _, err = run([a.format(tmp=tmp_path) for a in args])
    assert_one_line(code, err, 2)
    assert message in err
    assert not (tmp_path / "w.json").exists()


def test_unknown_file_versions_are_refused(tmp_path: Path) -> None:
    tasks = tmp_path / "t.json"
    tasks.write_text(json.dumps({"format": "elvira-tasks", "format_version": 99, "tasks": []}))
    code, _, err = run(["plan", str(TINY), "--tasks", str(tasks)])
    assert_one_line(code, err, 3)
    assert "format_version 99 is not supported" in err
    hierarchy = tmp_path / "h.json"
    hierarchy.write_text(json.dumps({"format": "elvira-world", "levels": []}))
    code, _, err = run(["plan", str(TINY), "--goal", "(hand-empty)", "--hierarchy", str(hierarchy)])
    assert_one_line(code, err, 3)
    assert "expected 'elvira-hierarchy'" in err


def test_unreadable_inputs_are_bad_input_not_usage(tmp_path: Path) -> None:
    for world in (tmp_path, tmp_path / "absent.json"):
        code, _, err = run(["world", "show", str(world)])
        assert_one_line(code, err, 3)
    code, _, err = run(["anchor", "map", str(tmp_path), "--out", str(tmp_path / "w.json")])
    assert_one_line(code, err, 3)


@pytest.mark.parametrize("target", ["folder", "device", "fifo", "symlink"])
def test_outputs_are_written_only_over_regular_files(tmp_path: Path, target: str) -> None:
    out = tmp_path / "out.json"
    if target == "folder":
        out.mkdir()
    elif target == "device":
        out = Path("/dev/null")
    elif target == "fifo":
        os.mkfifo(out)
    else:
        victim = tmp_path / "victim.json"
        victim.write_text("precious")
        out.symlink_to(victim)
    code, _, err = run(["world", "generate", "--rooms", "3", "--seed", "1", "--out", str(out)])
    assert_one_line(code, err, 2)
    if target == "device":
        assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    if target == "symlink":
        assert (tmp_path / "victim.json").read_text() == "precious"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_appends_never_follow_a_link(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    link = tmp_path / "h.jsonl"
    link.symlink_to(victim)
    code, _, err = run(["history", "generate", str(TINY), "--random-tasks", "1", "--runs", "1", "--seed", "1",
                        "--out", str(link)])
    assert_one_line(code, err, 2)
    assert victim.read_text() == "precious\n"


def test_missing_output_folders_are_created_everywhere(tmp_path: Path) -> None:
    deep = tmp_path / "a" / "b"
    assert run(["world", "graphml", str(TINY), "--out", str(deep / "g.graphml")])[0] == 0
    assert run(["history", "generate", str(TINY), "--random-tasks", "1", "--runs", "1", "--seed", "1",
                "--out", str(deep / "h.jsonl")])[0] == 0
    assert run(["world", "generate", "--rooms", "3", "--seed", "1", "--out", str(deep / "w.json")])[0] == 0
    assert {p.name for p in deep.iterdir()} == {"g.graphml", "h.jsonl", "w.json"}


def test_a_full_device_is_an_output_error(tmp_path: Path) -> None:
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full on this system")
    code, _, err = run(["world", "generate", "--rooms", "3", "--seed", "1", "--out", "/dev/full"])
    assert_one_line(code, err, 2)
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_a_checkpoint_with_a_missing_key_is_bad_input(tmp_path: Path) -> None:
    history = ROOT / "problems" / "elvira-start-history.jsonl"
    world = ROOT / "problems" / "elvira-start.json"
    checkpoint = tmp_path / "best.json.ckpt.json"
    fitness = FitnessConfig(cost=CostKind.EFFORT, cap_factor=4.0).to_dict()  # what the command below runs with
    checkpoint.write_text(json.dumps({"format": "elvira-optimize-checkpoint", "fitness": fitness}))
    code, _, err = run(["optimize", str(world), "--history", str(history), "--cost", "effort", "--workers", "1",
                        "--out", str(tmp_path / "best.json"), "--resume", "--generations", "1"])
    assert_one_line(code, err, 3)
    assert "missing key 'ga'" in err


def test_a_truth_file_of_another_world_is_refused(tmp_path: Path) -> None:
    truth = ROOT / "problems" / "elvira-end-truth.json"
    code, _, err = run(["history", "generate", str(TINY), "--random-tasks", "1", "--runs", "1", "--seed", "1",
                        "--truth", str(truth), "--out", str(tmp_path / "h.jsonl")])
    assert_one_line(code, err, 3)
    assert "another world" in err
    assert not (tmp_path / "h.jsonl").exists()


def test_a_closed_standard_output_is_one_line(tmp_path: Path) -> None:
    world = ROOT / "problems" / "elvira-start.json"
    reader = subprocess.Popen([*CLI, "plan", str(world), "--goal", "(robot-at r19-c)"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    assert reader.stdout is not None and reader.stderr is not None
    reader.stdout.close()  # like `| head -0`
    err = reader.stderr.read()
    assert reader.wait(timeout=120) == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x10\x00\x00\x00\x10\x08",
                                     b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x00\x00\x00\x00\x00\x08\x00"])
def test_truncated_and_empty_images_are_one_line(tmp_path: Path, content: bytes) -> None:
    image = tmp_path / "m.png"
    image.write_bytes(content)
    run_ = subprocess.run([*CLI, "anchor", "map", str(image), "--resolution", "0.05", "--out",
                           str(tmp_path / "w.json")], check=False, capture_output=True, text=True, timeout=120)
    assert_one_line(run_.returncode, run_.stderr, 3)
    assert not (tmp_path / "w.json").exists()


def test_anchored_boxes_never_take_a_place_id() -> None:
    from elvira_pddl.anchoring.anchors import Anchor, boxes_in_world
    from elvira_pddl.world import World

    data = tiny()
    data["boxes"] = []
    renamed = {"r0-c": "B1"}  # a place whose PDDL name is the first anchor's id
    for place in data["places"]:
        place["id"] = renamed.get(place["id"], place["id"])
    for connection in data["connections"]:
        connection["a"], connection["b"] = (renamed.get(connection[k], connection[k]) for k in ("a", "b"))
    data["robot"] = renamed.get(data["robot"], data["robot"])
    world = World.from_dict(data, "world")
    anchors = {"b1": Anchor("b1", "red", 1.0, 1.0, 0.0), "b2": Anchor("b2", "green", 2.0, 1.0, 0.0)}
    result = boxes_in_world(world, anchors)
    assert set(result.boxes) == {"box-b1", "b2"}
    World.from_dict(result.to_dict(), "anchored world")  # what anchor boxes writes loads again
