"""Room-segmentation benchmark (protocol of the IPA benchmark, see docs/anchoring.md).

Usage: python bench/segmentation.py MAPS_DIR [--furnished] [--resolution 0.05]
                                     [--resolution-scale K [--downsample nearest|min]]
                                     [--robustness [--seed S]] [--param NAME=VALUE ...]
       python bench/segmentation.py MAPS_DIR --large SIZE [--furnished] [--gap G] [--param NAME=VALUE ...]

Scores every ``NAME.png`` that has a ``NAME_gt_segmentation.png`` beside it (with ``--furnished``, the map
``NAME_furnitures.png`` against the same ground truth). Prints one line per map, then
``RESULT maps=<n> precision=<mean %> recall=<mean %> seconds_per_map=<mean> cpu_per_map=<mean>``: seconds are
wall-clock, cpu the process's CPU time (all threads), both of the segmentation alone.

``--robustness`` also scores the variants of every map of ``elvira_pddl.anchoring.variants`` (rotations,
resolutions 0.025-0.1 m, speckle noise, missing wall pixels, furniture clutter; the noise drawn from
``--seed``), one line per variant with the means over the maps, and ends with
``RESULT maps=<n> precision=<plain> recall=<plain> robust_precision=<mean over variants and maps>
robust_recall=<...> variants=<k> seconds_per_map=<...> cpu_per_map=<...>`` (times of the plain maps; each
variant line gives its own CPU time per map); before it, one ``variants NAME`` line per map with that map's
mean over the variants. OpenCV runs on one thread, so that CPU time is the work done.

``--param NAME=VALUE`` overrides a field of ``SegmentationParams`` (the ablations of docs/anchoring.md).

``--json FILE`` also writes every score (written atomically): ``{"furnished", "seed", "params", "maps": {NAME:
SCORE}, "variants": {VARIANT: {NAME: SCORE}}}`` with ``SCORE = {"precision", "recall", "segments", "rooms",
"cpu"}`` (percent, counts, CPU seconds); ``bench/segmentation_diff.py A.json B.json`` puts two such files side by
side, per map and per variant (the ablations' tables).

``--large SIZE`` scores one SIZE x SIZE map instead: a mosaic (``elvira_pddl.anchoring.mosaic``) of the maps,
``--gap`` pixels apart (default 20, 1 m), scored against the same mosaic of their ground truths, and ends with
``RESULT large=<SIZE> precision=<%> recall=<%> rooms=<segments>/<rooms> working_resolution=<m per pixel>
seconds=<wall> cpu=<process CPU> max_rss_mb=<peak resident memory>`` (times of the segmentation alone; the peak
memory of the process up to the end of the segmentation, the mosaics and their ground truth included).

``--resolution-scale K`` checks robustness to the map's resolution: the free mask and the ground-truth image
are both downsampled by the integer factor K (the map then has K times the resolution in metres per pixel).
``--downsample nearest`` (the default) takes every K-th pixel (``cv2.INTER_NEAREST``); ``min`` makes a coarse
cell free (a ground-truth cell part of a room) only when all its K x K pixels are, as a mapper marking a cell
occupied on any hit would, and keeps walls and the ground truth's one-pixel door lines that ``nearest`` can
drop. The protocol's 100-pixel minimum region size is kept in pixels.
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from elvira_pddl.anchoring.extent import free_window, working_factor
from elvira_pddl.anchoring.gridmap import BARE_FREE_GREY, OccupancyGrid, load_map_image
from elvira_pddl.anchoring.mosaic import mosaic
from elvira_pddl.anchoring.params import SegmentationParams
from elvira_pddl.anchoring.rooms import segment_rooms
from elvira_pddl.anchoring.scoring import (
    GT_FREE_GREY,
    ground_truth_rooms,
    read_ground_truth,
    score_segmentation,
)
from elvira_pddl.anchoring.variants import Variant, standard_variants
from elvira_pddl.errors import BadInput, ElviraError
from elvira_pddl.fileio import write_json_atomic
from elvira_pddl.progress import Progress, progress_style

GT_SUFFIX = "_gt_segmentation.png"
FURNISHED_SUFFIX = "_furnitures"


def benchmark_pairs(folder: Path, furnished: bool) -> list[tuple[str, Path, Path]]:
    """(name, map image, ground truth) for every map of ``folder`` laid out as the benchmark is."""
    pairs = []
    for gt in sorted(folder.glob(f"*{GT_SUFFIX}")):
        name = gt.name[: -len(GT_SUFFIX)]
        image = folder / f"{name}{FURNISHED_SUFFIX if furnished else ''}.png"
        if image.is_file():
            pairs.append((name, image, gt))
    return pairs


def downsample(mask: np.ndarray, factor: int, how: str) -> np.ndarray:
    """A boolean mask reduced by ``factor`` (see the module doc for ``how``: ``nearest`` or ``min``)."""
    if factor == 1:
        return mask
    rows, cols = mask.shape[0] // factor, mask.shape[1] // factor
    if how == "nearest":
        return cv2.resize(mask.astype(np.uint8), (cols, rows), interpolation=cv2.INTER_NEAREST) > 0
    blocks = mask[: rows * factor, : cols * factor].reshape(rows, factor, cols, factor)
    return np.asarray(blocks.all(axis=(1, 3)))


def load_pair(image: Path, gt: Path, resolution: float, factor: int, how: str) -> tuple[OccupancyGrid, np.ndarray]:
    """The map's grid and the ground-truth room labels, both downsampled by ``factor``."""
    grid = load_map_image(image, resolution)
    if factor == 1:
        return grid, read_ground_truth(gt)
    grey = cv2.imread(str(gt), cv2.IMREAD_GRAYSCALE)
    if grey is None:
        raise BadInput(f"{gt}: cannot read the ground-truth image")
    rooms = downsample(grey > GT_FREE_GREY, factor, how)
    coarse = OccupancyGrid(downsample(grid.free, factor, how), grid.resolution * factor, grid.origin, grid.source)
    return coarse, ground_truth_rooms(rooms.astype(np.uint8) * 255)


