"""Long commands killed with SIGKILL or SIGTERM at different moments leave no process and no file behind, and a
``--timeout`` holds for the whole command, whatever the engine.

Every process a command starts inherits a marker in its environment; after the kill, no process on the machine
may carry it. Each command gets a private temporary folder (``TMPDIR``) that must end up empty, and its output
folder may hold no temporary file.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from elvira_pddl.fileio import temporary_prefix, write_json_atomic

ROOT = Path(__file__).resolve().parents[1]
CLI = str(Path(sys.executable).with_name("elvira-pddl"))
PROBLEMS = ROOT / "problems"
#: a task that keeps every engine busy for minutes: five boxes, no pruning, an optimal search
HARD_GOAL = ["--goal", "(box-at b1 r150-c)", "--goal", "(box-at b2 r3-c)", "--goal", "(box-at b3 r77-c)",
             "--goal", "(box-at b4 r120-c)", "--goal", "(box-at b5 r40-c)", "--no-prune"]


def _marked(tag: str) -> list[int]:
    """Processes whose environment carries ``ELVIRA_TEST_TAG=tag``."""
    found = []
    needle = f"ELVIRA_TEST_TAG={tag}".encode()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if needle in (entry / "environ").read_bytes().split(b"\0"):
                state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
                if state != "Z":
                    found.append(int(entry.name))
        except OSError:
            continue
    return found


def _commands(out: Path) -> dict[str, list[str]]:
    return {
        "plan-fast": ["plan", str(PROBLEMS / "elvira-xl.json"), *HARD_GOAL, "--engine", "fast", "--search",
                      "optimal", "--method", "flat"],
        "plan-inprocess": ["plan", str(PROBLEMS / "elvira-xl.json"), *HARD_GOAL, "--method", "flat"],
        # 1000 generations take minutes (50 took about 5 s, within the latest kill)
        "optimize": ["optimize", str(PROBLEMS / "elvira-end.json"), "--history",
                     str(PROBLEMS / "elvira-end-history.jsonl"), "--workers", "2", "--generations", "1000",
                     "--out", str(out / "best.json"), "--quiet"],
        "simulate": ["simulate", "--scenario", "small", "--hours", "2", "--workers", "2", "--quiet",
                     "--out", str(out / "sim")],
        "history": ["history", "generate", str(PROBLEMS / "elvira-end.json"), "--random-tasks", "5", "--runs",
                    "100000", "--seed", "1", "--quiet", "--out", str(out / "h.jsonl")],
    }


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs Linux /proc to find processes")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
@pytest.mark.parametrize(("command", "after"), [("plan-fast", 1.5), ("plan-inprocess", 1.0), ("optimize", 2.5),
                                                ("optimize", 6.0), ("simulate", 4.0), ("history", 2.0)])
def test_a_killed_command_leaves_nothing(tmp_path: Path, command: str, after: float, sig: signal.Signals) -> None:
    tag, tmp, out = uuid.uuid4().hex, tmp_path / "tmp", tmp_path / "out"
    tmp.mkdir()
    out.mkdir()
    env = {**os.environ, "ELVIRA_TEST_TAG": tag, "TMPDIR": str(tmp)}
    proc = subprocess.Popen([CLI, *_commands(out)[command]], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    time.sleep(after)
    assert proc.poll() is None, f"{command} ended before it could be killed"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    if sig is signal.SIGTERM:
        assert proc.returncode == 143, err.decode()
        assert b"Traceback" not in err
    deadline = time.monotonic() + 5.0
    while (left := _marked(tag)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not left, f"{command}: processes {left} survived {sig.name}"
    assert not list(tmp.iterdir()), f"{command} left {sorted(p.name for p in tmp.iterdir())} in TMPDIR"
    left_files = [p for p in out.rglob("*") if p.name.endswith(".tmp")]
    if sig is signal.SIGKILL:  # no cleanup survives SIGKILL: a write it cut leaves its file, for the next write
        left_files = [p for p in left_files if f".{proc.pid}." not in p.name]
    assert not left_files, f"{command} left {left_files}"


def test_the_next_write_removes_what_a_killed_writer_left(tmp_path: Path) -> None:
    """A temporary file named with a dead writer's process id goes at the next write of its target; one of a
    running writer, or of another target, stays."""
    target = tmp_path / "checkpoint.json"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        left = tmp_path / f"{temporary_prefix(target)}{dead.stdout.strip()}.abc.tmp"
        busy = tmp_path / f"{temporary_prefix(target)}{live.pid}.def.tmp"
        other = tmp_path / f".other.json.{dead.stdout.strip()}.ghi.tmp"
        for path in (left, busy, other):
            path.write_text("{")
        write_json_atomic(target, {"generation": 3})
        assert json.loads(target.read_text()) == {"generation": 3}
        assert not left.exists() and busy.exists() and other.exists()
    finally:
        live.kill()
        live.wait()


@pytest.mark.parametrize("engine", ["inprocess", "fast", "up"])
def test_the_time_limit_holds_for_the_whole_command(engine: str) -> None:
    """A hard task with ``--timeout 2``: exit 4 well within the limit's promised half second (generous here,
    since the machine may be busy)."""
    search = ["--search", "optimal"] if engine != "inprocess" else []
    start = time.monotonic()
    run = subprocess.run([CLI, "plan", str(PROBLEMS / "elvira-xl.json"), *HARD_GOAL, "--engine", engine, *search,
                          "--timeout", "2"], capture_output=True, text=True, timeout=120, check=False)
    elapsed = time.monotonic() - start
    assert run.returncode == 4, run.stderr
    assert elapsed < 2 + 1.5, f"{engine}: {elapsed:.2f} s for --timeout 2"


_SWALLOWED = """
import os, signal, time, weakref
from elvira_pddl.cli.group import LazyGroup
signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal (started in the background, ignored)
group = LazyGroup(name="t")
@group.command()
def go():
    class Thing: pass
    thing = Thing()
    def callback(_ref):  # the signal's handler runs here, inside a weakref callback, where Python swallows errors
        os.kill(os.getpid(), signal.SIG{name})
        for _ in range(200_000): pass
    ref = weakref.ref(thing, callback)
    del thing
    time.sleep(5)
    print("finished as if never signalled")
group.main(args=["go"])
"""


@pytest.mark.parametrize(("name", "code", "message"), [("TERM", 143, "terminated"), ("INT", 130, "interrupted")])
def test_a_signal_landing_in_a_weakref_callback_still_stops_the_command(name: str, code: int, message: str) -> None:
    start = time.perf_counter()
    run = subprocess.run([sys.executable, "-c", _SWALLOWED.format(name=name)], capture_output=True, text=True,
                         timeout=60, check=False)
    assert run.returncode == code, run.stderr
    assert run.stdout == "" and time.perf_counter() - start < 4.5
    assert run.stderr.strip() == f"elvira-pddl: error: {message}"  # one line: no "Exception ignored" traceback
