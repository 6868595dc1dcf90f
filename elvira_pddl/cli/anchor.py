"""``anchor``: build a world from an occupancy grid map, and put the boxes seen by the camera into a world.

Errors are ``BadInput`` (exit 3) and ``UsageError`` (exit 2), printed on one line by the CLI's boundary.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import click

from elvira_pddl.cli.help import EPILOG, FIGURE_HELP
from elvira_pddl.cli.options import check_distinct_outputs, warn_skipped
from elvira_pddl.cli.types import OUTPUT_FILE, RESOLUTION

PathArg = click.Path(path_type=Path)


@click.group("anchor", epilog=EPILOG)
def anchor() -> None:
    """Anchoring: from an occupancy grid map and camera frames to a world file."""


@anchor.command("map", epilog=EPILOG)
@click.argument("map_path", metavar="MAP", type=PathArg)
@click.option("--resolution", type=RESOLUTION, help="Metres per pixel of a bare PNG/PGM map.")
@click.option("--out", required=True, type=OUTPUT_FILE, help="World file to write.")
@click.option("--render", type=OUTPUT_FILE,
              help=f"Picture of the rooms (with their ids), places and connections, a key and a scale bar. "
                   f"{FIGURE_HELP}")
@click.option("--labels", type=OUTPUT_FILE,
              help="16-bit PNG of the segmentation, the map's size (room k = value k, 0 = none: looks black in a "
                   "viewer), and beside it STEM.preview.png in colour.")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON summary instead of a text line.")
def map_command(
    map_path: Path, resolution: float | None, out: Path, render: Path | None, labels: Path | None, as_json: bool
) -> None:
    """Segment MAP (map_server YAML, or PNG/PGM with --resolution) into rooms and write the world."""
    from elvira_pddl.anchoring.gridmap import map_image
    from elvira_pddl.anchoring.mapfile import anchor_map_file
    from elvira_pddl.anchoring.render import preview_path, save_labels, save_render
    from elvira_pddl.errors import UsageError
    from elvira_pddl.figures import figure_format
    from elvira_pddl.world import save_world

    if render is not None:
        figure_format(render)
    if labels is not None and Path(labels).suffix.lower() != ".png":
        raise UsageError(f"{labels}: --labels writes a 16-bit PNG: give it a name ending in .png")
    check_distinct_outputs({"--out": out, "--render": render, "--labels": labels,
                            "--labels' preview": preview_path(labels) if labels is not None else None},
                           {"MAP": map_path, "MAP's image": map_image(map_path)})
    start = time.perf_counter()
    anchored = anchor_map_file(map_path, resolution)
    world = anchored.world
    assert world is not None
    save_world(world, out)
    if render is not None:
        save_render(anchored, render)
    if labels is not None:
        save_labels(anchored, labels)
    kinds = [p.kind for p in world.places.values()]
    summary = {
        "world": str(out),
        "rooms": len(world.rooms()),
        "places": len(kinds),
        "doors": kinds.count("door"),
        "connections": len(world.connections),
        "robot": world.robot,
        "seconds": round(time.perf_counter() - start, 3),
    }
    if as_json:
        click.echo(json.dumps(summary))
    else:
        click.echo(
            f"{out}: {summary['rooms']} rooms, {summary['places']} places ({summary['doors']} doors), "
            f"{summary['connections']} connections, robot at {world.robot}"
        )


@anchor.command("boxes", epilog=EPILOG)
@click.argument("world_path", metavar="WORLD", type=PathArg)
@click.option("--observations", required=True, type=PathArg, help="JSON-lines file of camera frames.")
@click.option("--out", required=True, type=OUTPUT_FILE, help="World file to write: WORLD with the boxes seen.")
@click.option("--config", type=PathArg, help="YAML with camera, colours, same_box, min_pixels.")
@click.option("--map", "map_path", type=PathArg, help="The world's map, to find each box's room exactly.")
@click.option("--resolution", type=RESOLUTION, help="Metres per pixel when --map is a bare image.")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON summary instead of a text line.")
def boxes_command(
    world_path: Path,
    observations: Path,
    out: Path,
    config: Path | None,
    map_path: Path | None,
    resolution: float | None,
    as_json: bool,
) -> None:
    """Anchor the boxes seen in the observation frames into WORLD and write the result to --out (WORLD itself is
    not changed)."""
    import cv2

    from elvira_pddl.anchoring.anchors import AnchorStore, BoxAnchoring, box_ids, boxes_in_world
    from elvira_pddl.anchoring.boxes import BoxTracker
    from elvira_pddl.anchoring.gridmap import map_image
    from elvira_pddl.anchoring.imageio import read_image
    from elvira_pddl.anchoring.mapfile import anchor_map_file, room_near
    from elvira_pddl.anchoring.observations import load_box_config, read_observations
    from elvira_pddl.errors import BadInput
    from elvira_pddl.world import load_world, save_world

    check_distinct_outputs({"--out": out}, {"WORLD": world_path, "--observations": observations, "--config": config,
                                            "--map": map_path, "--map's image": map_image(map_path)})
    world = load_world(world_path)
    settings = load_box_config(config)
    frames, problems = read_observations(observations)
    pipeline = BoxAnchoring(
        settings.camera, BoxTracker(settings.colours, settings.min_pixels), AnchorStore(settings.same_box)
    )
    events = []
    used = 0
    for frame in frames:
        try:
            image = read_image(frame.image, cv2.IMREAD_COLOR)
        except BadInput as exc:
            problems.append(f"{observations}:{frame.line}: {exc}; line skipped")
            continue
        used += 1
        events.extend(pipeline.observe(frame.t, frame.pose, image))
    warn_skipped(problems)
    anchors = pipeline.store.anchors
    room_of = None
    if map_path is not None:
        anchored = anchor_map_file(map_path, resolution)
        room_of = {}
        for anchor_id, a in anchors.items():
            row, col = anchored.grid.world_to_pixel(a.x, a.y)
            room = room_near(anchored.rooms.labels, row, col, round(0.5 / anchored.grid.resolution))
            if room:
                room_of[anchor_id] = f"r{room}"
    result = boxes_in_world(world, anchors, room_of)
    anchor_of = {box: anchor_id for anchor_id, box in box_ids(world, anchors).items()}
    save_world(result, out)
    summary = {
        "world": str(out),
        "frames": len(frames),
        "skipped": len(problems),
        "boxes": {
            b.id: {"colour": b.colour, "at": b.at, "sightings": anchors[anchor_of[b.id]].sightings}
            for b in result.boxes.values()
        },
        "events": {kind: sum(e.kind == kind for e in events) for kind in ("find", "track", "reacquire")},
    }
    if as_json:
        click.echo(json.dumps(summary))
    else:
        where = ", ".join(f"{b.id} ({b.colour}) at {b.at}" for b in result.boxes.values()) or "no boxes"
        click.echo(f"{out}: {where}; {used} frames used, {len(problems)} lines skipped")