@dataclass(frozen=True)
class MapScore:
    """One segmented map: precision and recall in percent, segment and room counts, wall and CPU seconds."""

    precision: float
    recall: float
    segments: int
    rooms: int
    seconds: float
    cpu: float


def parse_params(overrides: list[str]) -> SegmentationParams:
    """``SegmentationParams`` with ``NAME=VALUE`` overrides (numbers, or true/false for flags)."""
    fields = {f.name: f for f in dataclasses.fields(SegmentationParams)}
    values: dict[str, Any] = {}
    for item in overrides:
        name, _, text = item.partition("=")
        if name not in fields or not text:
            raise ValueError(f"--param {item!r}: expected NAME=VALUE with NAME one of {', '.join(fields)}")
        if fields[name].type in (bool, "bool"):
            if text.lower() not in ("true", "false"):
                raise ValueError(f"--param {item!r}: {name} is true or false")
            values[name] = text.lower() == "true"
        else:
            try:
                values[name] = float(text)
            except ValueError:
                raise ValueError(f"--param {item!r}: {name} is a number") from None
    return dataclasses.replace(SegmentationParams(), **values)


def score_map(grid: OccupancyGrid, truth: np.ndarray, params: SegmentationParams | None = None) -> MapScore:
    """Segment ``grid`` and score the labels against the ground-truth room labels ``truth``."""
    wall, cpu = time.perf_counter(), time.process_time()
    rooms = segment_rooms(grid, params)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    score = score_segmentation(rooms.labels, truth)
    return MapScore(100 * score.precision, 100 * score.recall, score.segments, score.rooms, wall, cpu)


