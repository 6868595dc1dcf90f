"""Options and arguments several commands share, and reading a task's goal from them."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import click

from elvira_pddl.errors import BadInput, UsageError

if TYPE_CHECKING:
    from elvira_pddl.atoms import Atom
    from elvira_pddl.world import World

hierarchy_option = click.option(
    "--hierarchy", default="rooms", show_default=True,
    help="flat, rooms, groups (rooms, then groups of adjacent rooms), site (rooms, floors, buildings of a campus) "
         "or a hierarchy JSON file.",
)
goal_options: list[Callable] = [
    click.option("--goal", "goals", multiple=True, help='A goal atom, e.g. "(on b3 b1)"; repeat for more.'),
    click.option("--tasks", "tasks_file", type=click.Path(), help="A task file (JSON)."),
    click.option("--task", "task_name", help="The name of a task in --tasks."),
]

#: how many skipped input lines a command names before it counts the rest in one line
SKIPPED_SHOWN = 10


def warn_skipped(messages: Sequence[str], shown: int = SKIPPED_SHOWN) -> None:
    """Warn on stderr of skipped input lines (each message ``FILE:LINE: why``): the first ``shown`` one per line,
    then one line that counts the rest, so a file of corrupt lines cannot flood the terminal."""
    for message in messages[:shown]:
        click.echo(f"elvira-pddl: warning: {message}", err=True)
    if len(messages) > shown:
        click.echo(f"elvira-pddl: warning: {len(messages) - shown} more lines skipped ({len(messages)} in all)",
                   err=True)


CLUSTER_HELP = ("Evaluate on a Dask cluster: tcp://HOST:PORT (a running scheduler) or local:N (N worker processes "
                "here); needs the distributed extra (docs/distributed.md).")


def check_cluster(cluster: str | None, workers: int | None) -> None:
    """``UsageError`` for a malformed ``--cluster`` address, or one given with ``--workers``."""
    if cluster is None:
        return
    from elvira_pddl.optimize.address import ClusterAddress

    ClusterAddress.parse(cluster)
    if workers is not None:
        raise UsageError("--workers is for the local pool: with --cluster the cluster's workers evaluate "
                         "(local:N for N of them)")


def check_distinct_outputs(outputs: dict[str, object], inputs: dict[str, object] | None = None) -> None:
    """``UsageError`` when two of a command's outputs (option name -> path, None when not given) are one file, or
    an output is one of its inputs: one write would destroy the other."""
    import os

    seen: dict[str, str] = {}
    for name, path in [*(inputs or {}).items(), *outputs.items()]:
        if path is None:
            continue
        real = os.path.realpath(os.fspath(path))  # type: ignore[call-overload]
        if real in seen:
            raise UsageError(f"{name} {path} is also {seen[real]}: give it a path of its own")
        seen[real] = name


def hierarchy_input(hierarchy: str | None) -> str | None:
    """``hierarchy`` (a --hierarchy value: a built-in name or a file) when it names an existing file, else None:
    the input to name in ``check_distinct_outputs``."""
    import os

    return hierarchy if hierarchy is not None and os.path.isfile(hierarchy) else None


def with_options(options: list[Callable]) -> Callable:
    """Apply several click options to a command, in order."""
    def wrap(f: Callable) -> Callable:
        for option in reversed(options):
            f = option(f)
        return f
    return wrap


def read_goal(world: World, goals: tuple[str, ...], tasks_file: str | None, task_name: str | None
              ) -> tuple[Atom, ...]:
    """The goal atoms from ``--goal`` options or from ``--tasks FILE --task NAME`` (empty if neither)."""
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
        if not tasks:
            raise BadInput(f"{tasks_file}: holds no tasks")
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
