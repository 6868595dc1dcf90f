"""Inputs from the field that the other hostile-input suites do not make: files edited on Windows (a byte-order
mark), numbers with hundreds of digits, an output named like one of the command's inputs, map YAMLs whose
numbers or image are off, and resumable runs whose checkpoint was damaged. Each case is one line on stderr with
the documented exit code, and leaves the inputs as they were."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
from cli_runs import one_line, run

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "problems" / "tiny.json"
TINY_TASKS = ROOT / "problems" / "tiny-tasks.json"
START = ROOT / "problems" / "elvira-start.json"
START_HISTORY = ROOT / "problems" / "elvira-start-history.jsonl"
HUGE = "9" * 400  # an integer no float holds
VERY_HUGE = "9" * 5000  # beyond Python's 4,300 digits of integer conversion


@pytest.mark.parametrize("digits", [HUGE, VERY_HUGE])
@pytest.mark.parametrize("where", ["world-x", "world-version", "task-frequency"])
def test_integers_no_float_holds_are_bad_input(tmp_path: Path, digits: str, where: str) -> None:
    world, tasks = TINY.read_text(), TINY_TASKS.read_text()
    if where == "world-x":
        world = world.replace('"x": ', f'"x": {digits}, "was": ', 1)
    elif where == "world-version":
        world = world.replace('"version": 0', f'"version": {digits}', 1)
    else:
        tasks = tasks.replace('"frequency": 0.869', f'"frequency": {digits}', 1)
    (tmp_path / "w.json").write_text(world)
    (tmp_path / "t.json").write_text(tasks)
    code, _, err = run(["plan", tmp_path / "w.json", "--tasks", tmp_path / "t.json", "--task", "t2-goto-r1-p2"])
    line = one_line(code, err, 3)
    assert f"a number of {len(digits)} digits" in line and "internal error" not in line


@pytest.mark.parametrize("digits", [HUGE, VERY_HUGE])
def test_a_history_line_with_a_huge_number_is_skipped_not_fatal(tmp_path: Path, digits: str) -> None:
    from elvira_pddl.history import read_history

    lines = START_HISTORY.read_text().splitlines()
    record = json.loads(lines[1])
    bad = json.dumps(record).replace(f'"duration_s": {record["actions"][0]["duration_s"]}',
                                     f'"duration_s": {digits}', 1)
    assert digits in bad
    path = tmp_path / "h.jsonl"
    path.write_text("\n".join([lines[0], bad, lines[2]]) + "\n")
    result = read_history(path)
    assert len(result.records) == 2
    assert [line for line, _ in result.problems] == [2] and "digits" in result.problems[0][1]


def test_a_graphml_coordinate_no_float_holds_is_bad_input(tmp_path: Path) -> None:
    graphml = tmp_path / "w.graphml"
    assert run(["world", "graphml", TINY, "--out", graphml])[0] == 0
    text = graphml.read_text()
    key = text.split('attr.name="x"')[0].rsplit('id="', 1)[1].split('"')[0]
    text = text.replace('attr.name="x" attr.type="double"', 'attr.name="x" attr.type="long"')
    values = iter([HUGE])  # the first place's x too large, the others whole numbers as a long holds them
    text = re.sub(f'<data key="{key}">([^<]*)</data>',
                  lambda m: f'<data key="{key}">{next(values, None) or round(float(m.group(1)))}</data>', text)
    graphml.write_text(text)
    code, _, err = run(["world", "import-graphml", graphml, "--out", tmp_path / "w.json"])
    assert "an integer of 400 digits" in one_line(code, err, 3)
    assert not (tmp_path / "w.json").exists()


def test_files_with_a_byte_order_mark_read_as_without(tmp_path: Path) -> None:
    """Windows editors write UTF-8 with a byte-order mark; RFC 8259 lets a JSON parser ignore it."""
    for source in (TINY, TINY_TASKS):
        (tmp_path / source.name).write_text(source.read_text(), encoding="utf-8-sig")
    assert (tmp_path / TINY.name).read_bytes().startswith(b"\xef\xbb\xbf")
    plain = run(["plan", TINY, "--tasks", TINY_TASKS, "--task", "t3-fetch-b2-to-r2-d0"])
    marked = run(["plan", tmp_path / TINY.name, "--tasks", tmp_path / TINY_TASKS.name, "--task", "t3-fetch-b2-to-r2-d0"])
    assert plain[0] == marked[0] == 0, marked[2]
    assert marked[1] == plain[1] and marked[1]


def test_a_history_with_a_byte_order_mark_keeps_its_first_record(tmp_path: Path) -> None:
    from elvira_pddl.history import read_history

    path = tmp_path / "h.jsonl"
    path.write_text(START_HISTORY.read_text(), encoding="utf-8-sig")
    result = read_history(path)
    assert not result.problems
    assert len(result.records) == len(read_history(START_HISTORY).records)


def test_a_pddl_problem_with_a_byte_order_mark_and_crlf_plans(tmp_path: Path) -> None:
    domain = tmp_path / "d.pddl"
    domain.write_text("(define (domain toy) (:requirements :strips :typing) (:types room)\n"
                      " (:predicates (at ?r - room) (conn ?a ?b - room))\n"
                      " (:action go :parameters (?a ?b - room) :precondition (and (at ?a) (conn ?a ?b))\n"
                      "  :effect (and (at ?b) (not (at ?a)))))\n", encoding="utf-8-sig", newline="\r\n")
    problem = tmp_path / "p.pddl"
    problem.write_text("(define (problem p) (:domain toy) (:objects r1 r2 r3 - room)\n"
                       " (:init (at r1) (conn r1 r2) (conn r2 r3)) (:goal (at r3)))\n", encoding="utf-8-sig",
                       newline="\r\n")
    code, out, err = run(["pddl", "plan", domain, problem, "--json"])
    assert code == 0, err
    assert json.loads(out)["plan"] == [["go", "r1", "r2"], ["go", "r2", "r3"]]


def test_a_world_name_the_reader_would_refuse_is_never_written(tmp_path: Path) -> None:
    code, _, err = run(["world", "generate", "--rooms", "2", "--seed", "1", "--name", "a\nb",
                        "--out", tmp_path / "w.json"])
    assert "contains control characters" in one_line(code, err, 2)
    assert not list(tmp_path.iterdir())


def _inputs(tmp_path: Path) -> dict[str, Path]:
    import cv2
    import numpy as np

    files = {"world": tmp_path / "w.json", "tasks": tmp_path / "t.json", "map": tmp_path / "m.yaml",
             "image": tmp_path / "m.png", "observations": tmp_path / "o.jsonl", "hierarchy": tmp_path / "h.json"}
    shutil.copy(TINY, files["world"])
    shutil.copy(TINY_TASKS, files["tasks"])
    grid = np.zeros((120, 200), np.uint8)
    grid[10:110, 10:90] = 255
    grid[10:110, 110:190] = 255
    grid[55:65, 90:110] = 255
    cv2.imwrite(str(files["image"]), grid)
    files["map"].write_text("image: m.png\nresolution: 0.05\norigin: [0, 0, 0]\n")
    files["observations"].write_text('{"t": 0}\n')
    assert run(["world", "graphml", TINY, "--out", tmp_path / "w.graphml"])[0] == 0
    files["graphml"] = tmp_path / "w.graphml"
    places = json.loads(TINY.read_text())["places"]
    files["hierarchy"].write_text(json.dumps({"format": "elvira-hierarchy",
                                              "levels": [{p["id"]: p["room"] for p in places}]}))
    return files


OUTPUT_IS_INPUT = {
    "world graphml": (["world", "graphml", "{world}", "--out", "{world}"], "--out {world} is also WORLD"),
    "world import-graphml": (["world", "import-graphml", "{graphml}", "--out", "{graphml}"], "is also GRAPHML"),
    "world render": (["world", "render", "{world}", "--hierarchy", "{image}", "--out", "{image}"],
                     "is also --hierarchy"),
    "tasks generate": (["tasks", "generate", "{world}", "--random", "2", "--seed", "1", "--out", "{world}"],
                       "is also WORLD"),
    "history generate --out WORLD": (["history", "generate", "{world}", "--random-tasks", "1", "--runs", "1",
                                      "--seed", "1", "--out", "{world}"], "is also WORLD"),
    "history generate --out TASKS": (["history", "generate", "{world}", "--tasks", "{tasks}", "--runs", "1",
                                      "--seed", "1", "--out", "{tasks}"], "is also --tasks"),
    "history generate --truth OUT": (["history", "generate", "{world}", "--tasks", "{tasks}", "--runs", "1",
                                      "--seed", "1", "--truth", "{tmp}/h.jsonl", "--out", "{tmp}/h.jsonl"],
                                     "is also --out"),
    "history generate --out HIERARCHY": (["history", "generate", "{world}", "--tasks", "{tasks}", "--runs", "1",
                                          "--seed", "1", "--hierarchy", "{hierarchy}", "--out", "{hierarchy}"],
                                         "is also --hierarchy"),
    "export": (["export", "{world}", "--tasks", "{tmp}/names.json", "--task", "t1", "--out", "{tmp}"],
               "is also --tasks"),
    "anchor boxes --out WORLD": (["anchor", "boxes", "{world}", "--observations", "{observations}",
                                  "--out", "{world}"], "is also WORLD"),
    "anchor boxes --out the map's image": (["anchor", "boxes", "{world}", "--observations", "{observations}",
                                            "--map", "{map}", "--out", "{image}"], "is also --map's image"),
    "anchor map --render the map's image": (["anchor", "map", "{map}", "--out", "{tmp}/a.json",
                                             "--render", "{image}"], "is also MAP's image"),
    "anchor map --out the map's image": (["anchor", "map", "{map}", "--out", "{image}"], "is also MAP's image"),
}


@pytest.mark.parametrize("case", sorted(OUTPUT_IS_INPUT))
def test_an_output_that_is_an_input_is_refused_before_any_work(tmp_path: Path, case: str) -> None:
    files = _inputs(tmp_path)
    if case == "export":  # a task file named like one of export's outputs
        shutil.copy(TINY_TASKS, tmp_path / "names.json")
        files["names"] = tmp_path / "names.json"
    before = {p: p.read_bytes() for p in tmp_path.iterdir()}
    args, needle = OUTPUT_IS_INPUT[case]
    names = {k: str(v) for k, v in files.items()} | {"tmp": str(tmp_path)}
    code, _, err = run([a.format(**names) for a in args])
    assert needle.format(**names) in one_line(code, err, 2)
    assert {p: p.read_bytes() for p in tmp_path.iterdir()} == before  # no input touched, nothing written


def _map(tmp_path: Path, yaml_text: str) -> Path:
    files = _inputs(tmp_path)
    files["map"].write_text(yaml_text)
    return files["map"]


@pytest.mark.parametrize(("yaml_text", "needle"), [
    (f"image: m.png\nresolution: {HUGE}\norigin: [0, 0, 0]\n", "'resolution' must be a positive number, got 999"),
    ("image: m.png\nresolution: 50\norigin: [0, 0, 0]\n", "'resolution' must be from 0.0001 to 10"),
    (f"image: m.png\nresolution: 0.05\norigin: [{HUGE}, 0, 0]\n", "'origin' must hold finite numbers"),
    (f"image: m.png\nresolution: 0.05\norigin: [1{'0' * 300}, 0, 0]\n", "the map reaches beyond 1e+07 m"),
    ("image: m.png\nresolution: 0.05\norigin: [0, -9999999.5, 0]\n", "the map reaches beyond 1e+07 m"),
    ("image: gone.png\nresolution: 0.05\norigin: [0, 0, 0]\n", "m.yaml: its image {tmp}/gone.png is missing"),
    ("image: .\nresolution: 0.05\norigin: [0, 0, 0]\n", "m.yaml: its image {tmp} is a folder"),
])
def test_map_yamls_whose_numbers_or_image_are_off(tmp_path: Path, yaml_text: str, needle: str) -> None:
    path = _map(tmp_path, yaml_text)
    code, _, err = run(["anchor", "map", path, "--out", tmp_path / "out.json"])
    assert needle.format(tmp=tmp_path) in one_line(code, err, 3)
    assert not (tmp_path / "out.json").exists()


def test_a_map_far_out_but_within_range_still_anchors(tmp_path: Path) -> None:
    path = _map(tmp_path, "image: m.png\nresolution: 0.05\norigin: [-9000000, 9000000, 0]\n")
    code, _, err = run(["anchor", "map", path, "--out", tmp_path / "out.json"])
    assert code == 0, err
    assert run(["world", "show", tmp_path / "out.json"])[0] == 0  # the world it wrote loads


def test_an_optimize_checkpoint_with_an_empty_population_is_bad_input(tmp_path: Path) -> None:
    args = ["optimize", START, "--history", START_HISTORY, "--cost", "effort", "--workers", "1", "--quiet",
            "--seed", "3", "--out", tmp_path / "best.json"]
    assert run([*args, "--generations", "1"])[0] == 0
    checkpoint = tmp_path / "best.json.ckpt.json"
    data = json.loads(checkpoint.read_text())
    data["ga"]["population"] = []
    checkpoint.write_text(json.dumps(data))
    code, _, err = run([*args, "--generations", "2", "--resume"])
    assert "the population is empty" in one_line(code, err, 3)


@pytest.fixture(scope="module")
def finished_simulation(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sim") / "run"
    code, _, err = run(["simulate", "--scenario", "small", "--hours", "0.1", "--seed", "1", "--cost", "effort",
                        "--workers", "1", "--quiet", "--out", out])
    assert code == 0, err
    return out


def _damaged(run_folder: Path, tmp_path: Path, damage: dict[str, object]) -> Path:
    out = tmp_path / "run"
    shutil.copytree(run_folder, out)
    data = json.loads((out / "checkpoint.json").read_text())
    for path, value in damage.items():
        target = data
        keys = path.split(".")
        for key in keys[:-1]:
            target = target[key]
        if value is KeyError:
            del target[keys[-1]]
        else:
            target[keys[-1]] = value
    (out / "checkpoint.json").write_text(json.dumps(data))
    return out


@pytest.mark.parametrize(("damage", "needle"), [
    ({"scheduler": KeyError}, "missing key 'scheduler'"),
    ({"scheduler.now": "noon"}, "could not convert string to float"),
    ({"scheduler.now": -5}, "its clock is -5.0"),
    ({"config.rooms": "ten"}, "config field 'rooms' must be an integer >= 0"),
    ({"config.reveal_s": None}, "config field 'reveal_s' must be a finite number >= 0"),
    ({"config.cost": "cheap"}, "config field 'cost' must be one of time, planning, effort"),
    ({"rows": "x", "history_count": 1, "events_logged": 3}, "'rows' must be a list of objects"),
    ({"history_count": -1}, "expected a count"),
])
def test_a_damaged_simulate_checkpoint_is_bad_input_and_cuts_no_file(finished_simulation: Path, tmp_path: Path,
                                                                     damage: dict[str, object], needle: str) -> None:
    out = _damaged(finished_simulation, tmp_path, damage)
    logs = {name: (out / name).read_bytes() for name in ("history.jsonl", "events.jsonl")}
    assert all(logs.values())
    code, _, err = run(["simulate", "--workers", "1", "--quiet", "--out", out])
    line = one_line(code, err, 3)
    assert needle in line and f"{out / 'checkpoint.json'}: not a usable life-long checkpoint" in line
    assert "Error" not in line  # the reason in words, no Python exception's name
    assert {name: (out / name).read_bytes() for name in logs} == logs


def test_asking_a_small_world_for_far_more_tasks_than_it_has_fails_soon(tmp_path: Path) -> None:
    """tiny has 19 distinct random tasks; 100,000 asked used to take 50 draws per task asked (minutes)."""
    import subprocess
    import sys

    cli = str(Path(sys.executable).with_name("elvira-pddl"))
    done = subprocess.run([cli, "tasks", "generate", str(TINY), "--random", "100000", "--seed", "1", "--out",
                           str(tmp_path / "t.json")], capture_output=True, text=True, timeout=60, check=False)
    assert "allows only 19 distinct random tasks, 100000 asked" in one_line(done.returncode, done.stderr, 3)


@pytest.mark.parametrize("command", [["tasks", "generate", TINY, "--random"],
                                     ["history", "generate", TINY, "--runs", "1", "--seed", "1",
                                      "--random-tasks"]])
def test_a_task_count_beyond_any_use_is_a_usage_error(tmp_path: Path, command: list[object]) -> None:
    code, _, err = run([*command, "100000000000", "--seed", "1", "--out", tmp_path / "t.json"])
    assert "is not in the range 1<=x<=100000" in one_line(code, err, 2)
    assert not list(tmp_path.iterdir())


def test_an_interrupted_history_generate_keeps_the_runs_it_did(tmp_path: Path) -> None:
    import signal
    import subprocess
    import sys
    import time

    from elvira_pddl.history import read_history

    out = tmp_path / "h.jsonl"
    cli = str(Path(sys.executable).with_name("elvira-pddl"))
    proc = subprocess.Popen([cli, "history", "generate", str(START), "--random-tasks", "5", "--runs", "100000",
                             "--seed", "1", "--quiet", "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (out.exists() and out.stat().st_size) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    result = read_history(out)  # every run that ended is there, whole
    assert result.records and not result.problems
    assert out.read_bytes().endswith(b"\n")


@pytest.mark.parametrize(("config", "needle"), [
    (f"same_box: {HUGE}\n", "'same_box' must be a positive number of metres"),
    (f"camera: {{fx: {HUGE}}}\n", "camera 'fx' must be a finite number, got 99999"),
])
def test_a_box_config_with_a_number_no_float_holds_is_bad_input(tmp_path: Path, config: str, needle: str) -> None:
    (tmp_path / "c.yaml").write_text(config)
    (tmp_path / "o.jsonl").write_text('{"t": 0}\n')
    code, _, err = run(["anchor", "boxes", TINY, "--observations", tmp_path / "o.jsonl", "--config",
                        tmp_path / "c.yaml", "--out", tmp_path / "w.json"])
    line = one_line(code, err, 3)
    assert needle in line and len(line) < 200
    assert not (tmp_path / "w.json").exists()
