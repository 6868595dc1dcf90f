"""Large and degenerate maps: the free-area window, the pooled working grid, mosaics and tiny maps."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import cv2
import numpy as np
import pytest
from anchoring_synthetic import Office

from elvira_pddl.anchoring.extent import free_window, pool_all, pool_max, repeat, working_factor
from elvira_pddl.anchoring.gridmap import OccupancyGrid
from elvira_pddl.anchoring.mosaic import mosaic
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.rooms import segment_free, segment_rooms
from elvira_pddl.anchoring.scoring import score_segmentation
from elvira_pddl.cli import main as cli
from elvira_pddl.errors import BadInput
from elvira_pddl.graphs import is_connected


def run_cli(argv: list[str]) -> int:
    """``elvira-pddl ARGV``: its exit code (output goes to the captured streams)."""
    try:
        cli.main(argv, prog_name="elvira-pddl")
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def same_partition(a: np.ndarray, b: np.ndarray) -> bool:
    """True when two label images split the same pixels into the same parts (labels may differ)."""
    if not np.array_equal(a > 0, b > 0):
        return False
    pairs = np.unique(np.stack([a[a > 0], b[b > 0]]), axis=1)
    return len(np.unique(pairs[0])) == pairs.shape[1] == len(np.unique(pairs[1]))


def upscaled(office: Office, factor: int) -> OccupancyGrid:
    """The drawn office at ``factor`` times its resolution (every pixel repeated)."""
    free = np.repeat(np.repeat(office.grid.free, factor, axis=0), factor, axis=1)
    return OccupancyGrid(free, office.grid.resolution / factor, source="fine")


def room_of(labels: np.ndarray, grid: OccupancyGrid, point: tuple[float, float]) -> int:
    """The label at a room point of the drawn office (world metres)."""
    return int(labels[grid.world_to_pixel(*point)])


# --- the free-area window and the working grid ---------------------------------------------------------------


def test_free_window_is_the_free_bounding_box_with_a_margin_aligned_to_the_grid() -> None:
    free = np.zeros((50, 60), bool)
    free[13:20, 22:41] = True
    assert free_window(free) == (slice(12, 21), slice(21, 42))
    assert free_window(free, align=4) == (slice(12, 21), slice(20, 42))
    free[0, 59] = True  # a free pixel on the map's edge: no margin beyond it
    assert free_window(free) == (slice(0, 21), slice(21, 60))
    assert free_window(np.zeros((5, 7), bool)) == (slice(0, 5), slice(0, 7))


def window(rows: int, cols: int) -> tuple[slice, slice]:
    return slice(0, rows), slice(0, cols)


def test_working_factor_pools_fine_and_oversized_maps_and_refuses_what_does_not_fit() -> None:
    params = SegmentationParams()
    assert working_factor(window(8000, 8000), 0.05, params) == 2  # 64 Mpx > 25 Mpx: pooled to 0.1 m
    assert working_factor(window(4000, 4000), 0.05, params) == 1
    assert working_factor(window(8000, 8000), 0.025, params) == 2  # to the working resolution, 16 Mpx
    assert working_factor(window(100, 100), 0.01, params) == 5
    assert working_factor(window(30, 20), 1e-9, params) == 50_000_000
    small = SegmentationParams(max_work_pixels=100)
    assert working_factor(window(20, 20), 0.05, small) == 2  # 400 px > 100: the smallest factor that fits
    with pytest.raises(BadInput, match="more than the 100"):
        working_factor(window(21, 21), 0.05, small)  # at 0.1 m (the coarsest) 121 px are still too many
    with pytest.raises(BadInput, match="more than the"):
        working_factor(window(20000, 20000), 0.05, params)


def test_pooling_keeps_a_cell_free_only_when_all_its_pixels_are_and_repeat_inverts_it() -> None:
    mask = np.ones((5, 7), bool)
    mask[0, 0] = False
    pooled = pool_all(mask, 2)
    # the last row and column of cells reach past the map's edge: not free
    assert pooled.tolist() == [[False, True, True, False], [True, True, True, False], [False] * 4]
    labels = np.arange(1, 36, dtype=np.uint16).reshape(5, 7)
    assert pool_max(labels, 2)[0].tolist() == [9, 11, 13, 14]
    assert pool_all(mask, 6).tolist() == [[False, False]] and pool_all(mask, 10**8).tolist() == [[False]]
    assert pool_all(np.ones((5, 7), bool), 5).tolist() == [[True, False]]
    back = repeat(pool_max(labels, 2), 2, (5, 7))
    assert back.shape == (5, 7) and back[1, 1] == 9 and back[4, 6] == 35


# --- segmentation: the window, the pooled grid, the memory ---------------------------------------------------


def test_a_map_in_a_sea_of_unknown_space_is_segmented_as_the_map_alone(office: Office) -> None:
    """``segment_rooms`` works in the free window; segmenting the whole padded map gives the same rooms."""
    padded = np.zeros((office.grid.free.shape[0] + 451, office.grid.free.shape[1] + 389), bool)
    padded[137 : 137 + office.grid.free.shape[0], 251 : 251 + office.grid.free.shape[1]] = office.grid.free
    res = office.grid.resolution
    windowed = segment_rooms(OccupancyGrid(padded, res)).labels
    whole = segment_free(padded, res, SegmentationParams()).astype(np.int32)
    assert same_partition(windowed, whole)
    alone = segment_rooms(office.grid).labels
    assert same_partition(windowed[137 : 137 + alone.shape[0], 251 : 251 + alone.shape[1]], alone)
    assert int(windowed.max()) == 5


def test_a_finer_map_is_pooled_to_the_working_grid_with_the_same_rooms(office: Office) -> None:
    fine = upscaled(office, 2)  # 0.025 m per pixel
    pooled = segment_rooms(fine).labels
    direct = segment_rooms(fine, SegmentationParams(working_resolution=fine.resolution)).labels
    coarse = np.repeat(np.repeat(segment_rooms(office.grid).labels, 2, axis=0), 2, axis=1)
    assert (pooled[fine.free] > 0).all() and (pooled[~fine.free] == 0).all()
    assert same_partition(pooled, coarse)  # pooled exactly back to the map at 0.05 m: the same rooms
    score = score_segmentation(pooled, direct)  # the un-pooled segmentation, within tolerance
    assert score.precision >= 0.97 and score.recall >= 0.97 and pooled.max() == direct.max() == 5
    rooms = {name: room_of(pooled, fine, point) for name, point in office.rooms.items()}
    assert len(set(rooms.values())) == len(rooms) and 0 not in rooms.values()


def test_a_map_above_the_working_budget_is_pooled_and_uses_less_memory(office: Office) -> None:
    fine = upscaled(office, 4)  # 960 x 1280 px at 0.0125 m
    unpooled = SegmentationParams(working_resolution=fine.resolution)
    budget = SegmentationParams(max_work_pixels=100_000)  # pooled by 4 to 0.05 m (76,800 px) ...
    tight = SegmentationParams(max_work_pixels=20_000, working_resolution=fine.resolution)  # ... by 8 to 0.1 m
    peaks = {}
    for name, params in (("unpooled", unpooled), ("budget", budget), ("tight", tight)):
        tracemalloc.start()
        labels = segment_rooms(fine, params).labels
        peaks[name] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        rooms = {room_of(labels, fine, point) for point in office.rooms.values()}
        assert len(rooms) == len(office.rooms) and 0 not in rooms, name
        assert (labels[fine.free] > 0).all(), name
    assert peaks["budget"] < 0.6 * peaks["unpooled"]
    assert peaks["tight"] < 0.6 * peaks["unpooled"]  # the map-sized arrays of the refinement remain


# --- mosaics ---------------------------------------------------------------------------------------------------


def test_mosaic_lays_tiles_in_turn_mirrored_apart_and_cut_at_the_edge() -> None:
    a = np.arange(6, dtype=np.int32).reshape(2, 3) + 1
    b = np.full((3, 2), 9, np.int32)
    out = mosaic([a, b], (7, 9), gap=1)
    assert out.shape == (7, 9)
    assert out[0:2, 0:3].tolist() == a.tolist()  # first shelf, first position: as it is
    assert (out[0:3, 4:6] == 9).all()  # second position: the next tile (flipped top-bottom)
    assert out[0:2, 7:9].tolist() == a[:, :2].tolist()  # third: the first tile again, cut at the edge
    assert (out[0:3, 3] == 0).all() and (out[3, :] == 0).all()  # the gaps
    # second shelf (one gap below the highest tile of the first): mirrored left-right
    assert out[4:7, 0:2].tolist() == b[:, ::-1].tolist()
    assert out[4:6, 3:6].tolist() == a[::-1, ::-1].tolist()
    with pytest.raises(ValueError):
        mosaic([], (3, 3))


def test_bench_large_scores_a_mosaic_of_the_maps(office_folder: Path, segmentation_bench, capsys) -> None:
    assert segmentation_bench.main([str(office_folder), "--large", "700", "--gap", "10"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    fields = dict(item.split("=") for item in line.split()[1:])
    assert line.startswith("RESULT large=700 ") and fields["working_resolution"] == "0.05"
    # two whole copies and parts of the others; each whole office has its five rooms
    assert float(fields["precision"]) >= 90.0 and float(fields["recall"]) >= 90.0
    assert int(fields["rooms"].split("/")[0]) >= 10 and float(fields["max_rss_mb"]) > 0


# --- tiny and degenerate maps ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("shape", "value", "resolution", "code"),
    [
        ((1, 1), 255, "0.05", 3),
        ((1, 1), 0, "0.05", 3),
        ((2, 2), 255, "0.05", 3),
        ((2, 2), 255, "0.0001", 3),
        ((10, 10), 0, "0.05", 3),
        ((3, 900), 255, "0.05", 3),  # a 15 cm wide strip: no place for the robot
        ((10, 10), 255, "0.05", 0),  # a 0.5 m free square: one room, one place
        ((200, 200), 255, "0.05", 0),
        ((200, 200), 255, "0.0001", 3),  # 2 cm across
    ],
)
def test_tiny_and_uniform_maps_give_a_world_or_a_one_line_error(tmp_path: Path, capsys, shape, value, resolution,
                                                                code) -> None:
    image, out = tmp_path / "tiny.png", tmp_path / "w.json"
    cv2.imwrite(str(image), np.full(shape, value, np.uint8))
    assert run_cli(["anchor", "map", str(image), "--resolution", resolution, "--out", str(out)]) == code
    captured = capsys.readouterr()
    if code:
        assert len(captured.err.strip().splitlines()) == 1 and "Traceback" not in captured.err
        assert "tiny.png" in captured.err and not out.exists()
    else:
        assert out.is_file() and "1 rooms" in captured.out


def test_a_map_yaml_of_absurdly_fine_resolution_is_refused_in_one_line(tmp_path: Path, capsys) -> None:
    cv2.imwrite(str(tmp_path / "m.png"), np.full((40, 40), 255, np.uint8))
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 1.0e-9\norigin: [0, 0, 0]\n", encoding="utf-8")
    assert run_cli(["anchor", "map", str(tmp_path / "m.yaml"), "--out", str(tmp_path / "w.json")]) == 3
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "m.yaml" in err


def test_large_rooms_get_places_from_a_sample_and_connections_from_a_coarser_graph(office: Office,
                                                                                   monkeypatch) -> None:
    """Rooms larger than the sample and graph budgets (here made tiny) still get valid places and lengths."""
    from elvira_pddl.anchoring import places

    rooms = segment_rooms(office.grid)
    full = places.anchor_places(office.grid, rooms).world
    monkeypatch.setattr(places, "_SAMPLE_PIXELS", 2000)
    small = places.anchor_places(office.grid, rooms, places.PlaceParams(graph_cells=500)).world
    assert {p.room for p in small.places.values()} == {p.room for p in full.places.values()}
    assert is_connected(small.graph())
    free = office.grid.free
    for place in small.places.values():
        row, col = office.grid.world_to_pixel(place.x, place.y)
        assert free[row, col] and rooms.labels[row, col] == int(place.room[1:])
    # the coarsest graph cell: the whole map's window over 500 cells, 13 px or 0.65 m; places snap to a cell
    cell = np.ceil(np.sqrt(free.size / 500)) * office.grid.resolution
    for link in small.connections:
        a, b = small.places[link.a], small.places[link.b]
        assert link.length >= np.hypot(a.x - b.x, a.y - b.y) - 2 * cell  # geodesic: not below straight
