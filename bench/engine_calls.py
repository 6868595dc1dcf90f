"""Median per-call time of the "up" and "fast" engines on a 10-location, 2-box problem, and their ratio.

    python bench/engine_calls.py [--calls 20] [--search lama-first]
"""

from __future__ import annotations

import argparse

from elvira_pddl.planner.registry import ENGINE_NAMES, get_engine
from elvira_pddl.planner.timing import per_call_ms, ten_place_problem
from elvira_pddl.progress import Progress, progress_style


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20)
    parser.add_argument("--search", default="wastar", choices=["wastar", "lama-first", "optimal"])
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_args()
    problem = ten_place_problem()
    medians = {}
    with Progress("engines", len(ENGINE_NAMES), unit="engines", style=progress_style(args.quiet)) as bar:
        for name in ENGINE_NAMES:
            bar.advance(0, f"{name}: {args.calls} calls")
            medians[name] = per_call_ms(get_engine(name, args.search), problem, args.calls)
            print(f"{name:>5}: median {medians[name]:8.2f} ms per call over {args.calls} calls ({args.search})")
            bar.advance(1)
        bar.finish()
    print(f"ratio up/fast: {medians['up'] / medians['fast']:.1f}x")


if __name__ == "__main__":
    main()