def variant_pair(grid: OccupancyGrid, gt: Path, variant: Variant, rng: np.random.Generator
                 ) -> tuple[OccupancyGrid, np.ndarray]:
    """The map and its ground truth transformed by ``variant``."""
    grey = cv2.imread(str(gt), cv2.IMREAD_GRAYSCALE)
    if grey is None:
        raise BadInput(f"{gt}: cannot read the ground-truth image")
    free, rooms, res = variant(grid.free, grey > GT_FREE_GREY, grid.resolution, rng)
    return OccupancyGrid(free, res, grid.origin, grid.source), ground_truth_rooms(rooms.astype(np.uint8) * 255)


def read_mask(path: Path, threshold: int, strict: bool) -> np.ndarray:
    """Pixels of the grey image ``path`` at least (``strict``: above) ``threshold``."""
    grey = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if grey is None:
        raise BadInput(f"{path}: cannot read the image")
    return np.asarray(grey > threshold if strict else grey >= threshold)


def large_map(pairs: list[tuple[str, Path, Path]], size: int, gap: int, resolution: float
              ) -> tuple[OccupancyGrid, np.ndarray]:
    """A ``size`` x ``size`` mosaic of the maps and the ground-truth room labels of the same mosaic."""
    free = mosaic([read_mask(image, BARE_FREE_GREY, False) for _, image, _ in pairs], (size, size), gap)
    rooms = mosaic([read_mask(gt, GT_FREE_GREY, True) for _, _, gt in pairs], (size, size), gap)
    grid = OccupancyGrid(free, resolution, source=f"mosaic{size}")
    return grid, ground_truth_rooms(rooms.astype(np.uint8) * 255)


def run_large(pairs: list[tuple[str, Path, Path]], size: int, gap: int, resolution: float,
              params: SegmentationParams) -> str:
    """The RESULT line of ``--large``."""
    grid, truth = large_map(pairs, size, gap, resolution)
    factor = working_factor(free_window(grid.free), resolution, params, grid.source)
    wall, cpu = time.perf_counter(), time.process_time()
    rooms = segment_rooms(grid, params)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # before the scoring's own arrays
    score = score_segmentation(rooms.labels, truth)
    return (f"RESULT large={size} precision={100 * score.precision:.1f} recall={100 * score.recall:.1f} "
            f"rooms={score.segments}/{score.rooms} working_resolution={resolution * factor:g} seconds={wall:.1f} "
            f"cpu={cpu:.1f} max_rss_mb={peak:.0f}")


def score_record(score: MapScore) -> dict[str, float]:
    """One score as ``--json`` writes it."""
    return {"precision": round(score.precision, 3), "recall": round(score.recall, 3), "segments": score.segments,
            "rooms": score.rooms, "cpu": round(score.cpu, 4)}


