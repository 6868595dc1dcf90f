"""``plan`` (one task on a world) and ``export`` (PDDL of any level of a hierarchy)."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import click
from click.core import ParameterSource

from elvira_pddl.cli.help import GOAL_EPILOG, PLAN_EPILOG
from elvira_pddl.cli.options import (
    check_distinct_outputs,
    goal_options,
    hierarchy_input,
    hierarchy_option,
    read_goal,
    with_options,
)
from elvira_pddl.cli.types import OUTPUT_FOLDER, FiniteFloat
from elvira_pddl.domains.pddl import PddlProfile
from elvira_pddl.errors import UsageError
from elvira_pddl.planner.registry import DEFAULT_ENGINE, ENGINE_NAMES
from elvira_pddl.plans.records import PlanMethod, Refinement

#: exit code of each planning status
EXIT_CODES = {"solved": 0, "unsolvable": 1, "timeout": 4, "error": 5}
_PLAIN = re.compile(r"^[^\s()]+$")


@click.command(epilog=PLAN_EPILOG)
@click.argument("world_file", metavar="WORLD", type=click.Path())
@with_options(goal_options)
@hierarchy_option
@click.option("--method", type=click.Choice([m.value for m in PlanMethod]), default="hpwa", show_default=True,
              help="hpwa: plan at the top of the hierarchy and refine level by level; flat: one call on the "
                   "place graph.")
@click.option("--engine", "engine_name", type=click.Choice(ENGINE_NAMES), default=DEFAULT_ENGINE.value,
              show_default=True,
              help="inprocess: the compiled search in this process; fast: Fast Downward's search binary on SAS+ "
                   "written directly; up: unified-planning's one-shot planner (the reference).")
@click.option("--search", default="auto", show_default=True,
              help="auto (the default: weighted A*, then greedy searches when it does not finish quickly), wastar "
                   "(cost-aware), greedy (coverage first), lama-first (ignores costs), optimal (A* LM-cut), or a "
                   "Fast Downward search string (these last three run on Fast Downward).")
@click.option("--refinement", type=click.Choice([r.value for r in Refinement]), default="window",
              show_default=True,
              help="HPWA: refine the plan above in chunks of --window moves (window), or the whole task per "
                   "level (whole).")
@click.option("--window", default=2, show_default=True, type=click.IntRange(1), help="Abstract moves per chunk.")
@click.option("--no-prune", is_flag=True, help="Keep every box in the problems (no relevance pruning).")
@click.option("--no-costs", is_flag=True, help="Unit action costs instead of distances.")
@click.option("--timeout", default=300.0, show_default=True, type=FiniteFloat(0.01, 1.0e7),
              help="Seconds for the whole task (exit 4 when they run out).")
@click.option("--validate", is_flag=True,
              help="Also check the plan with unified-planning's validator (it is always checked on the full "
                   "problem by the in-process simulator).")
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object, with the same keys whatever the outcome (see the README).")
def plan(world_file: str, goals: tuple[str, ...], tasks_file: str | None, task_name: str | None,
         hierarchy: str, method: str, engine_name: str, search: str, refinement: str, window: int,
         no_prune: bool, no_costs: bool, timeout: float, validate: bool, as_json: bool) -> None:
    """Plan one task on WORLD and print the plan, one action a line."""
    from elvira_pddl.hierarchy.builders import resolve_hierarchy
    from elvira_pddl.lifetime import seconds_since_command_start
    from elvira_pddl.methods import plan_task
    from elvira_pddl.searches import make_engine
    from elvira_pddl.world import load_world

    chosen = PlanMethod(method)
    if chosen is PlanMethod.FLAT:
        context = click.get_current_context()
        for option in ("hierarchy", "refinement", "window"):
            if context.get_parameter_source(option) is ParameterSource.COMMANDLINE:
                raise UsageError(f"--{option} is for --method hpwa: flat planning uses no hierarchy")
    engine = make_engine(engine_name, search)  # first: an engine that starts helpers starts them while we load
    world = load_world(world_file)
    goal = read_goal(world, goals, tasks_file, task_name)
    if not goal:
        raise UsageError("no goal: give --goal or --tasks/--task")
    h = resolve_hierarchy(world, hierarchy) if chosen is PlanMethod.HPWA else None
    left = max(1e-3, timeout - seconds_since_command_start())  # the limit is the whole command's: start-up and loading too
    result = plan_task(world, goal, engine, h, chosen, timeout=left, prune=not no_prune,
                       use_costs=not no_costs, validate=validate, refinement=Refinement(refinement), window=window)
    if as_json:
        click.echo(json.dumps(result.to_json()))
    elif result.solved:
        names = world.pddl_names()
        for step in result.plan:
            click.echo("(" + " ".join(step[:1] + tuple(x if _PLAIN.match(x) else names[x] for x in step[1:])) + ")")
        click.echo(f"; cost {result.cost:.2f} m, {len(result.plan)} actions, "
                   f"planned in {result.planning_time_s:.3f} s", err=True)
    code = EXIT_CODES[result.status.value]
    if code and not as_json:
        click.echo(f"elvira-pddl: {result.status.value}: {result.message or 'no plan'}".rstrip(), err=True)
    sys.exit(code)


@click.command(epilog=GOAL_EPILOG)
@click.argument("world_file", metavar="WORLD", type=click.Path())
@with_options(goal_options)
@hierarchy_option
@click.option("--level", default=0, show_default=True, type=click.IntRange(0),
              help="Level of the hierarchy (0: the place graph).")
@click.option("--profile", type=click.Choice([p.value for p in PddlProfile]), default=None,
              help="costs (default): :action-costs with a distance function (Fast Downward, tarski); "
                   "fixed-costs: a constant cost per move action, which unified-planning validates and the pddl "
                   "package reads; strips: no costs, for pyperplan, the pddl package, PDDLGym.")
@click.option("--no-costs", is_flag=True, help="Plain STRIPS: the same as --profile strips.")
@click.option("--prune", is_flag=True, help="Keep only the boxes relevant to the goal.")
@click.option("--out", "out_dir", required=True, type=OUTPUT_FOLDER,
              help="Folder for domain.pddl, problem.pddl and names.json (each PDDL object name -> its world or "
                   "hierarchy id).")
def export(world_file: str, goals: tuple[str, ...], tasks_file: str | None, task_name: str | None,
           hierarchy: str, level: int, profile: str | None, no_costs: bool, prune: bool, out_dir: str) -> None:
    """Write domain.pddl, problem.pddl and names.json of WORLD (at --level of --hierarchy) for any PDDL
    planner."""
    from elvira_pddl.domains.compile import compile_level, relevant_boxes
    from elvira_pddl.domains.pddl import export_pddl
    from elvira_pddl.fileio import write_json_atomic, write_text_atomic
    from elvira_pddl.hierarchy.builders import resolve_hierarchy
    from elvira_pddl.world import load_world

    if no_costs and profile not in (None, PddlProfile.STRIPS.value):
        raise UsageError(f"--no-costs contradicts --profile {profile}")
    chosen = PddlProfile.STRIPS if no_costs else PddlProfile(profile or PddlProfile.COSTS.value)
    out = Path(out_dir)
    check_distinct_outputs({f"--out's {name}": out / name for name in ("domain.pddl", "problem.pddl", "names.json")},
                           {"WORLD": world_file, "--tasks": tasks_file, "--hierarchy": hierarchy_input(hierarchy)})
    world = load_world(world_file)
    goal = read_goal(world, goals, tasks_file, task_name)
    h = resolve_hierarchy(world, hierarchy)
    if level >= h.depth:
        raise UsageError(f"--level {level}: the {h.name} hierarchy has levels 0..{h.depth - 1}")
    boxes = relevant_boxes(world, goal) if prune else None
    compiled = compile_level(world, h, level, goal, boxes=boxes, use_costs=chosen is not PddlProfile.STRIPS)
    domain, problem = export_pddl(compiled.problem, chosen)
    write_text_atomic(out / "domain.pddl", domain)
    write_text_atomic(out / "problem.pddl", problem)
    write_json_atomic(out / "names.json", compiled.to_id)
    click.echo(f"wrote {out / 'domain.pddl'}, {out / 'problem.pddl'} and {out / 'names.json'} "
               f"(level {level}: {len(compiled.problem.locations)} locations, {len(compiled.problem.boxes)} boxes; "
               f"profile {chosen.value})")
