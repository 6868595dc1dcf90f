"""``world``: generate, summarise, draw, and convert world files (GraphML both ways)."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import click

from elvira_pddl.cli.help import EPILOG, FIGURE_HELP
from elvira_pddl.cli.options import check_distinct_outputs, hierarchy_input
from elvira_pddl.cli.types import OUTPUT_FILE, SEED
from elvira_pddl.errors import UsageError

if TYPE_CHECKING:
    from elvira_pddl.world import World


@click.group(epilog=EPILOG)
def world() -> None:
    """Generate, inspect, draw and convert world files."""


def _count(n: int, noun: str, plural: str = "") -> str:
    """``n`` and ``noun``, in the plural (``plural``, or ``noun`` + "s") unless ``n`` is 1."""
    return f"{n} {noun if n == 1 else plural or noun + 's'}"


def _sizes(w: World) -> str:
    """A world's places, rooms, connections and boxes, counted for a command's one-line report."""
    return ", ".join(_count(*counted) for counted in ((len(w.places), "place"), (len(w.rooms()), "room"),
                                                     (len(w.connections), "connection"),
                                                     (len(w.boxes), "box", "boxes")))


@world.command("generate", epilog=EPILOG)
@click.option("--rooms", required=True, type=click.IntRange(1),
              help="Number of rooms (offices and corridors); with --campus, rooms a floor.")
@click.option("--seed", required=True, type=SEED, help="Random seed: the same seed and sizes give the same world.")
@click.option("--places", type=click.IntRange(1), help="Target number of places, kept to 4-10 per room (default: 4-10 per room, drawn).")
@click.option("--boxes", default=5, show_default=True, type=click.IntRange(0), help="Number of boxes.")
@click.option("--campus", is_flag=True, help="A campus: buildings of several floors, stairs, lifts, outdoor paths.")
@click.option("--buildings", type=click.IntRange(1), help="With --campus: number of buildings.")
@click.option("--floors", type=click.IntRange(1), help="With --campus: floors a building.")
@click.option("--name", help="The world's name (default: derived from the sizes and seed).")
@click.option("--out", required=True, type=OUTPUT_FILE, help="World file (JSON) to write.")
def world_generate(rooms: int, seed: int, places: int | None, boxes: int, campus: bool, buildings: int | None,
                   floors: int | None, name: str | None, out: str) -> None:
    """Generate a seeded office-building world, or with --campus a campus of buildings."""
    from elvira_pddl.errors import BadInput
    from elvira_pddl.world import check_text, save_world

    if name is not None:
        try:
            check_text(name, "--name")  # what the world file's reader checks: never write a world it refuses
        except BadInput as exc:
            raise UsageError(str(exc)) from None
    if campus:
        if buildings is None or floors is None:
            raise UsageError("--campus needs --buildings B and --floors F")
        if places is not None:
            raise UsageError("--places is for office worlds; a campus has 5-11 places a room")
        from elvira_pddl.campus import generate_campus

        w = generate_campus(buildings, floors, rooms, seed, boxes, name)
    else:
        if buildings is not None or floors is not None:
            raise UsageError("--buildings and --floors need --campus")
        from elvira_pddl.generator import generate_world

        w = generate_world(rooms, seed, places, boxes, name)
    save_world(w, out)
    summary = _sizes(w)
    if buildings is not None and floors is not None:  # a campus
        summary = f"{_count(buildings, 'building')} of {_count(floors, 'floor')}, " + summary
    click.echo(f"wrote {out}: {summary}")


@world.command("show", epilog=EPILOG)
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object (name, version, places, rooms, connections, boxes, robot, connected, "
                   "total_length_m, stacks, kinds).")
def world_show(world_file: str, as_json: bool) -> None:
    """Summarise a world file."""
    from elvira_pddl.world import load_world, world_summary

    summary = world_summary(load_world(world_file))
    if as_json:
        click.echo(json.dumps(summary))
        return
    for key, value in summary.items():
        if key == "stacks":
            value = "; ".join(" ".join(s) for s in value) or "-"
        elif key == "kinds":
            value = ", ".join(f"{kind} {count}" for kind, count in value.items())
        click.echo(f"{key:>15}: {value}")


@world.command("graphml", epilog=EPILOG)
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--out", required=True, type=OUTPUT_FILE,
              help="GraphML file to write (every place, connection, box stack, colour and the world version: "
                   "'world import-graphml' reads it back unchanged).")
def world_graphml(world_file: str, out: str) -> None:
    """Export WORLD as GraphML (the place graph with rooms, kinds, box stacks, lengths)."""
    from elvira_pddl.graphml import write_graphml
    from elvira_pddl.world import load_world

    check_distinct_outputs({"--out": out}, {"WORLD": world_file})
    write_graphml(load_world(world_file), out)
    click.echo(f"wrote {out}")


@world.command("import-graphml", epilog=EPILOG)
@click.argument("graphml_file", metavar="GRAPHML", type=click.Path())
@click.option("--out", required=True, type=OUTPUT_FILE, help="World file (JSON) to write.")
def world_import_graphml(graphml_file: str, out: str) -> None:
    """Read a world back from GRAPHML (as 'world graphml' writes it, or from another tool: every node needs
    x, y and room, the graph a robot attribute)."""
    from elvira_pddl.graphml import read_graphml
    from elvira_pddl.world import save_world

    check_distinct_outputs({"--out": out}, {"GRAPHML": graphml_file})
    w = read_graphml(graphml_file)
    save_world(w, out)
    click.echo(f"wrote {out}: {_sizes(w)}")


@world.command("render", epilog=EPILOG)
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--hierarchy", default="rooms", show_default=True,
              help="flat, rooms, groups, site (a campus: rooms, floors, buildings), community, or a hierarchy JSON "
                   "file (e.g. the one 'optimize' wrote).")
@click.option("--level", default=1, show_default=True, type=click.IntRange(0),
              help="The level whose clusters colour the places (0: no clusters).")
@click.option("--plan", "plan_file", type=click.Path(), default=None,
              help="A plan to draw as a route: the output of 'plan --json' saved to a file.")
@click.option("--out", required=True, type=OUTPUT_FILE, help=f"Picture to write. {FIGURE_HELP}")
def world_render(world_file: str, hierarchy: str, level: int, plan_file: str | None, out: str) -> None:
    """Draw WORLD's place graph at its coordinates, coloured by the clusters of one level of a hierarchy, with
    a plan's route on top."""
    from elvira_pddl.figures import figure_format
    from elvira_pddl.hierarchy.baselines import resolve_any_hierarchy
    from elvira_pddl.hierarchy.picture import read_plan_file, render_world
    from elvira_pddl.world import load_world

    figure_format(out)
    check_distinct_outputs({"--out": out}, {"WORLD": world_file, "--hierarchy": hierarchy_input(hierarchy), "--plan": plan_file})
    w = load_world(world_file)
    h = resolve_any_hierarchy(w, hierarchy)
    plan = read_plan_file(plan_file, w) if plan_file else None
    render_world(w, h, out, level, plan)
    clusters = h.levels[min(level, h.top)].graph.number_of_nodes()
    route = f", a plan of {len(plan)} actions" if plan else ""
    click.echo(f"wrote {out}: {len(w.places)} places, level {level} of {h.name} ({clusters} clusters){route}")
