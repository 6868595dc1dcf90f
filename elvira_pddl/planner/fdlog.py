"""Statistics from Fast Downward's search log (the ``downward`` binary's standard output)."""

from __future__ import annotations

import re
from dataclasses import dataclass

#: ``downward`` exit codes (Fast Downward's driver/returncodes.py)
EXIT_SUCCESS = 0
EXIT_PLAN_FOUND_CODES = (0, 1, 2, 3)
EXIT_UNSOLVABLE = 11
EXIT_UNSOLVED_INCOMPLETE = 12
EXIT_OUT_OF_MEMORY = 22
EXIT_OUT_OF_TIME = 23
EXIT_OUT_OF_MEMORY_AND_TIME = 24
#: the search configuration (``--search``) could not be parsed or is not supported
EXIT_SEARCH_INPUT_ERROR = 33
EXIT_SEARCH_UNSUPPORTED = 34
_NOISE = ("Traceback", "Start semantic analysis", "->", "Usage error occurred", "Parse error")


def error_line(text: str) -> str:
    """The line of a planner's error output that says what went wrong (one line, for a one-line message)."""
    lines = [" ".join(line.split()) for line in text.splitlines()]
    meaningful = [line for line in lines if line and not line.startswith(_NOISE)]
    return (meaningful or [line for line in lines if line] or [""])[-1][:300]

_INT_STATS = {
    "expanded": re.compile(r"\] Expanded (\d+) state\(s\)\."),
    "generated": re.compile(r"\] Generated (\d+) state\(s\)\."),
    "evaluated": re.compile(r"\] Evaluated (\d+) state\(s\)\."),
    "plan_cost": re.compile(r"\] Plan cost: (\d+)"),
}
_TIME_STATS = {
    "search_time_s": re.compile(r"\] Search time: ([0-9.eE+-]+)s"),
    "total_time_s": re.compile(r"\] Total time: ([0-9.eE+-]+)s"),
}
#: progress lines such as ``g=5, 7 evaluated, 6 expanded`` (all a killed search leaves behind)
_PROGRESS_EXPANDED = re.compile(r" (\d+) expanded\b")
_NO_SOLUTION = ("Completely explored state space -- no solution!", "Initial state is a dead end.")
_TIME_LIMIT = ("Time limit reached. Abort search.", "Time limit has been reached.")


@dataclass
class SearchLog:
    """What a search log reports; counters are None when the log does not contain them."""

    expanded: int | None = None
    generated: int | None = None
    evaluated: int | None = None
    search_time_s: float | None = None
    total_time_s: float | None = None
    plan_cost: int | None = None
    unsolvable: bool = False
    timed_out: bool = False

    def stats(self) -> dict[str, float]:
        """The reported counters and times, for ``PlanResult.stats``."""
        names = ("expanded", "generated", "evaluated", "search_time_s", "total_time_s", "plan_cost")
        return {name: value for name in names if (value := getattr(self, name)) is not None}


def _last(pattern: re.Pattern[str], text: str) -> str | None:
    found = pattern.findall(text)
    return found[-1] if found else None


def parse_search_log(text: str, exit_code: int | None = None) -> SearchLog:
    """Parse a search log; ``exit_code`` (of ``downward``, None if unknown or killed) refines the verdict.

    A search stopped by its ``max_time`` exits with 12 like an incomplete search that gave up; the log's
    "Time limit reached" tells the two apart.
    """
    log = SearchLog()
    for name, pattern in _INT_STATS.items():
        if (value := _last(pattern, text)) is not None:
            setattr(log, name, int(value))
    for name, pattern in _TIME_STATS.items():
        if (value := _last(pattern, text)) is not None:
            setattr(log, name, float(value))
    if log.expanded is None and (value := _last(_PROGRESS_EXPANDED, text)) is not None:
        log.expanded = int(value)
    log.timed_out = exit_code in (EXIT_OUT_OF_TIME, EXIT_OUT_OF_MEMORY_AND_TIME) or any(
        marker in text for marker in _TIME_LIMIT)
    log.unsolvable = not log.timed_out and (
        exit_code in (EXIT_UNSOLVABLE, EXIT_UNSOLVED_INCOMPLETE) or any(marker in text for marker in _NO_SOLUTION))
    return log
