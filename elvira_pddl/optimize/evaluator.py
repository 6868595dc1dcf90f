"""The one evaluator interface of the optimizers, and the choice of its backend.

The GA (``optimize.run``) and the life-long loops see only ``Evaluator``: set a fitness context, evaluate
individuals and baselines, close. ``open_evaluator`` picks the backend: the local process pool
(``optimize.pool``) or, with a cluster address, a Dask cluster (``optimize.cluster``, imported only then, so that
nothing of Dask is loaded without ``--cluster``). Both give the same evaluations (with the ``effort`` cost, to
the bit) and so the same runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, Self

from elvira_pddl.errors import UsageError
from elvira_pddl.hierarchy.ga.records import Evaluation
from elvira_pddl.optimize.address import ClusterAddress
from elvira_pddl.optimize.context import FitnessContext
from elvira_pddl.optimize.fitness import FitnessConfig
from elvira_pddl.optimize.jobs import Scored


class Evaluator(Protocol):
    """Scores GA individuals and named baselines against the current fitness context."""

    def set_context(self, context: FitnessContext) -> None:
        """Score from now on against ``context`` (a context with the key of the current one changes nothing)."""

    def evaluate(self, items: Sequence[Scored]) -> list[Evaluation]:
        """One evaluation per item, in order; safe to call from several threads."""
        ...

    def remeasure(self, items: Sequence[Scored]) -> list[Evaluation]:
        """A new measurement of each item (nothing cached or memoised is reused), in order."""
        ...

    def remeasure_pairs(self, pairs: Sequence[tuple[Scored, Scored]]) -> list[tuple[Evaluation, Evaluation]]:
        """A new measurement of each pair, in order, its two items measured task by task in one job."""
        ...

    def close(self, abandon: bool = False) -> None:
        """Release the workers (and a local cluster's processes); ``abandon``: without waiting for jobs."""

    def __enter__(self) -> Self: ...

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None: ...


def open_evaluator(config: FitnessConfig, workers: int = 1, cluster: ClusterAddress | str | None = None,
                   remember_plans: bool = True) -> Evaluator:
    """The local pool of ``workers`` processes, or the Dask cluster at
    ``cluster`` (``ClusterError`` when it cannot be reached). ``remember_plans=False`` for a caller that never
    changes its context (see ``optimize.dispatch``)."""
    if cluster is None:
        from elvira_pddl.optimize.pool import EvaluationPool

        return EvaluationPool(config, workers, remember_plans)
    address = cluster if isinstance(cluster, ClusterAddress) else ClusterAddress.parse(cluster)
    try:
        from elvira_pddl.optimize.cluster import ClusterEvaluator
    except ImportError as exc:
        if exc.name not in ("dask", "distributed"):
            raise
        raise UsageError(f"--cluster needs Dask ({exc.name} is not installed): "
                         "pip install 'elvira-pddl[distributed]'") from None
    return ClusterEvaluator(config, address, remember_plans)
