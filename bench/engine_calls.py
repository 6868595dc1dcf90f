"""Per-call time of the engines, and the in-process engine against Fast Downward on HPWA's real subproblems.

1. The 10-place, 2-box problem: median wall and CPU time per call of each engine (calls interleaved in a
   rotating order after a warm-up call; the task's SAS+ text and operators are cached, as on repeated calls).
2. HPWA's subproblems: every planner call HPWA makes for the world's tasks on the rooms and groups hierarchies
   is recorded, then replayed on the in-process engine and on Fast Downward side by side (rotating order, SAS+
   caches cleared before each call: the whole work of a first call), ``--replays`` times each. Per call: ground
   actions, expanded states, CPU time (medians), plan costs and their ratio; then the correlation of the
   in-process CPU time with the ground actions (the point: planning time grows with the subproblem).
3. The README's first example as a whole process (``elvira-pddl plan ... --task t4-stack-b12-on-b7``), wall
   time, median of ``--command-runs``.

    python bench/engine_calls.py
    python bench/engine_calls.py --world W.json --random-tasks 6 --seed 5 --skip-command
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from fixtures import hpwa_subproblems, pearson, side_by_side, spearman, ten_place_problem, timed_call

from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy
from elvira_pddl.planner.registry import ENGINE_NAMES, get_engine
from elvira_pddl.taskgen import random_tasks
from elvira_pddl.tasks import load_tasks
from elvira_pddl.world import load_world

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["plan", "problems/elvira-end.json", "--tasks", "problems/elvira-end-tasks.json",
           "--task", "t4-stack-b12-on-b7"]


def per_call(args: argparse.Namespace) -> dict[str, float]:
    """Median wall ms per call of each engine on the 10-place problem (printed with the CPU medians)."""
    problem = ten_place_problem()
    names = [n for n in ENGINE_NAMES if not (args.skip_up and n == "up")]
    fast_names = [n for n in names if n != "up"]
    times = side_by_side({n: get_engine(n, args.search) for n in fast_names}, problem, args.calls)
    if "up" in names:  # ~0.2 s a call: fewer calls, measured after the others
        times |= side_by_side({"up": get_engine("up", args.search)}, problem, args.up_calls)
    print(f"per call on {problem.name} ({args.search}):")
    for name, t in times.items():
        print(f"  {name:>9}: median wall {t.wall:8.3f} ms, CPU {t.cpu:8.3f} ms over {len(t.wall_ms)} calls")
    return {name: t.wall for name, t in times.items()} | {f"{name}_cpu": t.cpu for name, t in times.items()}


def subproblems(args: argparse.Namespace) -> dict[str, float]:
    """Replay HPWA's subproblems on both engines; the figures of the RESULT line."""
    world = load_world(args.world)
    tasks = (load_tasks(args.tasks, world) if args.random_tasks is None
             else random_tasks(world, args.random_tasks, np.random.default_rng(args.seed), max_boxes=args.max_boxes))
    inprocess, fast = get_engine("inprocess", args.search), get_engine("fast", args.search)
    hierarchies = {"rooms": rooms_hierarchy(world), "groups": groups_hierarchy(world)}
    problems = hpwa_subproblems(world, tasks, inprocess, hierarchies)
    print(f"\nworld {world.name}: {len(tasks)} tasks, {len(problems)} HPWA subproblems (rooms and groups); "
          f"{args.replays} cold replays each, rotating order")
    print(f"{'call':>4} {'places':>6} {'boxes':>5} {'actions':>7} {'expanded':>8} {'in_cpu_ms':>9} {'fd_cpu_ms':>9} "
          f"{'in_cost':>8} {'fd_cost':>8} {'ratio':>6}")
    actions, in_cpu, fd_cpu, ratios, fallbacks, optimal = [], [], [], [], 0, 0
    for i, problem in enumerate(problems):
        cpu: dict[str, list[float]] = {"in": [], "fd": []}
        results = {}
        for r in range(args.replays):
            for key, engine in ([("in", inprocess), ("fd", fast)] if r % 2 == 0 else [("fd", fast), ("in", inprocess)]):
                result, _, ms = timed_call(engine, problem, cold=True)
                cpu[key].append(ms)
                results[key] = result
        mine, ref = results["in"], results["fd"]
        fallbacks += mine.fallback is not None
        optimal += bool(mine.stats.get("optimal"))
        if mine.status is not ref.status:
            print(f"  call {i}: status {mine.status.value} in process, {ref.status.value} on Fast Downward")
            ratios.append(math.inf)
        ratio = 1.0
        if mine.planner_cost is not None and ref.planner_cost:
            ratio = mine.planner_cost / ref.planner_cost
            ratios.append(ratio)
        actions.append(problem.ground_action_count())
        in_cpu.append(statistics.median(cpu["in"]))
        fd_cpu.append(statistics.median(cpu["fd"]))
        print(f"{i:4d} {len(problem.locations):6d} {len(problem.boxes):5d} {actions[-1]:7d} "
              f"{int(mine.stats.get('expanded', 0)):8d} {in_cpu[-1]:9.3f} {fd_cpu[-1]:9.3f} "
              f"{mine.planner_cost!s:>8} {ref.planner_cost!s:>8} {ratio:6.3f}")
        sys.stdout.flush()
    corr = pearson([float(a) for a in actions], in_cpu)
    print(f"subproblems: median CPU per call in process {statistics.median(in_cpu):.3f} ms, Fast Downward "
          f"{statistics.median(fd_cpu):.3f} ms; total {sum(in_cpu):.1f} ms vs {sum(fd_cpu):.1f} ms")
    print(f"cost ratio (in process / Fast Downward): max {max(ratios):.4f}, min {min(ratios):.4f}, calls above 1.02: "
          f"{sum(r > 1.02 for r in ratios)} of {len(ratios)}; fallbacks to Fast Downward: {fallbacks}; "
          f"ended by the blind search (optimal plans): {optimal}")
    print(f"CPU against ground actions: Pearson {corr:.3f}, Spearman {spearman([float(a) for a in actions], in_cpu):.3f} "
          f"(Fast Downward: Pearson {pearson([float(a) for a in actions], fd_cpu):.3f})")
    return {"cost_ratio_max": max(ratios), "cpu_actions_corr": corr, "sub_in_ms": statistics.median(in_cpu),
            "sub_fd_ms": statistics.median(fd_cpu), "subproblems": len(problems), "optimal": optimal}


