"""Fitness evaluation on a Dask cluster: the same runs as the local pool, with faults, without orphans.

Small worlds and the deterministic ``effort`` cost, so that the local pool, ``local:1`` and ``local:2`` must
agree to the bit; a worker killed mid-generation must change nothing; the scheduler going away is one line
(exit 6) and ``--resume`` continues from the checkpoint.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner
from worlds import saved_history

from elvira_pddl.cli import main
from elvira_pddl.hierarchy.ga.loop import GAConfig
from elvira_pddl.optimize import run as optimize_run
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.run import OptimizeResult, OptimizeSettings, run_optimize

pytest.importorskip("distributed", reason="the distributed extra is not installed")

from elvira_pddl.optimize import cluster as cluster_module  # only with Dask installed

#: An 8-room world whose GA best improves over the first generations (so the per-generation bests say something).
ROOMS, WORLD_SEED, TASKS = 8, 4, 4
GENERATIONS = 5


@pytest.fixture(scope="module")
def setting(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, list, Path]:
    folder = tmp_path_factory.mktemp("dist")
    world, records = saved_history(folder, ROOMS, WORLD_SEED, TASKS)
    return world, records, folder


def _settings(cluster: str | None, generations: int = GENERATIONS) -> OptimizeSettings:
    return OptimizeSettings(generations=generations, seed=5, ga=GAConfig(population_size=6),
                            fitness=FitnessConfig(cost="effort"), workers=None if cluster else 1, cluster=cluster,
                            seed_baselines=False)


def _summary(result: OptimizeResult) -> tuple:
    return ([r.best_cost for r in result.records], result.best_individual.to_obj(), result.best_evaluation.cost,
            {k: v.cost for k, v in result.baselines.items()})


class _Killer:
    """Kills (SIGKILL) the first worker seen with an evaluation assigned, once ``arm`` was called."""

    def __init__(self) -> None:
        self.evaluator: Any = None
        self.killed: list[str] = []
        self.in_generation: int | None = None
        self.rerun = False

    def open(self, *args: Any, **kwargs: Any) -> Any:
        self.evaluator = optimize_run_open(*args, **kwargs)
        return self.evaluator

    def arm(self, generation: int) -> None:
        threading.Thread(target=self._kill, args=(generation,), daemon=True).start()

    def _kill(self, generation: int) -> None:
        client = self.evaluator.client
        pids = self.evaluator.worker_pids()
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            for address, keys in client.processing().items():
                if keys and address in pids:
                    os.kill(pids[address], signal.SIGKILL)
                    self.killed, self.in_generation = list(keys), generation
                    return
            time.sleep(0.002)

    def check_rerun(self) -> None:
        """Did the scheduler run a killed task a second time? (its story has two 'processing' transitions)"""
        def stories(dask_scheduler: Any, keys: list[str]) -> list[int]:
            return [sum(1 for event in dask_scheduler.story(key) if event[2] == "processing") for key in keys]

        if self.killed:
            counts = self.evaluator.client.run_on_scheduler(stories, keys=self.killed)
            self.rerun = self.rerun or any(count >= 2 for count in counts)


optimize_run_open = optimize_run.open_evaluator


def test_local_pool_local_1_and_local_2_with_a_killed_worker_give_the_same_run(setting, monkeypatch,
                                                                           evaluator_plans_checked) -> None:
    world, records, _ = setting
    reference = run_optimize(world, records, _settings(None))
    assert evaluator_plans_checked, "the in-process run's fitness plans are checked; the cluster runs must match it"
    bests = [r.best_cost for r in reference.records]
    assert bests == sorted(bests, reverse=True) and bests[-1] < bests[0], "the best improves: a meaningful run"
    one = run_optimize(world, records, _settings("local:1"))
    assert _summary(one) == _summary(reference)

    killer = _Killer()
    monkeypatch.setattr(optimize_run, "open_evaluator", killer.open)

    def after(record: Any, _baselines: Any) -> None:
        killer.check_rerun()
        if record.generation == 1:  # generation 3 (index 2) is about to start
            killer.arm(2)

    two = run_optimize(world, records, _settings("local:2"), after)
    assert killer.killed, "no worker was killed mid-generation"
    assert killer.rerun, "the killed worker's evaluations were not re-run elsewhere"
    assert _summary(two) == _summary(reference)


_SCHEDULER = """
import sys, time
from distributed import LocalCluster
cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                       dashboard_address="127.0.0.1:0")
print(cluster.scheduler_address, flush=True)
while True:
    time.sleep(1)
