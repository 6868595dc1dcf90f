"""Pictures of an anchored map (``anchor map --render`` and ``--labels``).

* ``map_figure``: a matplotlib Figure of the segmentation in metres: each room in its own light colour with its
  id (``r1``, ``r2``, ...) written at its centre, obstacles and unknown space dark, free space in no room light
  grey; the connections as lines and the places as markers by kind; a key to the right of the map and a scale
  bar. With a map yaw of 0 the axes are the world's x and y; otherwise metres along the image's columns and rows.
* ``save_labels``: the segmentation as a 16-bit PNG of the map's size (room k has the value k, 0 is no room:
  data for programs; an image viewer shows it almost black), and beside it ``STEM.preview.png``, the same
  labels in the render's colours for people.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from elvira_pddl.anchoring.imageio import write_png_atomic
from elvira_pddl.anchoring.places import AnchoredMap
from elvira_pddl.figures import legend_outside, pyplot, save_figure

#: BGR colours of the place kinds.
KIND_COLOURS = {"room-centre": (0, 0, 200), "door": (200, 80, 0), "place": (0, 140, 0)}
KIND_MARKERS = {"room-centre": ("s", "room centre"), "door": ("D", "door"), "place": ("o", "other place")}
OBSTACLE_BGR = (60, 60, 60)
NO_ROOM_BGR = (215, 215, 215)
#: rooms get their id written up to this many rooms
MAX_ROOM_LABELS = 400


def room_colours(count: int) -> np.ndarray:
    """``count + 1`` BGR colours: index 0 (no room) light grey, rooms in well-spread light hues."""
    hues = (np.arange(count + 1) * 0.618034 % 1.0 * 179).astype(np.uint8)
    hsv = np.stack([hues, np.full_like(hues, 90), np.full_like(hues, 235)], axis=1)[None]
    colours = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0]
    colours[0] = NO_ROOM_BGR
    return colours


def label_preview(anchored: AnchoredMap) -> np.ndarray:
    """BGR picture of the map's size: rooms in their colours, obstacles dark, free space in no room grey."""
    image = room_colours(anchored.rooms.count)[anchored.rooms.labels]
    image[~anchored.grid.free] = OBSTACLE_BGR
    return image


def _rgb(bgr: Any) -> tuple[float, float, float]:
    b, g, r = (int(v) for v in bgr)
    return r / 255.0, g / 255.0, b / 255.0


def _nice_length(span: float) -> float:
    """A round length (1, 2 or 5 times a power of ten) near a fifth of ``span``."""
    target = max(span / 5.0, 1e-9)
    power = 10 ** math.floor(math.log10(target))
    return next(m * power for m in (5, 2, 1) if m * power <= target)