def command_seconds(runs: int) -> float:
    """Median whole-process wall time of the README's first example."""
    exe = str(Path(sys.executable).with_name("elvira-pddl"))
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run([exe, *COMMAND], cwd=ROOT, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    print(f"\ncommand `elvira-pddl {' '.join(COMMAND)}`: median {statistics.median(times):.3f} s over {runs} runs")
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=30, help="calls per engine on the 10-place problem")
    ap.add_argument("--up-calls", type=int, default=10, help="calls of the up engine")
    ap.add_argument("--search", default="wastar", choices=["wastar", "greedy"])
    ap.add_argument("--world", default=str(ROOT / "problems" / "elvira-end.json"))
    ap.add_argument("--tasks", default=str(ROOT / "problems" / "elvira-end-tasks.json"))
    ap.add_argument("--random-tasks", type=int, help="random tasks instead of --tasks")
    ap.add_argument("--seed", type=int, default=0, help="seed of --random-tasks")
    ap.add_argument("--max-boxes", type=int, default=1, help="boxes of --random-tasks' multi-box tasks (>= 2: some)")
    ap.add_argument("--replays", type=int, default=5, help="replays of each subproblem per engine")
    ap.add_argument("--command-runs", type=int, default=5)
    ap.add_argument("--skip-up", action="store_true")
    ap.add_argument("--skip-command", action="store_true")
    args = ap.parse_args()
    calls = per_call(args)
    subs = subproblems(args)
    command_s = math.nan if args.skip_command else command_seconds(args.command_runs)
    print(f"RESULT inprocess_call_ms={calls['inprocess']:.3f} fast_call_ms={calls['fast']:.3f} "
          f"up_call_ms={calls.get('up', math.nan):.1f} command_s={command_s:.3f} "
          f"cost_ratio_max={subs['cost_ratio_max']:.4f} cpu_actions_corr={subs['cpu_actions_corr']:.3f} "
          f"inprocess_call_cpu_ms={calls['inprocess_cpu']:.3f} fast_call_cpu_ms={calls['fast_cpu']:.3f} "
          f"subproblem_inprocess_ms={subs['sub_in_ms']:.3f} subproblem_fast_ms={subs['sub_fd_ms']:.3f} "
          f"subproblems={subs['subproblems']} subproblems_optimal={subs['optimal']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
