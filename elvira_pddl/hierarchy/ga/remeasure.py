"""Honest selection under noisy fitness: the elite is measured again before it can be the run's best.

A measured planning time is noisy, and the minimum over many noisy measurements is biased low (the winner's
curse): an individual that was merely measured at a lucky moment would win the run. So when the GA is told to
(``GAConfig.remeasure`` > 0), the individuals at the head of each generation are measured again until each has
``1 + remeasure`` measurements; an individual's cost is then the median of its measurements, and only such
confirmed individuals can become the run's best. ``median_evaluation`` is that aggregate.

The confirmed individual that looks best is still the minimum over many medians, so still picked partly for
luck. It becomes the run's best only by its *verdict*: ``1 + remeasure`` further measurements made after it was
picked, alternating in one batch with as many of the run's best (or, given ``remeasure_pairs``, each made
together with one of the best, task by task), whose median (those alone) must beat the best's median among
them: both under the same load, which may drift over a run (``GeneticOptimizer._verdict``).
An individual judged once keeps its verdict (it does not get measured again each time its luck makes it look
best) and faces the best's own verdict if it challenges again. A verdict that won is itself the lowest of
the verdicts compared, so the cost the run reports for its best is measured once more, ``1 + remeasure`` times
after it won: no measurement the best was chosen by is in the cost reported for it.
"""

from __future__ import annotations

from collections.abc import Sequence

from elvira_pddl.hierarchy.ga.records import Evaluation


def median_evaluation(measurements: Sequence[Evaluation]) -> Evaluation:
    """The measurement with the median cost (the higher of the two middle ones for an even count: a lucky
    measurement must be outvoted, not kept), with every measured cost in ``extra["measurements"]``; a single
    measurement is returned unchanged."""
    if len(measurements) == 1:
        return measurements[0]
    ranked = sorted(measurements, key=lambda ev: ev.rank_cost)
    middle = ranked[len(ranked) // 2]
    extra = dict(middle.extra)
    extra["measurements"] = [ev.cost for ev in measurements]
    return Evaluation(middle.cost, middle.planning_s, middle.execution_s, extra)
