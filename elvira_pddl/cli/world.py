"""``world``: generate, summarise and export world files."""

from __future__ import annotations

import json

import click

from elvira_pddl.cli.types import SEED


@click.group()
def world() -> None:
    """Generate and inspect world files."""


@world.command("generate")
@click.option("--rooms", required=True, type=click.IntRange(1), help="Number of rooms (offices and corridors).")
@click.option("--seed", required=True, type=SEED)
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
