"""The compiled in-process search over a ``SasTask`` (the ``_search`` C extension).

Two searches, both Fast Downward's lazy best-first search with the FF heuristic and its preferred operators
(an alternation of all successors and preferred successors, boosted by 1000 whenever the heuristic improves):

* ``Algorithm.WASTAR``: lazy weighted A* (``w = 3``) on action costs + 1, with reopening, as
  ``lazy_wastar([hff], preferred=[hff], w=3, cost_type=plusone)`` with ``hff = ff()`` on costs + 1;
* ``Algorithm.GREEDY``: lazy greedy best-first search on FF with unit costs, no reopening (lama-first without
  its landmark heuristic): coverage first, plan cost second.

``WASTAR`` races a blind uniform-cost search (Dijkstra on the real costs, goal test on expansion) against the
weighted A*, interleaved by counted work in equal shares; the blind search gives up at 4,096 states, which
bounds the race's cost at about 0.6 ms a call. When the weighted A* ends first, its plan and counters are those
Fast Downward's ``downward`` binary reports on the same task text (tests compare them); when the blind search
ends first, its plan is optimal (``SearchResult.optimal``), so never dearer than Fast Downward's. On small state
spaces where FF guides the weighted A* poorly (the benchmarks' 10-place problem: 789 FF evaluations against
1,341 blind expansions, each about a tenth of an FF evaluation's work) the blind search ends first; on HPWA's
subproblems it ends about a quarter of the races, within a few hundred expansions. Elsewhere the weighted A*
pays up to as much again (at most the blind search's 4,096 states). The work is counted, not timed, so the
result does not depend on the machine's load. ``exact=True`` runs Fast Downward's search alone (``GREEDY``
always runs alone).

The search runs without the GIL, stops at its deadline (read every 16 states on small tasks, at every state on
large ones) and at its state or memory cap with a status of its own, and answers Ctrl-C within 50 ms.

>>> from elvira_pddl.planner.sastask import SasOperator, SasTask
>>> task = SasTask(variables=(("a", "b", "c"),), initial=(0,), goal=((0, 2),),
...                operators=(SasOperator("ab", (), ((0, 0, 1),)), SasOperator("bc", (), ((0, 1, 2),))))
>>> result = search(task)
>>> result.status.value, [task.operators[i].name for i in result.plan], result.cost
('solved', ['ab', 'bc'], 2)
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass
from types import ModuleType

from elvira_pddl.errors import BadInput
from elvira_pddl.planner.sastask import SasTask

_search: ModuleType | None
try:
    from elvira_pddl.planner import _search  # type: ignore[attr-defined, no-redef]
except ImportError:  # not built (no C compiler at install time): engines fall back to Fast Downward
    _search = None


class Algorithm(str, enum.Enum):
    """Which search to run."""

    WASTAR = "wastar"
    GREEDY = "greedy"


class SearchStatus(str, enum.Enum):
    """Outcome of a search: a plan, proof that there is none, the deadline, the state/memory cap, or a failure."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"
    TIMEOUT = "timeout"
    LIMIT = "limit"
    ERROR = "error"


_STATUS = (SearchStatus.SOLVED, SearchStatus.UNSOLVABLE, SearchStatus.TIMEOUT, SearchStatus.LIMIT,
           SearchStatus.ERROR)
_ALGORITHM_CODE = {Algorithm.WASTAR: 0, Algorithm.GREEDY: 1}


@dataclass(frozen=True)
class SearchResult:
    """A search's status, plan (operator indices into ``task.operators``), its cost and the search's counters.

    ``cost`` is the sum of the plan's operator costs (1 each when the task does not use costs), None unless
    solved; ``states`` counts the states registered; ``search_time_s`` is the search's wall time. The counters
    are the weighted A*'s (or greedy search's); ``blind_expanded`` counts the raced blind search's expansions and
    ``optimal`` says that the blind search ended the race: the plan is optimal (or unsolvability proved).
    ``ff_work`` and ``blind_work`` are the work units each search spent (an FF evaluation counts the entries of
    the relaxation it may touch; a blind expansion a base plus a share per successor): a count that, unlike a
    time, does not depend on the machine's load.
    """

    status: SearchStatus
    plan: tuple[int, ...]
    cost: int | None
    expanded: int
    generated: int
    evaluated: int
    reopened: int
    dead_ends: int
    states: int
    search_time_s: float
    optimal: bool = False
    blind_expanded: int = 0
    ff_work: int = 0
    blind_work: int = 0

    @property
    def message(self) -> str:
        """A one-line reason for the statuses that need one."""
        return {
            SearchStatus.TIMEOUT: "time limit reached",
            SearchStatus.LIMIT: f"state or memory limit reached after {self.states} states",
            SearchStatus.ERROR: "the in-process search ran out of memory",
        }.get(self.status, "")


def available() -> bool:
    """Whether the compiled search is built (``pip install`` compiles it where a C compiler is found)."""
    return _search is not None