def mean(values: list[float]) -> float:
    return sum(values) / len(values)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; exit 0, or 2 when the folder holds no benchmark map, 3 on unreadable files."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maps_dir", type=Path)
    parser.add_argument("--furnished", action="store_true", help="score NAME_furnitures.png maps")
    parser.add_argument("--resolution", type=float, default=0.05, help="metres per pixel (default 0.05)")
    parser.add_argument("--resolution-scale", type=int, default=1, metavar="K",
                        help="downsample map and ground truth by the integer factor K (default 1)")
    parser.add_argument("--downsample", choices=("nearest", "min"), default="nearest",
                        help="how --resolution-scale reduces the masks (default nearest)")
    parser.add_argument("--robustness", action="store_true",
                        help="also score the rotated, rescaled, noisy and cluttered variants of every map")
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise variants (default 0)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="override a SegmentationParams field (repeatable), e.g. table_area=0 for an ablation")
    parser.add_argument("--large", type=int, metavar="SIZE",
                        help="score one SIZE x SIZE mosaic of the maps instead (see the module doc)")
    parser.add_argument("--gap", type=int, default=20, help="pixels between the tiles of --large (default 20)")
    parser.add_argument("--json", type=Path, metavar="FILE",
                        help="also write every score, per map and per variant, to FILE (see the module doc)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)
    cv2.setNumThreads(1)  # CPU time is the measure on a shared machine: no OpenCV worker threads spinning
    try:
        params = parse_params(args.param)
    except ValueError as exc:
        parser.error(str(exc))
    if args.resolution_scale < 1:
        parser.error("--resolution-scale must be at least 1")
    pairs = benchmark_pairs(args.maps_dir, args.furnished)
    if not pairs:
        print(f"error: no NAME.png with NAME{GT_SUFFIX} in {args.maps_dir}", file=sys.stderr)
        return 2
    if args.large is not None:
        if args.large < 1 or args.gap < 0 or args.robustness or args.resolution_scale != 1:
            parser.error("--large needs SIZE >= 1 and --gap >= 0, without --robustness or --resolution-scale")
        try:
            print(run_large(pairs, args.large, args.gap, args.resolution, params))
        except ElviraError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return exc.exit_code
        return 0
    names = [name for name, _, _ in pairs]
    plain: list[MapScore] = []
    robust: dict[str, list[MapScore]] = {}
    variants = standard_variants() if args.robustness else {}
    bar = Progress("segmentation", len(pairs) * (1 + len(variants)), unit="maps",
                   style=progress_style(args.quiet))
    try:
        for name, image, gt in pairs:
            grid, truth = load_pair(image, gt, args.resolution, args.resolution_scale, args.downsample)
            plain.append(score_map(grid, truth, params))
            s = plain[-1]
            bar.advance(status=name)
            print(f"{name:24s} precision={s.precision:5.1f} recall={s.recall:5.1f} "
                  f"rooms={s.segments}/{s.rooms} seconds={s.seconds:.2f} cpu={s.cpu:.2f}")
        for v, (vname, variant) in enumerate(variants.items()):
            runs = robust.setdefault(vname, [])
            for m, (name, image, gt) in enumerate(pairs):
                grid, _ = load_pair(image, gt, args.resolution, args.resolution_scale, args.downsample)
                rng = np.random.default_rng([args.seed, v, m])
                runs.append(score_map(*variant_pair(grid, gt, variant, rng), params))
                bar.advance(status=f"{vname} {name}")
            counts = " ".join(f"{r.segments}/{r.rooms}" for r in runs)
            print(f"variant {vname:16s} precision={mean([r.precision for r in runs]):5.1f} "
                  f"recall={mean([r.recall for r in runs]):5.1f} rooms={counts} "
                  f"cpu={mean([r.cpu for r in runs]):.2f}")
        if robust:
            for m, (name, _, _) in enumerate(pairs):
                mine = [runs[m] for runs in robust.values()]
                print(f"variants {name:15s} precision={mean([r.precision for r in mine]):5.1f} "
                      f"recall={mean([r.recall for r in mine]):5.1f}")
        bar.finish()
    except ElviraError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    finally:
        bar.close()
    line = f"RESULT maps={len(plain)} precision={mean([s.precision for s in plain]):.1f} " \
           f"recall={mean([s.recall for s in plain]):.1f} "
    if robust:
        scored = [r for runs in robust.values() for r in runs]
        line += f"robust_precision={mean([r.precision for r in scored]):.1f} " \
                f"robust_recall={mean([r.recall for r in scored]):.1f} variants={len(robust)} "
    print(line + f"seconds_per_map={mean([s.seconds for s in plain]):.2f} cpu_per_map={mean([s.cpu for s in plain]):.2f}")
    if args.json is not None:
        record = {"furnished": args.furnished, "seed": args.seed, "params": args.param,
                  "maps": {name: score_record(s) for name, s in zip(names, plain)},
                  "variants": {vname: {name: score_record(r) for name, r in zip(names, runs)}
                               for vname, runs in robust.items()}}
        try:
            write_json_atomic(args.json, record)
        except ElviraError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return exc.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main())