def map_figure(anchored: AnchoredMap) -> Any:
    """The matplotlib Figure of the anchored map (see the module docstring)."""
    from matplotlib.offsetbox import AnchoredText
    from matplotlib.patches import Patch
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    plt = pyplot()
    grid, labels = anchored.grid, anchored.rooms.labels
    rows, cols = labels.shape
    res = grid.resolution
    ox, oy, yaw = grid.origin
    shift = (ox, oy) if yaw == 0 else (0.0, 0.0)

    def point(row: float, col: float) -> tuple[float, float]:
        return shift[0] + (col + 0.5) * res, shift[1] + (rows - row - 0.5) * res

    width_m, height_m = cols * res, rows * res
    fig_w = 11.0
    fig_h = min(11.0, max(4.0, fig_w * 0.7 * height_m / max(width_m, 1e-9) + 1.0))
    fig, ax = plt.subplots(figsize=(fig_w, fig_h), dpi=110)
    picture = cv2.cvtColor(label_preview(anchored), cv2.COLOR_BGR2RGB)
    ax.imshow(picture, extent=(shift[0], shift[0] + width_m, shift[1], shift[1] + height_m), origin="upper",
              interpolation="nearest")
    world = anchored.world
    if world is not None:
        for link in world.connections:
            (ra, ca), (rb, cb) = anchored.pixels[link.a], anchored.pixels[link.b]
            (xa, ya), (xb, yb) = point(ra, ca), point(rb, cb)
            ax.plot([xa, xb], [ya, yb], color="0.35", lw=0.8, zorder=2)
        ax.plot([], [], color="0.35", lw=0.8, label="connection")
        for kind, (marker, label) in KIND_MARKERS.items():
            ids = [pid for pid in anchored.pixels if world.places[pid].kind == kind]
            if ids:
                xy = [point(*anchored.pixels[pid]) for pid in ids]
                ax.scatter([x for x, _ in xy], [y for _, y in xy], s=18, marker=marker,
                           color=_rgb(KIND_COLOURS[kind]), edgecolors="white", linewidths=0.4, zorder=3, label=label)
    count = anchored.rooms.count
    if 0 < count <= MAX_ROOM_LABELS:
        font = max(5.0, min(10.0, 160.0 / math.sqrt(count)))
        flat = labels.ravel()
        r_idx, c_idx = np.indices(labels.shape)
        n = np.bincount(flat, minlength=count + 1)
        mean_r = np.bincount(flat, weights=r_idx.ravel(), minlength=count + 1)
        mean_c = np.bincount(flat, weights=c_idx.ravel(), minlength=count + 1)
        for room in range(1, count + 1):
            if n[room]:
                x, y = point(mean_r[room] / n[room], mean_c[room] / n[room])
                ax.annotate(f"r{room}", (x, y), xytext=(0, 5), textcoords="offset points", fontsize=font,
                            ha="center", va="bottom", zorder=4,
                            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})
    handles, names = ax.get_legend_handles_labels()
    colours = room_colours(max(count, 3))
    handles = [Patch(facecolor=_rgb(colours[1]), edgecolor="0.5"), Patch(facecolor=_rgb(NO_ROOM_BGR), edgecolor="0.5"),
               Patch(facecolor=_rgb(OBSTACLE_BGR)), *handles]
    names = ["a room (one colour each, id at its centre)", "free space in no room", "obstacle or unknown", *names]
    legend_outside(ax, handles, names, title="key")
    bar = _nice_length(width_m)
    ax.add_artist(AnchoredSizeBar(ax.transData, bar, f"{bar:g} m", loc="lower left", pad=0.4, sep=3,
                                  frameon=True, size_vertical=max(res, height_m / 200)))
    if yaw == 0:
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        ax.set_xlabel("metres along the image's columns")
        ax.set_ylabel("metres along the image's rows (up)")
        ax.add_artist(AnchoredText(f"map yaw {yaw:.3g} rad", loc="upper right", prop={"size": 7}))
    ax.set_aspect("equal")
    places = len(world.places) if world is not None else 0
    doors = sum(p.kind == "door" for p in world.places.values()) if world is not None else 0
    links = len(world.connections) if world is not None else 0
    ax.set_title(f"{Path(grid.source).name}: {count} rooms, {places} places ({doors} doors), {links} connections"
                 f"  ({res:g} m per pixel)", fontsize=10)
    fig.tight_layout()
    return fig


def save_render(anchored: AnchoredMap, path: str | Path) -> None:
    """Write ``map_figure`` to ``path`` (PNG, SVG or PDF by the suffix), atomically."""
    save_figure(map_figure(anchored), path)


def preview_path(path: str | Path) -> Path:
    """Where ``save_labels`` writes the colour preview of a label image at ``path``."""
    target = Path(path)
    return target.with_name(f"{target.stem}.preview.png")


def save_labels(anchored: AnchoredMap, path: str | Path) -> None:
    """Write the segmentation as a 16-bit PNG of the map's size (0 off the rooms, room k as value k), and its
    colour preview at ``preview_path(path)``."""
    write_png_atomic(path, anchored.rooms.labels.astype(np.uint16))
    write_png_atomic(preview_path(path), label_preview(anchored))
