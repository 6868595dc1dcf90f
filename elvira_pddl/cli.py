"""The ``elvira-pddl`` command line: parse, call the library, print. No planning logic lives here.

Exit codes: 0 solved / done, 1 unsolvable, 2 usage error, 3 bad input file, 4 timeout, 5 planner failure or
internal error. Errors are one line on stderr.
"""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from elvira_pddl.errors import BadInput, ElviraError, PlannerFailure, UsageError

if TYPE_CHECKING:  # the world model pulls in networkx: imported by the commands that read a world
    from elvira_pddl.world import World

EXIT_CODES = {"solved": 0, "unsolvable": 1, "timeout": 4, "error": 5}
_PLAIN = re.compile(r"^[^\s()]+$")


def _fail(message: str, code: int) -> None:
    click.echo(f"elvira-pddl: error: {message}", err=True)
    sys.exit(code)


def _load_world(path: str) -> World:
    from elvira_pddl.world import load_world

    return load_world(path)


def _goal(world: World, goals: tuple[str, ...], tasks_file: str | None, task_name: str | None) -> tuple:
    """The goal atoms from ``--goal`` options or from ``--tasks FILE --task NAME``."""
    from elvira_pddl.tasks import load_tasks, parse_atom

    if goals and (tasks_file or task_name):
        raise UsageError("give either --goal or --tasks/--task, not both")
    if goals:
        try:
            return tuple(parse_atom(g, world) for g in goals)
        except BadInput as exc:
            raise UsageError(str(exc)) from None
    if tasks_file:
        tasks = load_tasks(tasks_file, world)
        if task_name is None:
            if len(tasks) != 1:
                raise UsageError(f"{tasks_file} has {len(tasks)} tasks: choose one with --task NAME")
            return tasks[0].goal
        for task in tasks:
            if task.name == task_name:
                return task.goal
        raise UsageError(f"no task {task_name!r} in {tasks_file} (tasks: {', '.join(t.name for t in tasks)})")
    if task_name:
        raise UsageError("--task needs --tasks FILE")
    return ()


def _engine(name: str, search: str):
    from elvira_pddl.planner.registry import get_engine

    return get_engine(name, search)


#: commands that live with their subsystems, imported only when used (anchoring pulls in scipy.ndimage)
_LAZY_COMMANDS = {
    "optimize": "elvira_pddl.cli_optimize:optimize",
    "history": "elvira_pddl.cli_optimize:history",
    "anchor": "elvira_pddl.anchoring.cli:anchor",
    "simulate": "elvira_pddl.cli_simulate:simulate",
    "pddl": "elvira_pddl.pddl.cli:pddl_group",
}


class _Group(click.Group):
    """A click group that turns our errors into one line on stderr and the documented exit code."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(super().list_commands(ctx)) | set(_LAZY_COMMANDS))

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name in _LAZY_COMMANDS and cmd_name not in self.commands:
            import importlib

            module, attr = _LAZY_COMMANDS[cmd_name].split(":")
            self.add_command(getattr(importlib.import_module(module), attr), cmd_name)
        return super().get_command(ctx, cmd_name)

    def main(self, *args: Any, **kwargs: Any) -> Any:  # type: ignore[override]
        """Run without click's multi-line usage messages: every error is one line."""
        kwargs["standalone_mode"] = False
        try:
            return super().main(*args, **kwargs)
        except click.exceptions.UsageError as exc:
            hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
            _fail(f"{exc.format_message()}{hint}", UsageError.exit_code)
        except click.exceptions.Abort:
            _fail("aborted", 130)
        except click.ClickException as exc:
            _fail(exc.format_message(), exc.exit_code)

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except ElviraError as exc:
            _fail(str(exc), exc.exit_code)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException, SystemExit):
            raise
        except KeyboardInterrupt:
            _fail("interrupted", 130)
        except MemoryError:
            _fail("out of memory", PlannerFailure.exit_code)
        except Exception as exc:  # noqa: BLE001 - the promise is: never a traceback
            _fail(f"internal error: {type(exc).__name__}: {exc}", PlannerFailure.exit_code)


@click.group(cls=_Group)
@click.version_option(package_name="elvira-pddl")
def main() -> None:
    """Plan fast over an optimized hierarchy of a robot's symbolic map (ELVIRA / HPWA, PDDL, Fast Downward)."""


hierarchy_option = click.option(
    "--hierarchy", default="rooms", show_default=True,
    help="flat, rooms, groups (rooms, then groups of adjacent rooms) or a hierarchy JSON file.",
)
goal_options: list[Callable] = [
    click.option("--goal", "goals", multiple=True, help='A goal atom, e.g. "(on b3 b1)"; repeat for more.'),
    click.option("--tasks", "tasks_file", type=click.Path(), help="A task file (JSON)."),
    click.option("--task", "task_name", help="The name of a task in --tasks."),
]


def _with(options: list[Callable]) -> Callable:
    def wrap(f: Callable) -> Callable:
        for option in reversed(options):
            f = option(f)
        return f
    return wrap


@main.command()
@click.argument("world_file", metavar="WORLD", type=click.Path())
@_with(goal_options)
@hierarchy_option
@click.option("--method", type=click.Choice(["hpwa", "flat"]), default="hpwa", show_default=True)
@click.option("--engine", "engine_name", type=click.Choice(["fast", "up"]), default="fast", show_default=True,
              help="fast: SAS+ written directly for Fast Downward; up: unified-planning's one-shot planner.")
@click.option("--search", default="wastar", show_default=True,
              help="wastar (cost-aware, default), lama-first (ignores costs), optimal (A* LM-cut), or a search string.")
