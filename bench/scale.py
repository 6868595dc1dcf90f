"""Campus scale and multi-box tasks: the targets of issue 13, measured in one run.

1. **elvira-end, multi-box tasks**: random 5- and 10-box tasks (k boxes to far rooms, a tower of k), planned
   with the default configuration (HPWA over rooms, the ``auto`` search); solved share, median planning time
   and the cost against the best plan any configuration finds within ``--reference-timeout`` seconds (HPWA
   over rooms and groups and flat planning, with each search).
2. **campus-l** (generated, seeded): load and validation, the site hierarchy, HPWA on one-box and 10-box tasks
   (every plan validated on the full ground problem with unified-planning's validator), the peak RSS of the
   ``plan`` command, and where the time goes (a profile of every step, beside the same steps on campus-s and
   their growth per place).
3. **campus-s** (generated, seeded): HPWA over the best builder hierarchy against pruned flat planning
   (``wastar``, a time limit; a timeout counts as the limit and makes the speedup a lower bound), and the cost
   ratio on the tasks flat planning solved.

Planning times are CPU time (ours and the planner processes'). The last line is the ``RESULT`` line; the GA
figure is ``bench/optimize.py`` on campus-s (bench/RESULTS.md).

    python bench/scale.py --seed 1
    python bench/scale.py --seed 7 --task-seed 3       # held-out campus and task seeds
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from elvira_pddl.atoms import Atom
from elvira_pddl.campus import generate_campus
from elvira_pddl.costmodel import ExecutionCostModel
from elvira_pddl.execution.history_gen import generate_history
from elvira_pddl.execution.truth import TrueDurations
from elvira_pddl.hierarchy.builders import groups_hierarchy, rooms_hierarchy, site_hierarchy
from elvira_pddl.hierarchy.ga.decode import decode_world
from elvira_pddl.hierarchy.ga.population import individual_from_parent_maps
from elvira_pddl.methods import make_planner, plan_task
from elvira_pddl.optimize.fitness import FitnessConfig, HierarchyEvaluator
from elvira_pddl.planner.registry import DEFAULT_ENGINE
from elvira_pddl.plans.check import check_ground_plan
from elvira_pddl.plans.records import PlanMethod, TaskPlan
from elvira_pddl.searches import make_engine
from elvira_pddl.taskgen import TaskKind, random_tasks
from elvira_pddl.world import World, load_world, save_world

SMALL = (4, 5, 25, 200)
LARGE = (20, 10, 50, 2000)


def timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    """``fn()`` and the CPU seconds of this process it took."""
    start = time.process_time()
    value = fn()
    return value, time.process_time() - start


def plan(world: World, goal: tuple[Atom, ...], hierarchy: Any, search: str, method: PlanMethod, timeout: float,
         engine: str, validate: bool = True) -> TaskPlan:
    return plan_task(world, goal, make_engine(engine, search), hierarchy, method, timeout=timeout,
                     validate=validate)


# --------------------------------------------------------------------- 1. elvira-end, multi-box tasks
def end_multibox(args: argparse.Namespace) -> dict[str, float]:
    world = load_world(args.end)
    rng = np.random.default_rng(args.task_seed)
    tasks = [t for k in (5, 10) for t in random_tasks(world, args.end_tasks, rng, max_boxes=k, min_boxes=k,
                                                      kinds=[TaskKind.MOVE, TaskKind.TOWER])]
    hierarchies = {"rooms": rooms_hierarchy(world), "groups": groups_hierarchy(world)}
    references = [("hpwa", "rooms", s) for s in ("wastar", "greedy", "lama-first")]
    references += [("hpwa", "groups", s) for s in ("auto", "wastar", "lama-first")]
    references += [("flat", None, s) for s in ("wastar", "lama-first")]
    print(f"\n== {world.name}: {len(tasks)} multi-box tasks (seed {args.task_seed}); default: HPWA rooms, auto")
    print(f"{'task':34} {'status':8} {'cpu_s':>7} {'cost_m':>8} {'best_m':>8} {'ratio':>6}  best by")
    times, ratios, solved = [], [], 0
    for task in tasks:
        default = plan(world, task.goal, hierarchies["rooms"], "auto", PlanMethod.HPWA, args.timeout, args.engine)
        best, by = (default.cost, "default") if default.solved else (math.inf, "-")
        if not args.skip_reference:
            for method, h, search in references:
                r = plan(world, task.goal, hierarchies[h] if h else None, search, PlanMethod(method),
                         args.reference_timeout, args.engine, validate=False)
                if r.solved and r.cost is not None and r.cost < best - 1e-6:
                    best, by = r.cost, f"{method} {h or ''} {search}".replace("  ", " ")
        solved += default.solved
        times.append(default.cpu_s)
        ratio = default.cost / best if default.solved and default.cost is not None else math.inf
        ratios.append(ratio)
        print(f"{task.name[:34]:34} {default.status.value:8} {default.cpu_s:7.3f} "
              f"{default.cost or math.nan:8.1f} {best:8.1f} {ratio:6.3f}  {by}", flush=True)
    return {"end_solved": solved / len(tasks), "end_median_s": statistics.median(times),
            "end_cost_ratio": max(ratios), "end_mean_cost_ratio": statistics.fmean(ratios)}


# --------------------------------------------------------------------- 2. campus-l: scaling and profile
def campus_tasks(world: World, rng: np.random.Generator, single: int, multi: int, k: int) -> tuple[list, list]:
    one = random_tasks(world, single, rng, kinds=[TaskKind.FETCH, TaskKind.STACK])
    many = random_tasks(world, multi, rng, max_boxes=k, min_boxes=k, kinds=[TaskKind.MOVE]) if multi else []
    return one, many


def peak_rss_mb(world_file: Path, goal: tuple[Atom, ...], engine: str) -> float:
    """The peak resident set of ``elvira-pddl plan`` (site hierarchy) on the task, in MiB."""
    exe = Path(sys.executable).with_name("elvira-pddl")
    argv = [str(exe), "plan", str(world_file), "--hierarchy", "site", "--engine", engine, "--json"]
    for atom in goal:
        argv += ["--goal", "(" + " ".join(atom) + ")"]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"plan failed ({proc.returncode}): {proc.stderr.read().decode() if proc.stderr else ''}")
    return usage.ru_maxrss / 1024.0


def profile_campus(label: str, size: tuple[int, int, int, int], args: argparse.Namespace, folder: Path,
                   multi: int) -> dict[str, float]:
    """Every step on one campus, with its CPU time; the figures the RESULT line takes from campus-l."""
    b, f, r, n = size
    print(f"\n== {label}: {b} buildings x {f} floors x {r} rooms, {n} boxes, seed {args.seed}")
    world, t_generate = timed(lambda: generate_campus(b, f, r, args.seed, n))
    path = folder / f"{label}.json"
    _, t_save = timed(lambda: save_world(world, path))
    del world
    world, t_load = timed(lambda: load_world(path))
    _, t_graph = timed(world.graph)
    hierarchy, t_site = timed(lambda: site_hierarchy(world))
    rng = np.random.default_rng(args.task_seed)
    one, many = campus_tasks(world, rng, args.campus_tasks, multi, 10)
    results: dict[str, list[TaskPlan]] = {"one": [], "multi": []}
    check_s: list[float] = []
    for kind, tasks in (("one", one), ("multi", many)):
        for task in tasks:
            result = plan(world, task.goal, hierarchy, "auto", PlanMethod.HPWA, args.timeout, args.engine,
                          validate=False)
            if not result.solved:
                raise SystemExit(f"{label}: {task.name} not solved: {result.status.value} {result.message}")
            start = time.process_time()
            check_ground_plan(world, task.goal, result.plan, with_up=True)
            t_check = time.process_time() - start
            check_s.append(t_check)
            results[kind].append(result)
            print(f"  {kind:5} {task.name[:40]:40} cpu {result.cpu_s:7.3f} s  calls {result.calls:4d}  "
                  f"cost {result.cost:8.1f} m  validated (UP, full problem) in {t_check:.3f} s", flush=True)
    planner_cpu = [sum(s.time_s for lv in r.levels for s in lv.subproblems) for r in results["one"]]
    truth = TrueDurations.random(world, np.random.default_rng(args.task_seed))
    planner = make_planner(make_engine(args.engine), "site")
    records, t_history = timed(lambda: generate_history(world, one[:3], 3, np.random.default_rng(1), planner, truth))
    model = ExecutionCostModel.learn(records, world)
    evaluator = HierarchyEvaluator(world, one[:3], model, FitnessConfig(cost="planning", engine=args.engine))
    individual, t_seed = timed(lambda: individual_from_parent_maps(world.graph(), hierarchy.parent_maps()))
    candidate, t_decode = timed(lambda: evaluator.hierarchy(decode_world(individual, world.graph())))
    evaluation, t_evaluate = timed(lambda: evaluator.evaluate(candidate))
    figures = {
        "places": float(len(world.places)), "boxes": float(len(world.boxes)), "generate": t_generate,
        "save": t_save, "load": t_load, "graph": t_graph, "site": t_site,
        "hpwa_one": statistics.median(r.cpu_s for r in results["one"]),
        "planner_one": statistics.median(planner_cpu),
        "hpwa_multi": statistics.median(r.cpu_s for r in results["multi"]) if results["multi"] else math.nan,
        "check": statistics.median(check_s), "history_run": t_history / max(1, len(records)),
        "ga_seed": t_seed, "ga_decode": t_decode, "ga_evaluate": t_evaluate,
    }
    print(f"  steps (CPU s): generate {t_generate:.2f}, save {t_save:.2f}, load+validate {t_load:.2f}, place graph "
          f"{t_graph:.2f}, site hierarchy {t_site:.2f}; HPWA one-box median {figures['hpwa_one']:.3f} (planner "
          f"calls {figures['planner_one']:.3f} wall), 10-box median {figures['hpwa_multi']:.3f}; plan check "
          f"{figures['check']:.3f}; history {figures['history_run']:.3f} per run; GA: seeding the site hierarchy "
          f"{t_seed:.2f}, decoding {t_decode:.2f}, one evaluation ({len(evaluator.tasks)} tasks) {t_evaluate:.2f} "
          f"(cost {evaluation.cost:.4f})")
    if args.rss:
        goals = [one[0].goal] + ([many[0].goal] if many else [])
        figures["rss_mb"] = max(peak_rss_mb(path, goal, args.engine) for goal in goals)
        print(f"  peak RSS of `elvira-pddl plan` (site hierarchy, one-box and 10-box task): {figures['rss_mb']:.0f} MiB")
    return figures


def growth(small: dict[str, float], large: dict[str, float]) -> None:
    """How each step grows from campus-s to campus-l against the number of places."""
    scale = large["places"] / small["places"]
    print(f"\n== growth from campus-s to campus-l ({scale:.1f}x the places, {large['boxes'] / small['boxes']:.1f}x "
          f"the boxes): a step that grows near-linearly grows about {scale:.0f}x")
    for key in ("generate", "save", "load", "graph", "site", "hpwa_one", "hpwa_multi", "check", "history_run",
                "ga_seed", "ga_decode", "ga_evaluate"):
        if small.get(key) and not math.isnan(small[key]) and not math.isnan(large[key]):
            print(f"  {key:12} {small[key]:8.3f} s -> {large[key]:8.3f} s   x{large[key] / small[key]:6.1f}")


# --------------------------------------------------------------------- 3. campus-s: HPWA against flat
def campus_s_vs_flat(args: argparse.Namespace, folder: Path) -> dict[str, float]:
    b, f, r, n = SMALL
    world = generate_campus(b, f, r, args.seed, n)
    rng = np.random.default_rng(args.task_seed + 100)
    one = random_tasks(world, 6, rng, kinds=[TaskKind.FETCH, TaskKind.STACK, TaskKind.GOTO])
    many = random_tasks(world, 4, rng, max_boxes=10, min_boxes=2, kinds=[TaskKind.MOVE, TaskKind.TOWER])
    tasks = one + many
    hierarchies = {"site": site_hierarchy(world), "rooms": rooms_hierarchy(world), "groups": groups_hierarchy(world)}
    print(f"\n== campus-s vs flat: {len(world.places)} places, {len(tasks)} tasks (seed {args.task_seed + 100}); "
          f"flat: pruned, wastar, {args.flat_timeout:g} s limit")
    totals = {name: 0.0 for name in hierarchies}
    costs: dict[str, list[float | None]] = {name: [] for name in hierarchies}
    unsolved = dict.fromkeys(hierarchies, 0)
    flat_total, flat_costs, timeouts = 0.0, [], 0
    for task in tasks:
        row = []
        for name, h in hierarchies.items():
            res = plan(world, task.goal, h, "auto", PlanMethod.HPWA, args.timeout, args.engine)
            if res.solved:
                totals[name] += res.cpu_s
                costs[name].append(res.cost)
                row.append(f"{name} {res.cpu_s:.3f} s {res.cost:.1f} m")
            else:  # counted as the limit, like flat's timeouts
                totals[name] += args.timeout
                costs[name].append(None)
                unsolved[name] += 1
                row.append(f"{name} {res.status.value} (> {args.timeout:g} s)")
        flat = plan(world, task.goal, None, "wastar", PlanMethod.FLAT, args.flat_timeout, args.engine)
        if flat.solved:
            flat_total += flat.cpu_s
            flat_costs.append(flat.cost)
            row.append(f"flat {flat.cpu_s:.2f} s {flat.cost:.1f} m")
        else:
            flat_total += args.flat_timeout
            flat_costs.append(None)
            timeouts += 1
            row.append(f"flat {flat.status.value} (> {args.flat_timeout:g} s)")
        print(f"  {task.name[:38]:38} " + " | ".join(row), flush=True)
    best = min(totals, key=totals.__getitem__)
    solved = [i for i, c in enumerate(flat_costs) if c is not None and costs[best][i] is not None]
    ratio = sum(costs[best][i] for i in solved) / sum(flat_costs[i] for i in solved) if solved else math.nan
    bound = " (a lower bound: flat timed out on " + str(timeouts) + " tasks)" if timeouts else ""
    if any(unsolved.values()):
        print("  HPWA unsolved within the limit (counted as the limit): "
              + ", ".join(f"{k} {v}" for k, v in unsolved.items()))
    print("  HPWA totals (CPU s): " + ", ".join(f"{k} {v:.3f}" for k, v in totals.items())
          + f"; flat {flat_total:.2f}; best {best}: speedup {flat_total / totals[best]:.1f}x{bound}, cost ratio on "
          f"the {len(solved)} tasks flat solved {ratio:.4f}")
    return {"flat_speedup": flat_total / totals[best], "cost_ratio": ratio, "flat_timeouts": float(timeouts),
            "hpwa_unsolved": float(unsolved[best])}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=1, help="campus generator seed")
    ap.add_argument("--task-seed", type=int, default=1)
    ap.add_argument("--end", default="problems/elvira-end.json")
    ap.add_argument("--end-tasks", type=int, default=5, help="tasks of each k (5 and 10) on elvira-end")
    ap.add_argument("--campus-tasks", type=int, default=5, help="one-box tasks on each campus")
    ap.add_argument("--multi-tasks", type=int, default=3, help="10-box tasks on campus-l")
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--reference-timeout", type=float, default=60.0)
    ap.add_argument("--flat-timeout", type=float, default=60.0)
    ap.add_argument("--engine", default=DEFAULT_ENGINE.value)
    ap.add_argument("--large", type=int, nargs=4, default=list(LARGE), metavar=("B", "F", "R", "N"))
    ap.add_argument("--skip-end", action="store_true")
    ap.add_argument("--skip-reference", action="store_true")
    ap.add_argument("--skip-large", action="store_true")
    ap.add_argument("--skip-flat", action="store_true")
    ap.add_argument("--no-rss", dest="rss", action="store_false")
    args = ap.parse_args()
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="elvira-scale-") as tmp:
        folder = Path(tmp)
        if not args.skip_end:
            out.update(end_multibox(args))
        if not args.skip_large:
            small = profile_campus("campus-s", SMALL, args, folder, multi=args.multi_tasks)
            large = profile_campus("campus-l", tuple(args.large), args, folder, multi=args.multi_tasks)
            growth(small, large)
            out.update(load_s=large["load"], hierarchy_s=large["site"], hpwa_one_s=large["hpwa_one"],
                       hpwa_multi_s=large["hpwa_multi"], rss_mb=large.get("rss_mb", math.nan))
        if not args.skip_flat:
            out.update(campus_s_vs_flat(args, folder))
    keys = ("load_s", "hierarchy_s", "hpwa_one_s", "hpwa_multi_s", "rss_mb", "flat_speedup", "cost_ratio",
            "hpwa_unsolved", "end_solved", "end_median_s", "end_cost_ratio")
    print("RESULT " + " ".join(f"{k}={out[k]:.4g}" for k in keys if k in out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
