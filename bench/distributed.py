"""Fitness evaluation on Dask against the local pool, side by side: throughput, overhead, bytes, scaling, a fault.

Every run is ``optimize`` on ``--world`` / ``--history`` with ``--cost effort`` and one seed, so every run does
exactly the same evaluations, and the runs are interleaved over ``--rounds`` rounds (medians reported):

- ``pool``: the local process pool of 2 workers; ``local:2`` and ``local:1``: a ``distributed.LocalCluster`` of 2
  and 1 worker processes.
- What is measured is the steady state, from the end of generation 1 (workers up, warm, context delivered) to
  the end of the last generation: the evaluations made, the wall time, and the CPU time of the whole process
  tree (this process with the GA, the Dask client and scheduler; the workers; the planner processes), read from
  /proc while the processes live. Throughput is evaluations per CPU second (the machine is shared, so wall
  figures are noisy; the wall ratios are printed with their spread too).
- Overhead per evaluation: the CPU time of the process tree that is not spent in the jobs (each job measures
  its own: its thread's and its planner processes' CPU time), per evaluation, ``local:2`` minus the pool: what
  Dask costs on top of the pool, in ms. (Total CPU differs also because each worker has its own subproblem
  cache, so how the jobs fall on the workers changes how much is planned.)
- Bytes per generation: the pickled jobs sent and outcomes received by the cluster evaluator (Dask adds its
  own small task messages); the context is sent once per worker and reported apart.
- Amdahl: the serial part is this process's own CPU time per generation on ``local:1`` (GA, client, scheduler),
  the parallel part the workers' and planners'; speed-up at 8, 32, 128 workers with and without the cap of the
  jobs one generation has.
- Fault run, in every round right after the clean ``local:2`` run: ``local:2`` with one worker killed (SIGKILL)
  while it has evaluations, during generation ``--fault-generation``: the same per-generation bests and final
  best as the clean runs, and its whole wall (and CPU) time against the clean run just before it.

    python bench/distributed.py --world problems/elvira-xl.json --history XL.jsonl --generations 5 --rounds 3
"""

from __future__ import annotations

import sys
from pathlib import Path

# this file is named like Dask's package: keep its folder off the import path
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import argparse
import os
import signal
import statistics
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import psutil

from elvira_pddl.hierarchy.ga.loop import GAConfig
from elvira_pddl.history import read_history
from elvira_pddl.optimize import run as optimize_run
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.run import OptimizeSettings, run_optimize
from elvira_pddl.world import World, load_world

CONFIGS = ("pool", "local:2", "local:1")
AMDAHL = (8, 32, 128)


def tree_cpu() -> tuple[float, float]:
    """CPU seconds of (the whole process tree, this process alone)."""
    me = psutil.Process()
    own = me.cpu_times()
    total = own.user + own.system + own.children_user + own.children_system
    for child in me.children(recursive=True):
        try:
            times = child.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += times.user + times.system + times.children_user + times.children_system
    return total, own.user + own.system


@dataclass
class Run:
    """One optimize run's figures (steady state: after generation 1)."""

    config: str
    bests: list[float] = field(default_factory=list)
    best: Any = None
    baselines: dict[str, float] = field(default_factory=dict)
    wall_s: float = 0.0
    steady_wall_s: float = 0.0
    steady_cpu_s: float = 0.0
    steady_own_cpu_s: float = 0.0
    steady_job_cpu_s: float = 0.0
    cpu_s: float = 0.0
    steady_jobs: int = 0
    steady_generations: int = 0
    bytes: int = 0
    context_bytes: int = 0
    workers: int = 0
    killed: int = 0

    @property
    def cpu_per_eval(self) -> float:
        return self.steady_cpu_s / self.steady_jobs

    @property
    def wall_per_eval(self) -> float:
        return self.steady_wall_s / self.steady_jobs

    @property
    def overhead_per_eval(self) -> float:
        """CPU seconds per evaluation spent outside the jobs (GA, engine, idle workers)."""
        return (self.steady_cpu_s - self.steady_job_cpu_s) / self.steady_jobs


