"""``anchor`` commands: build a world from a map, and put the boxes seen by the camera into a world.

Registered in the main CLI as ``elvira-pddl anchor ...``; standalone: ``python -m elvira_pddl.anchoring.cli``.
Errors are ``BadInput`` (exit 3) and ``UsageError`` (exit 2); ``main`` prints them on one line.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import click
import cv2
import numpy as np

from elvira_pddl.anchoring.anchors import AnchorStore, BoxAnchoring, boxes_in_world
from elvira_pddl.anchoring.boxes import BoxTracker
from elvira_pddl.anchoring.gridmap import IMAGE_SUFFIXES, load_map
from elvira_pddl.anchoring.observations import load_box_config, read_observations
from elvira_pddl.anchoring.places import AnchoredMap, anchor_places
from elvira_pddl.anchoring.render import save_labels, save_render
from elvira_pddl.anchoring.rooms import segment_rooms
from elvira_pddl.errors import ElviraError, UsageError
from elvira_pddl.world import load_world, save_world

PathArg = click.Path(path_type=Path, dir_okay=False)


@click.group("anchor")
def anchor() -> None:
    """Anchoring: from an occupancy grid map and camera frames to a world file."""


def anchor_map_file(map_path: Path, resolution: float | None) -> AnchoredMap:
    """Load a map (YAML, or bare image with ``resolution``), segment it and anchor its places."""
    is_image = map_path.suffix.lower() in IMAGE_SUFFIXES
    if is_image and resolution is None:
        raise UsageError(f"{map_path}: a bare image needs --resolution (metres per pixel)")
    if not is_image and resolution is not None:
        raise UsageError("--resolution is only for bare images; a map YAML gives its own")
    grid = load_map(map_path, resolution)
    return anchor_places(grid, segment_rooms(grid))


@anchor.command("map")
@click.argument("map_path", metavar="MAP", type=PathArg)
@click.option("--resolution", type=float, help="Metres per pixel of a bare PNG/PGM map.")
@click.option("--out", required=True, type=PathArg, help="World file to write.")
@click.option("--render", type=PathArg, help="PNG picture of rooms, places and connections.")
@click.option("--labels", type=PathArg, help="16-bit PNG of the segmentation (room k = value k, 0 = none).")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON summary instead of a text line.")
def map_command(
    map_path: Path, resolution: float | None, out: Path, render: Path | None, labels: Path | None, as_json: bool
) -> None:
    """Segment MAP (map_server YAML, or PNG/PGM with --resolution) into rooms and write the world."""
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
        "rooms": anchored.rooms.count,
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


@anchor.command("boxes")
@click.argument("world_path", metavar="WORLD", type=PathArg)
@click.option("--observations", required=True, type=PathArg, help="JSON-lines file of camera frames.")
@click.option("--out", required=True, type=PathArg, help="World file to write.")
@click.option("--config", type=PathArg, help="YAML with camera, colours, same_box, min_pixels.")
@click.option("--map", "map_path", type=PathArg, help="The world's map, to find each box's room exactly.")
@click.option("--resolution", type=float, help="Metres per pixel when --map is a bare image.")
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
    """Anchor the boxes seen in the observation frames and write WORLD with them."""
    world = load_world(world_path)
    settings = load_box_config(config)
    frames, problems = read_observations(observations)
    pipeline = BoxAnchoring(
        settings.camera, BoxTracker(settings.colours, settings.min_pixels), AnchorStore(settings.same_box)
    )
    events = []
    for frame in frames:
        image = cv2.imread(str(frame.image), cv2.IMREAD_COLOR) if frame.image.is_file() else None
        if image is None:
            problems.append(f"{observations}:{frame.line}: cannot read image {frame.image}; line skipped")
            continue
        events.extend(pipeline.observe(frame.t, frame.pose, image))
    for problem in problems:
        click.echo(problem, err=True)
    anchors = pipeline.store.anchors
    room_of = None
    if map_path is not None:
        anchored = anchor_map_file(map_path, resolution)
        room_of = {}
        for anchor_id, a in anchors.items():
            row, col = anchored.grid.world_to_pixel(a.x, a.y)
            room = _room_near(anchored.rooms.labels, row, col, round(0.5 / anchored.grid.resolution))
            if room:
                room_of[anchor_id] = f"r{room}"
    result = boxes_in_world(world, anchors, room_of)
    save_world(result, out)
    summary = {
        "world": str(out),
        "frames": len(frames),
        "skipped": len(problems),
        "boxes": {
            b.id: {"colour": b.colour, "at": b.at, "sightings": anchors[b.id].sightings}
            for b in result.boxes.values()
        },
        "events": {kind: sum(e.kind == kind for e in events) for kind in ("find", "track", "reacquire")},
    }
    if as_json:
        click.echo(json.dumps(summary))
    else:
        where = ", ".join(f"{b.id} ({b.colour}) at {b.at}" for b in result.boxes.values()) or "no boxes"
        click.echo(f"{out}: {where}; {len(frames) - len(problems)} frames used, {len(problems)} skipped")


def _room_near(labels: np.ndarray, row: int, col: int, radius: int) -> int:
    """The room at (row, col), or the most common room within ``radius`` pixels (boxes stand on obstacles)."""
    top, left = max(0, row - radius), max(0, col - radius)
    window = labels[top : row + radius + 1, left : col + radius + 1]
    if window.size == 0:
        return 0
    if 0 <= row < labels.shape[0] and 0 <= col < labels.shape[1] and labels[row, col]:
        return int(labels[row, col])
    counts = np.bincount(window.ravel())
    counts[0] = 0
    return int(np.argmax(counts)) if counts.any() else 0


def main(argv: list[str] | None = None) -> int:
    """Run the ``anchor`` group standalone; one-line errors, exit codes as in ``elvira_pddl.errors``."""
    try:
        result = anchor.main(args=argv, prog_name="anchor", standalone_mode=False)
    except ElviraError as exc:
        click.echo(f"error: {exc}", err=True)
        return exc.exit_code
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except click.exceptions.Abort:
        click.echo("error: aborted", err=True)
        return 1
    return result if isinstance(result, int) else 0


if __name__ == "__main__":
    sys.exit(main())