@click.option("--refinement", type=click.Choice(["window", "whole"]), default="window", show_default=True)
@click.option("--window", default=2, show_default=True, type=click.IntRange(1), help="Abstract moves per chunk.")
@click.option("--no-prune", is_flag=True, help="Keep every box in the problems (no relevance pruning).")
@click.option("--no-costs", is_flag=True, help="Unit action costs instead of distances.")
@click.option("--timeout", default=300.0, show_default=True, type=click.FloatRange(min=0.01), help="Seconds.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def plan(world_file: str, goals: tuple[str, ...], tasks_file: str | None, task_name: str | None,
         hierarchy: str, method: str, engine_name: str, search: str, refinement: str, window: int,
         no_prune: bool, no_costs: bool, timeout: float, as_json: bool) -> None:
    """Plan one task on WORLD and print the plan, one action a line."""
    from elvira_pddl.hierarchy.builders import resolve_hierarchy
    from elvira_pddl.planning import plan_task

    world = _load_world(world_file)
    goal = _goal(world, goals, tasks_file, task_name)
    if not goal:
        raise UsageError("no goal: give --goal or --tasks/--task")
    engine = _engine(engine_name, search)
    h = resolve_hierarchy(world, hierarchy) if method == "hpwa" else None
    result = plan_task(world, goal, engine, h, method, timeout=timeout, prune=not no_prune,
                       use_costs=not no_costs, refinement=refinement, window=window)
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


@main.command()
@click.argument("world_file", metavar="WORLD", type=click.Path())
@_with(goal_options)
@hierarchy_option
@click.option("--level", default=0, show_default=True, type=click.IntRange(0), help="Level of the hierarchy.")
@click.option("--no-costs", is_flag=True, help="Plain STRIPS: no :action-costs.")
@click.option("--prune", is_flag=True, help="Keep only the boxes relevant to the goal.")
@click.option("--out", "out_dir", required=True, type=click.Path(), help="Folder for domain.pddl, problem.pddl.")
def export(world_file: str, goals: tuple[str, ...], tasks_file: str | None, task_name: str | None,
           hierarchy: str, level: int, no_costs: bool, prune: bool, out_dir: str) -> None:
    """Write domain.pddl and problem.pddl of WORLD (at --level of --hierarchy) for any PDDL planner."""
    from elvira_pddl.domains.compile import compile_level, relevant_boxes
    from elvira_pddl.domains.pddl import domain_pddl, problem_pddl
    from elvira_pddl.fileio import write_json_atomic, write_text_atomic
    from elvira_pddl.hierarchy.builders import resolve_hierarchy

    world = _load_world(world_file)
    goal = _goal(world, goals, tasks_file, task_name)
    h = resolve_hierarchy(world, hierarchy)
    if level >= h.depth:
        raise UsageError(f"--level {level}: the {h.name} hierarchy has levels 0..{h.depth - 1}")
    boxes = relevant_boxes(world, goal) if prune else None
    compiled = compile_level(world, h, level, goal, boxes=boxes, use_costs=not no_costs)
    out = Path(out_dir)
    write_text_atomic(out / "domain.pddl", domain_pddl(not no_costs))
    write_text_atomic(out / "problem.pddl", problem_pddl(compiled.problem))
    write_json_atomic(out / "names.json", compiled.to_id)
    click.echo(f"wrote {out / 'domain.pddl'}, {out / 'problem.pddl'} and {out / 'names.json'} "
               f"(level {level}: {len(compiled.problem.locations)} locations, {len(compiled.problem.boxes)} boxes)")


@main.group()
def world() -> None:
    """Generate and inspect world files."""


@world.command("generate")
@click.option("--rooms", required=True, type=click.IntRange(1), help="Number of rooms (offices and corridors).")
@click.option("--seed", required=True, type=int)
@click.option("--places", type=click.IntRange(1), help="Target number of places (default: 4-10 per room).")
@click.option("--boxes", default=5, show_default=True, type=click.IntRange(0))
@click.option("--name", help="The world's name.")
@click.option("--out", required=True, type=click.Path())
def world_generate(rooms: int, seed: int, places: int | None, boxes: int, name: str | None, out: str) -> None:
    """Generate a seeded office-building world."""
    from elvira_pddl.generator import generate_world
    from elvira_pddl.world import save_world

    w = generate_world(rooms, seed, places, boxes, name)
    save_world(w, out)
    click.echo(f"wrote {out}: {len(w.places)} places, {len(w.rooms())} rooms, {len(w.connections)} connections, "
               f"{len(w.boxes)} boxes")


def world_summary(w: World) -> dict[str, Any]:
    """Counts and stacks of a world (``world show``)."""
    import networkx as nx

    g = w.graph()
    return {
        "name": w.name, "version": w.version, "places": len(w.places), "rooms": len(w.rooms()),
        "connections": len(w.connections), "boxes": len(w.boxes), "robot": w.robot,
        "connected": nx.is_connected(g),
        "total_length_m": round(sum(c.length for c in w.connections), 2),
        "stacks": w.stacks(),
        "kinds": {k: sum(1 for p in w.places.values() if p.kind == k) for k in ("room-centre", "door", "place")},
    }


@world.command("show")
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--json", "as_json", is_flag=True)
def world_show(world_file: str, as_json: bool) -> None:
    """Summarise a world file."""
    summary = world_summary(_load_world(world_file))
    if as_json:
        click.echo(json.dumps(summary))
        return
    for key, value in summary.items():
        if key == "stacks":
            value = "; ".join(" ".join(s) for s in value) or "-"
        click.echo(f"{key:>15}: {value}")


@world.command("graphml")
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--out", required=True, type=click.Path())
def world_graphml(world_file: str, out: str) -> None:
    """Export the place graph as GraphML."""
    _load_world(world_file).to_graphml(out)
    click.echo(f"wrote {out}")


__all__ = ["main"]
