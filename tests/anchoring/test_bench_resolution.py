"""bench/segmentation.py --resolution-scale: the drawn office downsampled to 0.1 m per pixel."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest


@pytest.mark.parametrize("how", ["nearest", "min"])
def test_bench_downsamples_map_and_ground_truth(office_folder: Path, segmentation_bench, capsys, how: str) -> None:
    assert segmentation_bench.main([str(office_folder), "--resolution-scale", "2", "--downsample", how]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert re.search(r"rooms=5/5 ", lines[0])
    match = re.fullmatch(r"RESULT maps=1 precision=([\d.]+) recall=([\d.]+) seconds_per_map=[\d.]+ cpu_per_map=[\d.]+", lines[-1])
    assert match and float(match[1]) >= 95.0 and float(match[2]) >= 95.0


def test_downsample_min_keeps_one_pixel_lines(segmentation_bench) -> None:
    mask = np.ones((8, 8), bool)
    mask[:, 3] = False  # a one-pixel wall on an odd column
    assert not segmentation_bench.downsample(mask, 2, "min")[:, 1].any()
    assert segmentation_bench.downsample(mask, 2, "nearest").all()  # nearest samples the even columns only


def test_bench_rejects_a_scale_below_one(tmp_path: Path, segmentation_bench) -> None:
    with pytest.raises(SystemExit):
        segmentation_bench.main([str(tmp_path), "--resolution-scale", "0"])