_COMPILED: dict[tuple[int, bool, tuple[int, ...]], tuple[object, object]] = {}
_COMPILED_SIZE = 256


def compiled(task: SasTask, timeout: float | None = None) -> object:
    """The task's operators compiled for search (successor generator, relaxation), cached.

    The cache is keyed by the identity of ``task.operators`` (it keeps the tuple alive, so identities stay
    unique), the cost flag and the domain sizes: tasks that share an operator tuple, such as the box domain's
    tasks on one component (``planner.sas``), share the compiled form. ``BadInput`` for out-of-range facts;
    ``TimeoutError`` once ``timeout`` seconds have passed (nothing is cached then).
    """
    if _search is None:
        raise RuntimeError("the compiled search (elvira_pddl.planner._search) is not built")
    domains = tuple(map(len, task.variables))
    key = (id(task.operators), task.use_costs, domains)
    hit = _COMPILED.get(key)
    if hit is not None and hit[0] is task.operators:
        return hit[1]
    try:
        native = _search.Task(domains, task.operators, task.use_costs, -1.0 if timeout is None else max(0.0, timeout))
    except (ValueError, TypeError) as exc:
        raise BadInput(f"SAS+ task: {exc}") from None
    if len(_COMPILED) >= _COMPILED_SIZE:
        _COMPILED.clear()
    _COMPILED[key] = (task.operators, native)
    return native


def search(task: SasTask, algorithm: Algorithm = Algorithm.WASTAR, *, weight: int = 3,
           timeout: float | None = None, max_states: int | None = None,
           max_memory_mb: float | None = None, exact: bool = False) -> SearchResult:
    """Search ``task`` from its initial state for its goal.

    ``timeout`` (seconds, None: none) covers compiling the task (when not cached) and the search, and is checked
    every 16 states (at every state on tasks above 2,048 operators); ``max_states`` caps the registered states and
    ``max_memory_mb`` the memory the search allocates (states, nodes, open lists; the raced blind search has its
    own quarter of it besides, and gives up when that is full): either ends the search with
    ``SearchStatus.LIMIT``. ``weight`` is A*'s heuristic weight (``WASTAR`` only). ``exact``: Fast Downward's
    search alone, without the race (see the module docstring). ``BadInput`` for a malformed task;
    ``KeyboardInterrupt`` propagates within 50 ms.
    """
    start = time.perf_counter()
    try:
        native = compiled(task, timeout)
    except TimeoutError:
        return SearchResult(SearchStatus.TIMEOUT, (), None, 0, 0, 0, 0, 0, 0, time.perf_counter() - start)
    remaining = None if timeout is None else max(0.0, timeout - (time.perf_counter() - start))
    return run(native, task.initial, task.goal, algorithm, weight=weight, timeout=remaining, max_states=max_states,
               max_memory_mb=max_memory_mb, exact=exact)


def run(native: object, initial: tuple[int, ...], goal: tuple[tuple[int, int], ...],
        algorithm: Algorithm = Algorithm.WASTAR, *, weight: int = 3, timeout: float | None = None,
        max_states: int | None = None, max_memory_mb: float | None = None, exact: bool = False) -> SearchResult:
    """``search`` on a task already compiled (``compiled``, ``box_task``), from ``initial`` for ``goal``; the
    ``timeout`` covers the search alone."""
    if weight < 0:
        raise BadInput(f"weight must be >= 0, not {weight}")
    try:
        raw = native.search(  # type: ignore[attr-defined]
            initial, goal, _ALGORITHM_CODE[Algorithm(algorithm)], weight,
            -1.0 if timeout is None else timeout,
            0 if max_states is None else max(1, int(max_states)),
            0 if max_memory_mb is None else max(1, int(max_memory_mb * 2**20)), exact)
    except (ValueError, TypeError) as exc:
        raise BadInput(f"SAS+ task: {exc}") from None
    (status, plan, cost, expanded, generated, evaluated, reopened, dead_ends, states, seconds, optimal, blind,
     ff_work, blind_work) = raw
    status = _STATUS[status]
    return SearchResult(status, tuple(plan), cost if status is SearchStatus.SOLVED else None, expanded, generated,
                        evaluated, reopened, dead_ends, states, seconds, bool(optimal), blind, ff_work, blind_work)


def box_task(locations: int, boxes: int, moves: tuple[int, ...], places: list[int], movable: list[int],
             manipulation_cost: int, impossible: bool, use_costs: bool = True, timeout: float = -1.0) -> object:
    """The box domain's task compiled from its numbers (``_search.box_task``; see ``planner.boxtask``):
    ``ValueError`` for out-of-range numbers, ``TimeoutError`` once ``timeout`` seconds (>= 0) have passed."""
    if _search is None:
        raise RuntimeError("the compiled search (elvira_pddl.planner._search) is not built")
    return _search.box_task(locations, boxes, moves, places, movable, manipulation_cost, impossible, use_costs,
                            timeout)
