"""The local backend of the evaluator: worker processes on this machine (``Dispatcher`` does the rest).

``optimize`` uses it with one context for the whole run; the life-long run sets a new context at every optimizer
step and both of its GA variants submit to the same pool, so their jobs share the cores.

A new context is written once to an anonymous in-memory file (its pickled payload; ``fileio.AnonymousFile``,
which no kill can leave behind); each job names its context and a worker loads the file, through
``/proc/PID/fd/N``, the first time it meets that name. So a context change costs one small file, not new processes, and
every worker keeps its state (``jobs.WorkerState``: warm engine, subproblem cache kept across world versions)
for the whole run. With ``workers=1`` the jobs run in this process, on the same code.

The workers are forked when the pool is made, before the caller starts any thread; the kernel kills a worker
whose parent dies (``lifetime.die_with_parent``), and an error or a signal unwinding the run kills them at once.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
from concurrent.futures import Future, ProcessPoolExecutor

from elvira_pddl.fileio import AnonymousFile
from elvira_pddl.lifetime import die_with_parent
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.dispatch import Dispatcher
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.jobs import ContextPayload, Job, Outcome, WorkerState, context_payload

_WORKER: WorkerState | None = None


def _init(config: FitnessConfig, parent: int) -> None:
    global _WORKER
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(parent)
    _WORKER = WorkerState(config)


def _ready() -> bool:
    return _WORKER is not None


def _read(path: str) -> ContextPayload:
    with open(path, "rb") as handle:
        payload: ContextPayload = pickle.load(handle)
    return payload


def _run(path: str, job: Job) -> Outcome:
    assert _WORKER is not None
    return _WORKER.run(job, lambda: _read(path))


class EvaluationPool(Dispatcher):
    """Scores individuals and baselines of the current context on ``workers`` processes (1: in this process)."""

    def __init__(self, config: FitnessConfig, workers: int = 2, remember_plans: bool = True) -> None:
        super().__init__(config, remember_plans)
        self._local: WorkerState | None = None
        self._executor: ProcessPoolExecutor | None = None
        if workers <= 1:
            self._local = WorkerState(config)
        else:
            self._executor = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                                 initializer=_init, initargs=(config, os.getpid()))
            self._executor.submit(_ready).result()
        self._file: AnonymousFile | None = None

    @property
    def _path(self) -> str:
        assert self._file is not None, "set a context first"
        return self._file.path

    def _publish(self, context: FitnessContext) -> None:
        previous, self._file = self._file, AnonymousFile(pickle.dumps(context_payload(context)))
        if previous is not None:  # every job of the previous context has finished
            previous.close()

    def _submit(self, job: Job) -> Future[Outcome]:
        if self._executor is not None:
            return self._executor.submit(_run, self._path, job)
        assert self._local is not None
        future: Future[Outcome] = Future()
        try:
            path = self._path
            future.set_result(self._local.run(job, lambda: _read(path)))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future, as a process would
            future.set_exception(exc)
        return future

    def close(self, abandon: bool = False) -> None:
        """Stop the workers and drop the context file; with ``abandon`` (an error or a signal is unwinding the run)
        the workers are killed at once instead of finishing their jobs."""
        if self._executor is not None:
            if abandon:
                for process in list(getattr(self._executor, "_processes", {}).values()):
                    process.kill()
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None
        if self._file is not None:
            self._file.close()
            self._file = None
