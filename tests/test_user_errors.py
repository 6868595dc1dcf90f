"""What a first-time user trips over: options that contradict each other, outputs that would overwrite each other
or an input, names a command does not know, and inputs made for another world. Each is one line on stderr with the
documented exit code, before any work, and leaves no file behind."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cli_runs import one_line, run

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "problems" / "tiny.json"
TINY_TASKS = ROOT / "problems" / "tiny-tasks.json"
START = ROOT / "problems" / "elvira-start.json"
START_HISTORY = ROOT / "problems" / "elvira-start-history.jsonl"
END_HISTORY = ROOT / "problems" / "elvira-end-history.jsonl"
OPTIMIZE = ["--cost", "effort", "--workers", "1", "--quiet", "--generations", "1"]


def test_an_unknown_search_names_the_default_portfolio_too() -> None:
    code, _, err = run(["plan", TINY, "--goal", "(hand-empty)", "--search", "bogus"])
    assert "use auto, " in one_line(code, err, 2)


def test_an_unknown_search_of_optimize_is_one_line_not_a_worker_traceback(tmp_path: Path) -> None:
    code, _, err = run(["optimize", START, "--history", START_HISTORY, "--cost", "effort", "--workers", "2",
                        "--quiet", "--generations", "1", "--search", "bogus", "--out", tmp_path / "best.json"])
    assert "unknown search 'bogus'" in one_line(code, err, 2)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("path", ["world generate", "world show", "anchor map", "tasks generate", "optimize"])
def test_commands_without_goals_do_not_list_goal_errors(path: str) -> None:
    text = run([*path.split(), "--help"])[1]
    assert "goal atoms" not in text and "  2  usage error: bad options" in text


def test_export_lists_goal_errors_and_optimize_lists_its_codes_in_order() -> None:
    assert "malformed goal atoms" in run(["export", "--help"])[1]
    codes = [int(line.split()[0]) for line in run(["optimize", "--help"])[1].split("Exit codes:")[1].splitlines()
             if line.strip() and line.split()[0].isdigit()]
    assert codes == sorted(codes) and 6 in codes


def test_a_bad_hierarchy_of_history_generate_fails_before_any_run_or_file(tmp_path: Path) -> None:
    code, _, err = run(["history", "generate", TINY, "--tasks", TINY_TASKS, "--runs", "2", "--seed", "1",
                        "--hierarchy", "nope", "--truth", tmp_path / "truth.json", "--out", tmp_path / "h.jsonl"])
    assert "hierarchy 'nope'" in one_line(code, err, 3)
    assert not list(tmp_path.iterdir())
    assert "history:" not in err  # no run started


def test_max_boxes_with_a_task_file_is_a_contradiction(tmp_path: Path) -> None:
    code, _, err = run(["history", "generate", TINY, "--tasks", TINY_TASKS, "--max-boxes", "3", "--runs", "1",
                        "--seed", "1", "--out", tmp_path / "h.jsonl"])
    assert "--max-boxes is for --random-tasks" in one_line(code, err, 2)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(("options", "needle"), [
    (["--max-boxes", "3", "--min-boxes", "5"], "--min-boxes 5 is more than --max-boxes 3"),
    (["--min-boxes", "3"], "--min-boxes is for multi-box tasks"),
    (["--kind", "tower"], "--kind tower is a multi-box kind"),
])
def test_box_counts_of_tasks_generate_that_cannot_hold(tmp_path: Path, options: list[str], needle: str) -> None:
    code, _, err = run(["tasks", "generate", TINY, "--random", "3", *options, "--seed", "1",
                        "--out", tmp_path / "t.json"])
    assert needle in one_line(code, err, 2)
    assert not list(tmp_path.iterdir())


def test_box_counts_that_hold_are_kept(tmp_path: Path) -> None:
    out = tmp_path / "t.json"
    code, _, err = run(["tasks", "generate", TINY, "--random", "2", "--kind", "tower", "--max-boxes", "3",
                        "--min-boxes", "3", "--seed", "1", "--out", out])
    assert code == 0, err
    assert all(len(t["goal"]) == 2 for t in json.loads(out.read_text())["tasks"])  # a tower of 3: two `on` atoms


@pytest.mark.parametrize("option", [["--hierarchy", "groups"], ["--refinement", "whole"], ["--window", "3"]])
def test_hpwa_options_with_flat_planning_are_a_contradiction(option: list[str]) -> None:
    task = ["plan", TINY, "--tasks", TINY_TASKS, "--task", "t3-fetch-b2-to-r2-d0", "--method", "flat"]
    code, out, err = run([*task, *option])
    assert one_line(code, err, 2).endswith(f"{option[0]} is for --method hpwa: flat planning uses no hierarchy")
    assert out == ""
    code, out, _ = run(task)  # the defaults are no contradiction
    assert code == 0 and out


def test_a_task_file_without_tasks_is_said_so(tmp_path: Path) -> None:
    tasks = tmp_path / "t.json"
    tasks.write_text(json.dumps({"format": "elvira-tasks", "tasks": []}))
    code, _, err = run(["plan", TINY, "--tasks", tasks])
    assert one_line(code, err, 3).endswith(f"{tasks}: holds no tasks")


def test_a_history_of_another_world_is_bad_input_not_an_internal_error(tmp_path: Path) -> None:
    code, _, err = run(["optimize", START, "--history", END_HISTORY, *OPTIMIZE, "--out", tmp_path / "best.json"])
    line = one_line(code, err, 3)
    assert "the history's task" in line and "another world" in line and "internal error" not in line
    assert not list(tmp_path.iterdir())


def test_a_history_goal_written_as_a_pddl_name_is_read_back_as_the_world_id(tmp_path: Path) -> None:
    from elvira_pddl.optimize.run import tasks_in_world
    from elvira_pddl.tasks import Task, format_atom, split_atom
    from elvira_pddl.world import load_world

    data = json.loads(TINY.read_text())
    renamed = {p["id"]: p["id"].upper().replace("-", " ") for p in data["places"]}
    for place in data["places"]:
        place["id"] = renamed[place["id"]]
    for connection in data["connections"]:
        connection["a"], connection["b"] = renamed[connection["a"]], renamed[connection["b"]]
    for box in data["boxes"]:
        if "at" in box:
            box["at"] = renamed[box["at"]]
    data["robot"] = renamed[data["robot"]]
    (tmp_path / "w.json").write_text(json.dumps(data))
    world = load_world(tmp_path / "w.json")
    target = renamed["r1-p2"]
    written = split_atom(format_atom(("robot-at", target)))  # what a history line holds
    assert written[1] != target
    assert tasks_in_world([Task("t", (written,))], world)[0].goal == (("robot-at", target),)


@pytest.mark.parametrize(("options", "needle"), [
    (["--checkpoint", "{tmp}/best.json"], "--checkpoint {tmp}/best.json is also --out"),
    (["--plot", "{tmp}/best.json"], ""),  # refused for its suffix
    (["--generations", "0"], "--generations 0 runs no generation"),
])
def test_optimize_outputs_that_would_destroy_each_other(tmp_path: Path, options: list[str], needle: str) -> None:
    code, _, err = run(["optimize", START, "--history", START_HISTORY, "--cost", "effort", "--workers", "1",
                        "--quiet", "--out", tmp_path / "best.json", *[o.format(tmp=tmp_path) for o in options]])
    assert needle.format(tmp=tmp_path) in one_line(code, err, 2)
    assert not list(tmp_path.iterdir())


def test_optimize_never_writes_over_its_world(tmp_path: Path) -> None:
    world = tmp_path / "w.json"
    world.write_text(START.read_text())
    code, _, err = run(["optimize", world, "--history", START_HISTORY, *OPTIMIZE, "--out", world])
    assert "is also WORLD" in one_line(code, err, 2)
    assert world.read_text() == START.read_text()


@pytest.fixture
def small_map(tmp_path: Path) -> Path:
    import cv2
    import numpy as np

    grid = np.zeros((120, 200), np.uint8)
    grid[10:110, 10:90] = 255
    grid[10:110, 110:190] = 255
    grid[55:65, 90:110] = 255
    path = tmp_path / "map" / "m.png"
    path.parent.mkdir()
    cv2.imwrite(str(path), grid)
    return path


@pytest.mark.parametrize(("options", "needle"), [
    (["--labels", "{out}/w.json"], "give it a name ending in .png"),
    (["--labels", "{out}/l.txt"], "give it a name ending in .png"),
    (["--labels", "{out}/l.png", "--render", "{out}/l.preview.png"], "is also --render"),
    (["--render", "{out}/w.json"], "a figure file must end in"),
])
def test_anchor_map_outputs_that_would_destroy_each_other(small_map: Path, tmp_path: Path, options: list[str],
                                                          needle: str) -> None:
    out = tmp_path / "out"
    code, _, err = run(["anchor", "map", small_map, "--resolution", "0.05", "--out", out / "w.json",
                        *[o.format(out=out) for o in options]])
    assert needle in one_line(code, err, 2)
    assert not out.exists()


def test_anchor_map_writes_labels_beside_a_world(small_map: Path, tmp_path: Path) -> None:
    code, _, err = run(["anchor", "map", small_map, "--resolution", "0.05", "--out", tmp_path / "w.json",
                        "--labels", tmp_path / "l.png"])
    assert code == 0, err
    assert {p.name for p in tmp_path.iterdir()} >= {"w.json", "l.png", "l.preview.png"}


def test_a_map_of_an_unknown_kind_is_named_as_such_even_with_a_resolution(small_map: Path, tmp_path: Path) -> None:
    odd = small_map.with_suffix(".txt")
    odd.write_bytes(small_map.read_bytes())
    code, _, err = run(["anchor", "map", odd, "--resolution", "0.05", "--out", tmp_path / "w.json"])
    assert "expected a map_server .yaml or a .png/.pgm image" in one_line(code, err, 3)


def test_a_first_ctrl_c_ends_optimize_honestly(tmp_path: Path) -> None:
    import signal
    import subprocess
    import sys
    import time

    command = [str(Path(sys.executable).with_name("elvira-pddl")), "optimize", str(START), "--history",
               str(START_HISTORY), "--cost", "effort", "--workers", "1", "--generations", "100000",
               "--out", str(tmp_path / "best.json")]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    checkpoint = tmp_path / "best.json.ckpt.json"
    deadline = time.monotonic() + 60
    while not (tmp_path / "best.json").exists() and time.monotonic() < deadline:  # a generation is done
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    progress = [line for line in err.splitlines() if line.startswith("optimize:")]
    assert "100.0%" not in progress[-1] and "stopped after generation" in progress[-1]
    warning = [line for line in err.splitlines() if line.startswith("elvira-pddl: warning: interrupted")]
    assert len(warning) == 1 and "of 100000" in warning[0] and "--resume continues" in warning[0]
    done = json.loads(checkpoint.read_text())["ga"]["generation"]
    assert f"after generation {done} of" in warning[0]
    assert out.startswith("best cost ")


def test_anchor_boxes_counts_frames_used_not_lines(tmp_path: Path) -> None:
    observations = tmp_path / "frames.jsonl"
    observations.write_text('{"t": 0}\nnot json\n')
    code, out, err = run(["anchor", "boxes", TINY, "--observations", observations, "--out", tmp_path / "w.json"])
    assert code == 0, err
    assert len([line for line in err.splitlines() if "line skipped" in line]) == 2
    assert out.strip().endswith("; 0 frames used, 2 lines skipped")
