"""The Dask backend of the evaluator: the same jobs as the local pool, run by the workers of a Dask cluster.

How the workers keep their state (chosen by measurement, ``bench/dask_state.py``; see docs/distributed.md):
**worker plugins**. One ``StatePlugin`` per evaluator carries the fitness settings; on every worker (and on every
worker that joins later, a replacement for a killed one included) it keeps a ``jobs.WorkerState`` per worker
thread: the warm engine, the subproblem cache, the loaded contexts, for the whole run. Each fitness context is a
``ContextPlugin`` registered once (the scheduler hands it to every worker, present and future); a job is a plain
Dask task that names the two plugins and carries the pickled ``Job`` (the individual, and the plans already known
for its hierarchy), and returns the pickled outcome. So a generation sends only its individuals and gets back
their evaluations, and a task lost with a killed worker is simply re-run by Dask elsewhere, on a worker that
has (or rebuilds) the same state.

The scheduler going away, or an evaluation whose workers keep dying, is a ``ClusterError`` (one line, exit 6).
"""

from __future__ import annotations

import contextlib
import logging
import pickle
import threading
import uuid
from concurrent.futures import CancelledError
from typing import Any

import dask.config
from distributed import Client, Future, KilledWorker, LocalCluster, WorkerPlugin, get_worker
from distributed.comm.core import CommClosedError

from elvira_pddl.errors import ClusterError
from elvira_pddl.optimize.address import ClusterAddress
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.dispatch import Dispatcher
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.jobs import (
    KEEP_CONTEXTS,
    ContextPayload,
    Job,
    Outcome,
    WorkerState,
    context_payload,
)

#: Dask settings for a local cluster's processes: no statistical profiler, slower monitors (the defaults cost
#: 0.09 of a core with the cluster idle, these 0.02; see docs/distributed.md for a cluster's workers).
QUIET_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.system-monitor.interval": "2s",
                "distributed.worker.memory.monitor-interval": "2s", "distributed.admin.tick.interval": "200ms"}
CONNECT_TIMEOUT_S = 10.0
CLOSE_TIMEOUT_S = 10.0
#: What a lost scheduler looks like to the client.
_LOST = (CancelledError, CommClosedError, OSError, TimeoutError)


class StatePlugin(WorkerPlugin):
    """On each worker: one ``WorkerState`` per worker thread, made on its first job and kept."""

    def __init__(self, config: FitnessConfig) -> None:
        self.config = config

    def setup(self, worker: Any) -> None:
        self._threads = threading.local()

    def state(self) -> WorkerState:
        if not hasattr(self._threads, "state"):
            self._threads.state = WorkerState(self.config)
        state: WorkerState = self._threads.state
        return state

    def __getstate__(self) -> dict[str, Any]:
        return {"config": self.config}


class ContextPlugin(WorkerPlugin):
    """A fitness context (its pickled payload) held by every worker."""

    def __init__(self, payload: bytes) -> None:
        self.payload = payload

    def load(self) -> ContextPayload:
        payload: ContextPayload = pickle.loads(self.payload)
        return payload


def run_job(state: str, context: str, job: bytes) -> bytes:
    """The task every evaluation is: the job run by this worker thread's state; the pickled outcome."""
    plugins = get_worker().plugins
    if context not in plugins:  # the scheduler hands plugins to a worker before its first task
        raise ClusterError(f"worker {get_worker().address} has no context {context}")
    outcome = plugins[state].state().run(pickle.loads(job), plugins[context].load)  # type: ignore[attr-defined]
    return pickle.dumps(outcome, protocol=pickle.HIGHEST_PROTOCOL)


def _quiet_logs() -> None:
    """Silence Dask's loggers in this process: what goes wrong reaches the user as one ``ClusterError`` line."""
    for name in ["distributed", *logging.root.manager.loggerDict]:
        if name == "distributed" or name.startswith("distributed."):
            logging.getLogger(name).setLevel(logging.CRITICAL)


class _Pending:
    """A submitted evaluation; ``result`` unpickles its outcome and counts the bytes."""

    def __init__(self, owner: ClusterEvaluator, future: Future) -> None:
        self.owner, self.future = owner, future

    def result(self) -> Outcome:
        try:
            data: bytes = self.future.result()
        except KilledWorker as exc:
            raise ClusterError(f"an evaluation was lost with its worker too many times ({exc})") from None
        except _LOST as exc:
            if self.future.status == "error":  # the evaluation's own error, raised on the worker
                raise
            raise self.owner.lost(exc) from None
        with self.owner.lock:
            self.owner.bytes_received += len(data)
        outcome: Outcome = pickle.loads(data)
        return outcome