class Probe:
    """Opens the evaluator for ``run_optimize`` (kept to read its counters) and marks the generations."""

    def __init__(self, run: Run, kill_generation: int | None) -> None:
        self.run, self.kill_generation = run, kill_generation
        self.evaluator: Any = None
        self.mark: tuple[float, float, float, int, int, float] | None = None

    def open(self, *args: Any, **kwargs: Any) -> Any:
        self.evaluator = OPEN(*args, **kwargs)
        return self.evaluator

    def _sent(self) -> int:
        return getattr(self.evaluator, "bytes_sent", 0) + getattr(self.evaluator, "bytes_received", 0)

    def after(self, record: Any, _baselines: Any) -> None:
        total, own = tree_cpu()
        now = time.perf_counter()
        self.run.bests.append(record.best_cost)
        if record.generation == 0:
            self.mark = (now, total, own, self.evaluator.jobs, self._sent(), self.evaluator.job_cpu_s)
        elif self.mark is not None:
            wall, cpu, own_cpu, jobs, sent, job_cpu = self.mark
            self.run.steady_job_cpu_s = self.evaluator.job_cpu_s - job_cpu
            self.run.steady_wall_s, self.run.steady_cpu_s = now - wall, total - cpu
            self.run.steady_own_cpu_s, self.run.steady_jobs = own - own_cpu, self.evaluator.jobs - jobs
            self.run.steady_generations, self.run.bytes = record.generation, self._sent() - sent
        if self.kill_generation is not None and record.generation == self.kill_generation - 2:
            threading.Thread(target=self._kill, daemon=True).start()

    def _kill(self) -> None:
        """SIGKILL the first worker seen with an evaluation assigned."""
        client = self.evaluator.client
        pids = self.evaluator.worker_pids()
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline:
            for address, keys in client.processing().items():
                if keys and address in pids:
                    os.kill(pids[address], signal.SIGKILL)
                    self.run.killed = len(keys)
                    return
            time.sleep(0.005)


OPEN = optimize_run.open_evaluator


def one_run(world: World, records: list, args: argparse.Namespace, config: str,
            kill_generation: int | None = None) -> Run:
    run = Run(config)
    probe = Probe(run, kill_generation)
    optimize_run.open_evaluator = probe.open  # type: ignore[assignment]
    try:
        settings = OptimizeSettings(
            generations=args.generations, seed=args.seed, ga=GAConfig(population_size=args.population),
            fitness=FitnessConfig(cost="effort"), workers=2 if config == "pool" else None,
            cluster=None if config == "pool" else config)
        start, cpu = time.perf_counter(), tree_cpu()[0]
        result = run_optimize(world, records, settings, probe.after)
        run.wall_s, run.cpu_s = time.perf_counter() - start, tree_cpu()[0] - cpu
    finally:
        optimize_run.open_evaluator = OPEN  # type: ignore[assignment]
    run.best = result.best_individual.to_obj()
    run.baselines = {name: evaluation.cost for name, evaluation in result.baselines.items()}
    run.context_bytes = getattr(probe.evaluator, "context_bytes", 0)
    run.workers = 2 if config == "pool" else int(config.split(":")[1])
    print(f"  {config:8} {'killed ' + str(run.killed) + ' in flight ' if kill_generation else ''}"
          f"wall {run.wall_s:6.1f} s, CPU {run.cpu_s:5.1f} s; steady: {run.steady_jobs} evaluations in "
          f"{run.steady_wall_s:.1f} s wall, {run.steady_cpu_s:.1f} s CPU ({run.steady_job_cpu_s:.1f} s in jobs, "
          f"{run.steady_own_cpu_s:.2f} s in this process), "
          f"{run.bytes / max(1, run.steady_generations):,.0f} B/generation", flush=True)
    return run


def amdahl(serial: float, parallel: float, workers: int, cap: float | None = None) -> float:
    """Speed-up over one worker of a generation with ``serial`` + ``parallel`` seconds of work."""
    used = workers if cap is None else min(workers, cap)
    return (serial + parallel) / (serial + parallel / used)


