"""``tasks``: task files of random tasks, one-box or multi-box."""

from __future__ import annotations

import click
from click.core import ParameterSource

from elvira_pddl.cli.help import EPILOG
from elvira_pddl.cli.options import check_distinct_outputs
from elvira_pddl.cli.types import OUTPUT_FILE, SEED
from elvira_pddl.errors import UsageError


@click.group(epilog=EPILOG)
def tasks() -> None:
    """Task files: draw random tasks for a world."""


@tasks.command("generate", epilog=EPILOG)
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--random", "count", required=True, type=click.IntRange(1, 100_000), help="How many tasks.")
@click.option("--max-boxes", default=1, show_default=True, type=click.IntRange(1, 10),
              help="Up to this many boxes a task: 2 or more adds multi-box tasks (move k boxes, a tower of k, "
                   "clear a room).")
@click.option("--min-boxes", default=2, show_default=True, type=click.IntRange(2, 10),
              help="At least this many boxes in a multi-box task.")
@click.option("--kind", "kinds", multiple=True,
              type=click.Choice(["stack", "fetch", "goto", "move", "tower", "clear"]),
              help="Only tasks of these kinds (repeat for more; default: every kind the options allow).")
@click.option("--seed", required=True, type=SEED, help="Random seed: the same world and seed give the same tasks.")
@click.option("--out", required=True, type=OUTPUT_FILE, help="Task file (JSON) to write.")
def tasks_generate(world_file: str, count: int, max_boxes: int, min_boxes: int, kinds: tuple[str, ...], seed: int,
                   out: str) -> None:
    """Draw random tasks for WORLD and write them as a task file."""
    import numpy as np

    from elvira_pddl.taskgen import MULTI_KINDS, TaskKind, random_tasks
    from elvira_pddl.tasks import save_tasks
    from elvira_pddl.world import load_world

    chosen = [TaskKind(k) for k in kinds] or None
    multi = [k.value for k in chosen or () if k in MULTI_KINDS]
    if multi and max_boxes < 2:
        raise UsageError(f"--kind {multi[0]} is a multi-box kind: it needs --max-boxes 2 or more")
    if click.get_current_context().get_parameter_source("min_boxes") is ParameterSource.COMMANDLINE:
        if max_boxes < 2:
            raise UsageError("--min-boxes is for multi-box tasks: it needs --max-boxes 2 or more")
        if min_boxes > max_boxes:
            raise UsageError(f"--min-boxes {min_boxes} is more than --max-boxes {max_boxes}")
    check_distinct_outputs({"--out": out}, {"WORLD": world_file})
    world = load_world(world_file)
    drawn = random_tasks(world, count, np.random.default_rng(seed), max_boxes=max_boxes, kinds=chosen,
                         min_boxes=min(min_boxes, max_boxes) if max_boxes >= 2 else 2)
    save_tasks(out, drawn)
    click.echo(f"wrote {out}: {len(drawn)} tasks ({', '.join(t.name for t in drawn[:5])}"
               f"{', ...' if len(drawn) > 5 else ''})")
