"""bench/segmentation.py --resolution-scale: the drawn office downsampled to 0.1 m per pixel."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import cv2
import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench" / "segmentation.py"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_segmentation", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("how", ["nearest", "min"])
def test_bench_downsamples_map_and_ground_truth(tmp_path: Path, office, capsys, how: str) -> None:
    gt = office.image.copy()  # the ground truth closes the four 0.9 m doors with black lines 3 px wide
    for (x0, y0), (x1, y1) in [((58, 130), (82, 130)), ((163, 130), (187, 130)),
                               ((220, 58), (220, 82)), ((228, 170), (252, 170))]:
        cv2.line(gt, (x0, y0), (x1, y1), 0, 3)
    cv2.imwrite(str(tmp_path / "office.png"), office.image)
    cv2.imwrite(str(tmp_path / "office_gt_segmentation.png"), gt)
    assert _bench().main([str(tmp_path), "--resolution-scale", "2", "--downsample", how]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert re.search(r"rooms=5/5 ", lines[0])
    match = re.fullmatch(r"RESULT maps=1 precision=([\d.]+) recall=([\d.]+) seconds_per_map=[\d.]+", lines[-1])
    assert match and float(match[1]) >= 95.0 and float(match[2]) >= 95.0


def test_downsample_min_keeps_one_pixel_lines() -> None:
    mask = np.ones((8, 8), bool)
    mask[:, 3] = False  # a one-pixel wall on an odd column
    assert not _bench().downsample(mask, 2, "min")[:, 1].any()
    assert _bench().downsample(mask, 2, "nearest").all()  # nearest samples the even columns only


def test_bench_rejects_a_scale_below_one(tmp_path: Path) -> None:
    with pytest.raises(SystemExit):
        _bench().main([str(tmp_path), "--resolution-scale", "0"])
