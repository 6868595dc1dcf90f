"""``world``: generate, summarise and export world files."""

from __future__ import annotations

import json

import click

from elvira_pddl.cli.types import SEED
from elvira_pddl.errors import UsageError


@click.group()
def world() -> None:
    """Generate and inspect world files."""


@world.command("generate")
@click.option("--rooms", required=True, type=click.IntRange(1),
              help="Number of rooms (offices and corridors); with --campus, rooms a floor.")
@click.option("--seed", required=True, type=SEED)
@click.option("--places", type=click.IntRange(1), help="Target number of places (default: 4-10 per room).")
@click.option("--boxes", default=5, show_default=True, type=click.IntRange(0))
@click.option("--campus", is_flag=True, help="A campus: buildings of several floors, stairs, lifts, outdoor paths.")
@click.option("--buildings", type=click.IntRange(1), help="With --campus: number of buildings.")
@click.option("--floors", type=click.IntRange(1), help="With --campus: floors a building.")
@click.option("--name", help="The world's name.")
@click.option("--out", required=True, type=click.Path())
def world_generate(rooms: int, seed: int, places: int | None, boxes: int, campus: bool, buildings: int | None,
                   floors: int | None, name: str | None, out: str) -> None:
    """Generate a seeded office-building world, or with --campus a campus of buildings."""
    from elvira_pddl.world import save_world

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
    summary = f"{len(w.places)} places, {len(w.rooms())} rooms, {len(w.connections)} connections, {len(w.boxes)} boxes"
    if campus:
        summary = f"{buildings} buildings of {floors} floors, " + summary
    click.echo(f"wrote {out}: {summary}")


@world.command("show")
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--json", "as_json", is_flag=True)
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
        click.echo(f"{key:>15}: {value}")


@world.command("graphml")
@click.argument("world_file", metavar="WORLD", type=click.Path())
@click.option("--out", required=True, type=click.Path())
def world_graphml(world_file: str, out: str) -> None:
    """Export the place graph as GraphML."""
    from elvira_pddl.world import load_world

    load_world(world_file).to_graphml(out)
    click.echo(f"wrote {out}")
