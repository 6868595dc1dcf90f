"""The pictures of an anchored map: the ``--render`` figure (room ids, a key outside the map, a scale bar, axes
in metres) and the ``--labels`` colour preview beside the 16-bit label image."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from elvira_pddl.anchoring.mapfile import anchor_map_file
from elvira_pddl.anchoring.render import map_figure, preview_path, save_labels


@pytest.fixture
def anchored(tmp_path: Path, office):
    path = tmp_path / "office.png"
    cv2.imwrite(str(path), office.image)
    return anchor_map_file(path, 0.05)


def test_the_render_names_every_room_keys_the_colours_and_has_a_scale_bar(anchored) -> None:
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    fig = map_figure(anchored)
    fig.canvas.draw()
    (ax,) = fig.axes
    count = anchored.rooms.count
    assert {t.get_text() for t in ax.texts} >= {f"r{k}" for k in range(1, count + 1)}
    legend = ax.get_legend()
    names = [t.get_text() for t in legend.get_texts()]
    assert names[:3] == ["a room (one colour each, id at its centre)", "free space in no room", "obstacle or unknown"]
    assert {"door", "room centre", "connection"} <= set(names)
    renderer = fig.canvas.get_renderer()
    assert legend.get_window_extent(renderer).x0 >= ax.get_window_extent(renderer).x1  # the key is off the map
    bars = [a for a in ax.artists if isinstance(a, AnchoredSizeBar)]
    assert len(bars) == 1
    cols = anchored.rooms.labels.shape[1]
    x0, x1 = ax.get_xlim()
    assert x1 - x0 == pytest.approx(cols * anchored.grid.resolution)  # metres, not pixels
    assert ax.get_xlabel() == "x [m]" and f"{count} rooms" in ax.get_title()
    scatter_points = sum(len(c.get_offsets()) for c in ax.collections)
    assert scatter_points == len(anchored.world.places)


def test_the_labels_come_with_a_colour_preview(anchored, tmp_path: Path) -> None:
    labels = tmp_path / "labels.png"
    save_labels(anchored, labels)
    data = cv2.imread(str(labels), cv2.IMREAD_UNCHANGED)
    preview = cv2.imread(str(preview_path(labels)), cv2.IMREAD_COLOR)
    assert preview_path(labels).name == "labels.preview.png"
    assert data.dtype == np.uint16 and preview.shape[:2] == data.shape
    # one colour per room: pixels of one label share a colour, and two rooms never do
    colours = {k: {tuple(p) for p in preview[data == k]} for k in range(1, anchored.rooms.count + 1)}
    assert all(len(c) == 1 for c in colours.values())
    assert len({next(iter(c)) for c in colours.values()}) == anchored.rooms.count
    assert preview.std() > 20  # visibly coloured, unlike the 16-bit data
