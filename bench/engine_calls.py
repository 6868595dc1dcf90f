"""Median per-call time of the "up" and "fast" engines on a 10-location, 2-box problem, and their ratio.

    python bench/engine_calls.py [--calls 20] [--search lama-first]
"""

from __future__ import annotations

import argparse

from elvira_pddl.domains.problem import PlanningProblem
from elvira_pddl.planner.registry import ENGINE_NAMES, get_engine
from elvira_pddl.planner.timing import per_call_ms


def bench_problem() -> PlanningProblem:
    """A corridor of ten places with a loop; b2 sits on b1 at p4 and b1 must end on b2 at p8."""
    locations = tuple(f"p{i}" for i in range(10))
    edges = tuple((locations[i], locations[i + 1], 100 + 10 * i) for i in range(9)) + (("p0", "p9", 400),)
    return PlanningProblem("bench-10x2", locations, edges, ("b1", "b2"), "p0", (("b1", "p4"),), (("b2", "b1"),),
                           (("on", "b1", "b2"), ("box-at", "b2", "p8"), ("robot-at", "p0")))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20)
    parser.add_argument("--search", default="lama-first", choices=["lama-first", "optimal"])
    args = parser.parse_args()
    problem = bench_problem()
    medians = {}
    for name in ENGINE_NAMES:
        medians[name] = per_call_ms(get_engine(name, args.search), problem, args.calls)
        print(f"{name:>5}: median {medians[name]:8.2f} ms per call over {args.calls} calls ({args.search})")
    print(f"ratio up/fast: {medians['up'] / medians['fast']:.1f}x")


if __name__ == "__main__":
    main()
