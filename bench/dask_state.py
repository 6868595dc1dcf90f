"""How workers keep state on Dask: a worker plugin, scattered futures or actors, measured side by side.

Each mechanism holds a context of ``--context-kb`` kilobytes on every worker of a ``LocalCluster`` of
``--workers`` processes (one thread each) and answers jobs that carry ``--job-kb`` kilobytes (an individual)
and do no work, so what is measured is the engine's own cost:

- ``plugin``: the context is a ``WorkerPlugin`` registered once (the scheduler hands it to every worker, and to
  every worker that joins later); a job is a plain task that names the context;
- ``scatter``: the context is scattered once to every worker (``broadcast=True``); a job is a task that takes
  the scattered future as an argument;
- ``actor``: one actor per worker holds the context; a job is a method call on an actor (round robin).

Per mechanism: the wall time per job of a batch of ``--jobs`` submitted at once (median of ``--rounds``), the
round trip of one job at a time, and the client's CPU time per job. Then the fault test: ``--fault-jobs`` jobs of
0.3 s each, one worker killed (SIGKILL) 0.15 s in: does every job still return its answer? It is run on the
``--workers`` cluster and on one worker (where the killed worker is the only one).

    python bench/dask_state.py --workers 2 --jobs 200 --rounds 5
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import threading
import time
from typing import Any

from distributed import Client, LocalCluster, WorkerPlugin, get_worker

PLUGIN = "bench-state"


class StatePlugin(WorkerPlugin):
    """Holds the context on the worker."""

    def __init__(self, payload: bytes) -> None:
        self.payload = payload

    def setup(self, worker: Any) -> None:
        self.worker = worker


def plugin_job(job: bytes, delay: float) -> int:
    plugin = get_worker().plugins[PLUGIN]
    time.sleep(delay)
    return len(plugin.payload) + len(job)  # type: ignore[attr-defined]


def scatter_job(context: bytes, job: bytes, delay: float) -> int:
    time.sleep(delay)
    return len(context) + len(job)


class StateActor:
    def __init__(self, payload: bytes) -> None:
        self.payload = payload

    def run(self, job: bytes, delay: float) -> int:
        time.sleep(delay)
        return len(self.payload) + len(job)


class Mechanism:
    """One way of keeping the context on the workers."""

    def __init__(self, name: str, client: Client, context: bytes) -> None:
        self.name, self.client, self.context = name, client, context
        workers = sorted(client.scheduler_info()["workers"])
        if name == "plugin":
            client.register_plugin(StatePlugin(context), name=PLUGIN)
        elif name == "scatter":
            self.future = client.scatter(context, broadcast=True, hash=False)
        else:
            self.actors = [client.submit(StateActor, context, actor=True, workers=[w], pure=False).result()
                           for w in workers]
        self.calls = 0

    def submit(self, job: bytes, delay: float = 0.0) -> Any:
        if self.name == "plugin":
            return self.client.submit(plugin_job, job, delay, pure=False)
        if self.name == "scatter":
            return self.client.submit(scatter_job, self.future, job, delay, pure=False)
        self.calls += 1
        return self.actors[self.calls % len(self.actors)].run(job, delay)


def timed(mechanism: Mechanism, jobs: list[bytes]) -> tuple[float, float]:
    """Wall and client CPU seconds for the whole batch."""
    wall, cpu = time.perf_counter(), time.process_time()
    futures = [mechanism.submit(job) for job in jobs]
    for future in futures:
        future.result()
    return time.perf_counter() - wall, time.process_time() - cpu


def round_trip(mechanism: Mechanism, job: bytes, n: int) -> float:
    start = time.perf_counter()
    for _ in range(n):
        mechanism.submit(job).result()
    return (time.perf_counter() - start) / n


def fault(name: str, workers: int, context: bytes, jobs: int) -> str:
    """Every answer back after one worker is killed mid-batch? 'ok' or the error."""
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        mechanism = Mechanism(name, client, context)
        pids = client.run(os.getpid)
        victim = pids[min(pids)]
        futures = [mechanism.submit(b"x" * 100, 0.3) for _ in range(jobs)]
        threading.Timer(0.15, os.kill, (victim, signal.SIGKILL)).start()
        try:
            answers = [f.result(timeout=60) for f in futures]
        except Exception as exc:  # noqa: BLE001 - the outcome is what is measured
            return f"failed ({type(exc).__name__})"
        return "ok" if answers == [len(context) + 100] * jobs else "wrong answers"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--jobs", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--context-kb", type=int, default=600)
    ap.add_argument("--job-kb", type=int, default=4)
    ap.add_argument("--fault-jobs", type=int, default=8)
    args = ap.parse_args()
    context = os.urandom(args.context_kb * 1024)
    job = os.urandom(args.job_kb * 1024)
    names = ("plugin", "scatter", "actor")
    results: dict[str, dict[str, float]] = {}
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        mechanisms = {name: Mechanism(name, client, context) for name in names}
        for mechanism in mechanisms.values():  # warm up
            timed(mechanism, [job] * 20)
        batch: dict[str, list[tuple[float, float]]] = {name: [] for name in names}
        for r in range(args.rounds):
            for name in names[r % 3:] + names[:r % 3]:
                batch[name].append(timed(mechanisms[name], [job] * args.jobs))
        for name in names:
            results[name] = {
                "batch_ms": 1000 * statistics.median(w for w, _ in batch[name]) / args.jobs,
                "client_cpu_ms": 1000 * statistics.median(c for _, c in batch[name]) / args.jobs,
                "round_trip_ms": 1000 * round_trip(mechanisms[name], job, 50),
            }
    for name in names:
        results[name]["fault"] = 0.0
        outcome = fault(name, args.workers, context, args.fault_jobs)
        alone = fault(name, 1, context, args.fault_jobs)
        print(f"{name:8} batch {results[name]['batch_ms']:.2f} ms/job  client CPU "
              f"{results[name]['client_cpu_ms']:.2f} ms/job  round trip {results[name]['round_trip_ms']:.2f} ms"
              f"  kill one of {args.workers}: {outcome}  kill the only worker: {alone}", flush=True)
        results[name]["fault"] = float(outcome == "ok") + float(alone == "ok")
    print("RESULT " + " ".join(f"{name}_ms={results[name]['batch_ms']:.2f} {name}_faults_survived="
                               f"{int(results[name]['fault'])}" for name in names))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
