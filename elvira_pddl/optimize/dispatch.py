"""The half of an evaluator that every backend shares: what to send, what to reuse, what to wait for.

A backend (the local process pool, a Dask cluster) says only how a context reaches its workers (``_publish``)
and how a job is run (``_submit``, returning something with a ``result()``); ``Dispatcher`` does the rest.

A hierarchy is identified by its decoded levels (which node goes to which cluster, level by level): distinct
individuals often decode to the same AH-graph (e.g. every one-seed chromosome makes one cluster of everything).
The **plan memo** keeps, per hierarchy, the HPWA plan of each task for the context's ``plan_key`` (the scene,
and the cost model when the planner plans on learned driving times); the plans do not depend on the task
frequencies, so when only those change a known hierarchy is re-scored from its plans, by a worker, without
planning. Scores are reused as they are within one context. Planning times travel with the plans, so a
re-scored hierarchy keeps the planning time it was measured with. A caller that keeps one context for good
(``optimize``) says ``remember_plans=False``, and the workers send back evaluations only.

``remeasure`` measures items again from scratch (no cache, no memo), for the GA's honest selection
(``hierarchy.ga.remeasure``). With ``FitnessConfig.cap_factor`` every job carries a cost cap: that factor times
the best cost of the context so far (``HierarchyEvaluator.evaluate`` stops there).

``evaluate`` may be called from several threads at once (the life-long run's two GAs): a hierarchy that another
call is already scoring is waited for, not scored twice.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Hashable, Sequence
from typing import Protocol, Self

from elvira_pddl.hierarchy.ga.decode import decode_hierarchy
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.jobs import Baseline, Job, Outcome, Plans, Scored

MEMO_LIMIT = 5000  # hierarchies whose plans are kept


class Pending(Protocol):
    """A job on its way: ``result()`` waits for its outcome (or raises the job's error)."""

    def result(self) -> Outcome: ...


class Dispatcher:
    """Scores individuals and baselines of the current context through a backend's ``_publish``/``_submit``."""

    def __init__(self, config: FitnessConfig, remember_plans: bool = True) -> None:
        self.config = config
        self.remember_plans = remember_plans
        self.context: FitnessContext | None = None
        self._plans: dict[Hashable, Plans] = {}
        self._scores: dict[Hashable, Evaluation] = {}
        self._running: dict[Hashable, Pending] = {}
        self._lock = threading.Lock()
        self.jobs = self.reused = 0  # jobs run; items answered without a job
        self.job_cpu_s = 0.0  # CPU seconds the jobs took on the workers (planner processes included)

    # ----------------------------------------------------------------- the backend's part
    def _publish(self, context: FitnessContext) -> None:
        """Make ``context`` available to the workers (every job of the previous one has finished)."""
        raise NotImplementedError

    def _submit(self, job: Job) -> Pending:
        """Start ``job`` on a worker."""
        raise NotImplementedError

    def close(self, abandon: bool = False) -> None:
        """Release the workers (``abandon``: an error or a signal is unwinding the run; do not wait for jobs)."""

    # ----------------------------------------------------------------- shared
    def set_context(self, context: FitnessContext) -> None:
        """Score from now on against ``context`` (published once to the workers)."""
        if self.context is not None and context.key == self.context.key:
            return
        self._publish(context)
        if self.context is None or context.plan_key != self.context.plan_key or len(self._plans) > MEMO_LIMIT:
            self._plans.clear()
        self._scores.clear()
        self.context = context

    def _identity(self, item: Scored) -> Hashable:
        """What the evaluation depends on besides the context: the decoded levels, or the baseline."""
        assert self.context is not None
        if isinstance(item, Baseline):
            return item
        return tuple(level.owner for level in decode_hierarchy(item, self.context.ground).levels[1:])

    def evaluate(self, items: Sequence[Scored]) -> list[Evaluation]:
        """One evaluation per item, in order (see the module docstring)."""
        assert self.context is not None, "set a context first"
        ids = [self._identity(item) for item in items]
        waiting: dict[Hashable, Pending] = {}
        submitted = 0
        with self._lock:
            for i, item in zip(ids, items):
                if i in self._scores or i in waiting:
                    continue
                if i not in self._running:
                    self._running[i] = self._submit(Job(self.context.key, item, self._plans.get(i, {}),
                                                             self.remember_plans, cap=self._cap()))
                    submitted += 1
                waiting[i] = self._running[i]
            self.jobs += submitted
            self.reused += len(items) - submitted
        try:
            for i, pending in waiting.items():
                evaluation, plans, cpu_s, _ = pending.result()
                with self._lock:
                    self._scores[i], self._plans[i] = evaluation, plans
                    self.job_cpu_s += cpu_s
                    self._running.pop(i, None)
        finally:
            with self._lock:  # a job that failed is not waited for again
                for i in waiting:
                    if i not in self._scores:
                        self._running.pop(i, None)
        return [self._scores[i] for i in ids]

    def remeasure(self, items: Sequence[Scored]) -> list[Evaluation]:
        """A new measurement of each item, in order: planned again with an empty subproblem cache and no known
        plans, in parallel; nothing is reused and the results are not kept as the items' scores."""
        return [evaluation for evaluation, _ in self._fresh([(item, None) for item in items])]

    def remeasure_pairs(self, pairs: Sequence[tuple[Scored, Scored]]) -> list[tuple[Evaluation, Evaluation]]:
        """A new measurement of each pair, in order, like ``remeasure``; the two items of a pair are measured in
        one job, task by task (``HierarchyEvaluator.evaluate_together``), so that they are compared under the
        same load; the pairs run in parallel."""
        measured = self._fresh(list(pairs))
        return [(evaluation, beside) for evaluation, beside in measured if beside is not None]

    def _fresh(self, items: Sequence[tuple[Scored, Scored | None]]) -> list[tuple[Evaluation, Evaluation | None]]:
        """One fresh job per item (with the one to measure beside it, if any), in parallel; their evaluations."""
        assert self.context is not None, "set a context first"
        with self._lock:
            cap = self._cap()
            pending = [self._submit(Job(self.context.key, item, {}, False, fresh=True, cap=cap, beside=beside))
                       for item, beside in items]
            self.jobs += len(items)
        outcomes = [p.result() for p in pending]
        with self._lock:
            self.job_cpu_s += sum(cpu_s for _, _, cpu_s, _ in outcomes)
        return [(evaluation, beside) for evaluation, _, _, beside in outcomes]

    def _cap(self) -> float | None:
        """``cap_factor`` times the best cost scored in this context so far (None: no cap yet, or none wanted)."""
        if self.config.cap_factor is None:
            return None
        costs = [ev.cost for ev in self._scores.values() if not ev.extra.get("capped") and math.isfinite(ev.cost)]
        return self.config.cap_factor * min(costs) if costs else None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        self.close(abandon=exc_type is not None)