class ClusterEvaluator(Dispatcher):
    """Scores individuals and baselines on the workers of a Dask cluster (see the module docstring)."""

    def __init__(self, config: FitnessConfig, address: ClusterAddress, remember_plans: bool = True) -> None:
        super().__init__(config, remember_plans)
        self.address = address
        self.lock = threading.Lock()
        self.bytes_sent = self.bytes_received = self.context_bytes = 0
        self._cluster: LocalCluster | None = None
        _quiet_logs()
        try:
            if address.local_workers:
                with dask.config.set(QUIET_CONFIG):
                    self._cluster = LocalCluster(n_workers=address.local_workers, threads_per_worker=1,
                                                 processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                                 silence_logs=logging.CRITICAL)
                    self.client = Client(self._cluster, set_as_default=False)
            else:
                self.client = Client(address.scheduler, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except _LOST as exc:
            self._close_cluster()
            raise ClusterError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        tag = uuid.uuid4().hex[:12]
        self._state = f"elvira-state-{tag}"
        self._context = ""
        self._plugins: list[str] = []
        self._call(self.client.register_plugin, StatePlugin(config), name=self._state)

    def lost(self, exc: BaseException) -> ClusterError:
        """The error for a scheduler that went away."""
        return ClusterError(f"lost the Dask scheduler at {self.address} ({type(exc).__name__}); "
                            "the checkpoint lets --resume continue")

    def _call(self, function: Any, *args: Any, **kwargs: Any) -> Any:
        try:
            return function(*args, **kwargs)
        except _LOST as exc:
            raise self.lost(exc) from None

    def workers(self) -> int:
        """How many workers the scheduler has now."""
        return len(self._call(self.client.scheduler_info)["workers"])

    def _publish(self, context: FitnessContext) -> None:
        payload = pickle.dumps(context_payload(context), protocol=pickle.HIGHEST_PROTOCOL)
        name = f"{self._state.replace('state', 'context')}-{context.key}"
        self._call(self.client.register_plugin, ContextPlugin(payload), name=name)
        with self.lock:
            self.context_bytes += len(payload)
        self._context = name
        self._plugins.append(name)
        while len(self._plugins) > KEEP_CONTEXTS:
            self._unregister(self._plugins.pop(0))

    def _unregister(self, name: str) -> None:
        try:
            self.client.unregister_worker_plugin(name)
        except ValueError:  # a worker that joined after it was registered may not know it: nothing to undo
            pass
        except _LOST as exc:
            raise self.lost(exc) from None

    def _submit(self, job: Job) -> _Pending:
        data = pickle.dumps(job, protocol=pickle.HIGHEST_PROTOCOL)
        with self.lock:
            self.bytes_sent += len(data)
        future = self._call(self.client.submit, run_job, self._state, self._context, data, pure=False,
                            key=f"elvira-evaluation-{uuid.uuid4().hex}")
        return _Pending(self, future)

    def worker_pids(self) -> dict[str, int]:
        """Worker address -> process id (for fault tests)."""
        import os

        result: dict[str, int] = self._call(self.client.run, os.getpid)
        return result

    def _close_cluster(self) -> None:
        if self._cluster is not None:
            with contextlib.suppress(Exception):  # best effort: its processes die with this one anyway
                self._cluster.close(timeout=CLOSE_TIMEOUT_S)
            self._cluster = None

    def close(self, abandon: bool = False) -> None:
        """Drop this evaluator's plugins from a shared cluster, disconnect, stop a local cluster (the same when
        ``abandon``ing: a cluster's workers stop their jobs when the client goes)."""
        client = getattr(self, "client", None)
        if client is not None:
            if self._cluster is None and client.status == "running":
                for name in [*self._plugins, self._state]:
                    try:
                        client.unregister_worker_plugin(name)
                    except Exception:  # noqa: BLE001 - a scheduler that went away has nothing left to drop
                        break
            with contextlib.suppress(Exception):  # a scheduler that went away cannot be told goodbye
                client.close(timeout=CLOSE_TIMEOUT_S)
        self._close_cluster()
