"""A cache of solved subproblems: identical subproblems are planned once.

Entries are keyed by the engine's identity (its name and search configuration) and the problem's whole content
(places, edges, boxes, robot, goal). By default the cache is emptied when the world version changes; with
``keep_across_versions`` it is not: a subproblem that a world change did not touch stays solved (a changed
subproblem has another key), which is what the life-long optimizer wants across world versions.
"""

from __future__ import annotations

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.planner.base import Engine, PlanResult, PlanStatus


def engine_key(engine: Engine) -> str:
    """What distinguishes one engine's answers from another's: name and search configuration (an engine's
    ``cache_key`` when it has one, else its ``search``)."""
    return f"{engine.name}:{getattr(engine, 'cache_key', getattr(engine, 'search', ''))}"


class SubproblemCache:
    """Maps (engine, problem content) to the planner's result; cleared when the world version changes unless
    ``keep_across_versions``."""

    def __init__(self, max_entries: int = 100_000, keep_across_versions: bool = False) -> None:
        self._entries: dict[tuple, PlanResult] = {}
        self.world_version: int | None = None
        self.max_entries = max_entries
        self.keep_across_versions = keep_across_versions
        self.hits = 0
        self.misses = 0

    def _key(self, engine: str, problem: PlanningProblem) -> tuple:
        return (engine, problem.key())

    def check_version(self, world_version: int) -> None:
        """Drop everything when the world has changed since the entries were stored (unless kept across versions)."""
        if self.world_version != world_version and not self.keep_across_versions:
            self._entries.clear()
        self.world_version = world_version

    def get(self, engine: str, problem: PlanningProblem) -> PlanResult | None:
        result = self._entries.get(self._key(engine, problem))
        if result is None:
            self.misses += 1
        else:
            self.hits += 1
        return result

    def put(self, engine: str, problem: PlanningProblem, result: PlanResult) -> None:
        """Store a definite answer (solved or unsolvable); timeouts and errors are not cached."""
        if result.status not in (PlanStatus.SOLVED, PlanStatus.UNSOLVABLE):
            return
        if len(self._entries) >= self.max_entries:
            self._entries.clear()
        self._entries[self._key(engine, problem)] = result

    def __len__(self) -> int:
        return len(self._entries)