def spread(values: list[float]) -> str:
    return f"{statistics.median(values):.3f} ({min(values):.3f}-{max(values):.3f})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", required=True)
    ap.add_argument("--history", required=True)
    ap.add_argument("--generations", type=int, default=5)
    ap.add_argument("--population", type=int, default=15)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--fault-generation", type=int, default=3)
    args = ap.parse_args()
    world = load_world(args.world)
    records = read_history(args.history).records
    print(f"{args.world}: {len(world.places)} places; {args.history}: {len(records)} records; "
          f"{args.generations} generations of {args.population}, --cost effort, seed {args.seed}", flush=True)
    runs: dict[str, list[Run]] = {c: [] for c in CONFIGS}
    faults: list[Run] = []
    for r in range(args.rounds):
        print(f"round {r + 1}", flush=True)
        for config in CONFIGS[r % 3:] + CONFIGS[:r % 3]:
            runs[config].append(one_run(world, records, args, config))
            if config == "local:2":
                faults.append(one_run(world, records, args, config, kill_generation=args.fault_generation))

    reference = runs["pool"][0]
    same = all(run.bests == reference.bests and run.best == reference.best and run.baselines == reference.baselines
               for rs in runs.values() for run in rs)
    fault_same = all(f.bests == reference.bests and f.best == reference.best and f.killed > 0 for f in faults)

    def med(config: str, key: str) -> float:
        return statistics.median(getattr(run, key) for run in runs[config])

    cpu_ratio = med("pool", "cpu_per_eval") / med("local:2", "cpu_per_eval")
    wall_ratios = [p.wall_per_eval / d.wall_per_eval for p, d in zip(runs["pool"], runs["local:2"])]
    scaling = [one.wall_per_eval / two.wall_per_eval for one, two in zip(runs["local:1"], runs["local:2"])]
    overhead_ms = 1000 * (med("local:2", "overhead_per_eval") - med("pool", "overhead_per_eval"))
    gens = reference.steady_generations
    bytes_per_gen = med("local:2", "bytes") / gens
    jobs_per_gen = med("local:1", "steady_jobs") / gens
    serial = med("local:1", "steady_own_cpu_s") / gens
    parallel = (med("local:1", "steady_cpu_s") - med("local:1", "steady_own_cpu_s")) / gens
    fault_walls = [f.wall_s / clean.wall_s for f, clean in zip(faults, runs["local:2"])]
    fault_cpus = [f.cpu_s / clean.cpu_s for f, clean in zip(faults, runs["local:2"])]
    fault_wall = statistics.median(fault_walls)

    print(f"per-generation bests {[round(b, 6) for b in reference.bests]}, baselines {reference.baselines}")
    print(f"same bests, best hierarchy and baselines on pool, local:2, local:1 in every round: {same}")
    print(f"CPU per evaluation: pool {1000 * med('pool', 'cpu_per_eval'):.1f} ms, local:2 "
          f"{1000 * med('local:2', 'cpu_per_eval'):.1f} ms, local:1 {1000 * med('local:1', 'cpu_per_eval'):.1f} ms;"
          f" throughput local:2 / pool (per CPU second) {cpu_ratio:.3f}, per wall second {spread(wall_ratios)}")
    print(f"CPU outside the jobs per evaluation: pool {1000 * med('pool', 'overhead_per_eval'):.1f} ms, local:2 "
          f"{1000 * med('local:2', 'overhead_per_eval'):.1f} ms, local:1 "
          f"{1000 * med('local:1', 'overhead_per_eval'):.1f} ms")
    print(f"scaling local:1 -> local:2 (per wall second) {spread(scaling)}")
    print(f"bytes: {bytes_per_gen:,.0f} per generation ({bytes_per_gen / jobs_per_gen:,.0f} per evaluation, "
          f"{jobs_per_gen:.1f} evaluations per generation); context {reference_context(runs):,} B once per worker")
    print(f"Amdahl: serial {1000 * serial:.0f} ms/generation (this process), parallel {parallel:.2f} s/generation "
          f"(serial fraction {serial / (serial + parallel):.4f})")
    for n in AMDAHL:
        print(f"  {n:4d} workers: speed-up {amdahl(serial, parallel, n):6.1f} (capped by {jobs_per_gen:.1f} jobs per "
              f"generation: {amdahl(serial, parallel, n, jobs_per_gen):.1f})")
    print(f"fault: {[f.killed for f in faults]} evaluations in flight on the killed worker in generation "
          f"{args.fault_generation}; same bests: {fault_same}; wall {spread(fault_walls)}x, CPU "
          f"{spread(fault_cpus)}x the clean local:2 run before it")
    print(f"RESULT throughput_ratio={cpu_ratio:.3f} scaling_1_to_2={statistics.median(scaling):.3f} "
          f"overhead_ms_per_eval={overhead_ms:.1f} bytes_per_gen={bytes_per_gen:.0f} "
          f"fault_same_best={int(fault_same)} fault_wall_ratio={fault_wall:.2f} same_runs={int(same)} "
          + " ".join(f"amdahl_{n}={amdahl(serial, parallel, n):.1f}" for n in AMDAHL))
    return 0 if same and fault_same else 1


def reference_context(runs: dict[str, list[Run]]) -> int:
    return runs["local:2"][0].context_bytes


if __name__ == "__main__":
    sys.exit(main())