"""


def test_a_lost_scheduler_is_one_line_and_resume_continues(setting, tmp_path, monkeypatch) -> None:
    _, _, folder = setting
    monkeypatch.setattr(cluster_module, "CONNECT_TIMEOUT_S", 2.0)  # how long the client tries to reconnect
    scheduler = subprocess.Popen([sys.executable, "-c", _SCHEDULER], stdout=subprocess.PIPE,
                                 stderr=subprocess.DEVNULL, text=True, start_new_session=True)
    out, ckpt = tmp_path / "best.json", tmp_path / "best.json.ckpt.json"
    args = ["optimize", str(folder / "w.json"), "--history", str(folder / "h.jsonl"), "--population", "6",
            "--cost", "effort", "--seed", "3", "--out", str(out), "--json"]
    try:
        assert scheduler.stdout is not None
        address = scheduler.stdout.readline().strip()
        assert address.startswith("tcp://127.0.0.1:"), address

        def kill_after_two_generations() -> None:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                try:
                    if json.loads(ckpt.read_text())["ga"]["generation"] >= 2:
                        break
                except (OSError, ValueError, KeyError):
                    pass
                time.sleep(0.01)
            os.kill(scheduler.pid, signal.SIGKILL)

        threading.Thread(target=kill_after_two_generations, daemon=True).start()
        lost = CliRunner().invoke(main, [*args, "--generations", "100000", "--cluster", address])
    finally:
        if scheduler.poll() is None:
            os.kill(scheduler.pid, signal.SIGKILL)
        scheduler.wait()
    assert lost.exit_code == 6, lost.output
    assert lost.stderr.splitlines()[-1].startswith("elvira-pddl: error: lost the Dask scheduler at tcp://")
    assert "Traceback" not in lost.stderr and "--resume" in lost.stderr
    done = json.loads(ckpt.read_text())["ga"]["generation"]
    total = done + 2
    resumed = CliRunner().invoke(main, [*args, "--generations", str(total), "--workers", "1", "--resume"])
    straight = CliRunner().invoke(main, [*args, "--generations", str(total), "--workers", "1",
                                         "--out", str(tmp_path / "straight.json")])
    assert resumed.exit_code == 0 and straight.exit_code == 0, resumed.output + straight.output
    costs = [[g["best_cost"] for g in json.loads(r.stdout)["generations"]] for r in (resumed, straight)]
    assert len(costs[1]) == total and costs[0] == costs[1]


def test_cluster_option_errors_are_one_line(setting, tmp_path, monkeypatch) -> None:
    _, _, folder = setting
    monkeypatch.setattr(cluster_module, "CONNECT_TIMEOUT_S", 0.5)
    base = ["optimize", str(folder / "w.json"), "--history", str(folder / "h.jsonl"), "--generations", "1",
            "--out", str(tmp_path / "b.json")]
    runner = CliRunner()
    for extra, code, words in ((["--cluster", "host:8786"], 2, "tcp://HOST:PORT"),
                               (["--cluster", "local:0"], 2, "local:N"),
                               (["--cluster", "local:2", "--workers", "2"], 2, "--workers"),
                               (["--cluster", "tcp://127.0.0.1:9"], 6, "cannot reach the Dask scheduler")):
        result = runner.invoke(main, [*base, *extra])
        assert result.exit_code == code, (extra, result.output)
        assert result.stderr.count("\n") == 1 and words in result.stderr, result.stderr
    simulate = runner.invoke(main, ["simulate", "--cluster", "udp://x:1", "--out", str(tmp_path / "s")])
    assert simulate.exit_code == 2 and simulate.stderr.count("\n") == 1


_NO_DASK = """
import sys
from click.testing import CliRunner
from elvira_pddl.cli import main
result = CliRunner().invoke(main, sys.argv[1:])
assert result.exit_code == 0, result.output
import elvira_pddl.lifelong.simulation, elvira_pddl.cli.simulate, elvira_pddl.optimize.evaluator
print(sorted(m for m in sys.modules if m.split(".")[0] in ("dask", "distributed")))
"""


def test_without_cluster_nothing_of_dask_is_imported(setting, tmp_path) -> None:
    _, _, folder = setting
    done = subprocess.run([sys.executable, "-c", _NO_DASK, "optimize", str(folder / "w.json"), "--history",
                           str(folder / "h.jsonl"), "--generations", "1", "--population", "4", "--cost", "effort",
                           "--workers", "1", "--out", str(tmp_path / "b.json")],
                          capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]", done.stdout


_COMMUNITY = """
import hashlib, json
from elvira_pddl.generator import generate_world
from elvira_pddl.hierarchy.baselines import community_hierarchy
maps = community_hierarchy(generate_world(40, 3, n_boxes=1), 1).parent_maps()
print(len(maps), hashlib.sha256(json.dumps(maps, sort_keys=True).encode()).hexdigest())
"""


def test_the_community_baseline_is_the_same_in_every_interpreter() -> None:
    """Workers are other interpreters, with their own string hashing: what they build must not depend on it."""
    outputs = {subprocess.run([sys.executable, "-c", _COMMUNITY], capture_output=True, text=True, check=True,
                              env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "2")}
    assert len(outputs) == 1 and int(next(iter(outputs)).split()[0]) >= 2, outputs


SIMULATE = ["simulate", "--scenario", "small", "--seed", "2", "--hours", "0.1", "--population", "4", "--cost",
            "effort", "--quiet"]


def test_simulate_on_a_local_cluster_writes_the_same_rows(tmp_path) -> None:
    runner = CliRunner()
    pool = runner.invoke(main, [*SIMULATE, "--workers", "1", "--out", str(tmp_path / "pool")])
    dask = runner.invoke(main, [*SIMULATE, "--cluster", "local:1", "--out", str(tmp_path / "dask")])
    assert pool.exit_code == 0 and dask.exit_code == 0, pool.output + dask.output
    rows = (tmp_path / "pool" / "steps.csv").read_text()
    assert rows.count("\n") >= 5 and rows == (tmp_path / "dask" / "steps.csv").read_text()
