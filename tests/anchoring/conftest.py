"""Fixtures of the anchoring tests (the drawings are in ``anchoring_synthetic``)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import cv2
import pytest
from anchoring_synthetic import Office, draw_office

SEGMENTATION_BENCH = Path(__file__).resolve().parents[2] / "bench" / "segmentation.py"


@pytest.fixture(scope="session")
def office() -> Office:
    return draw_office()


@pytest.fixture(scope="session")
def segmentation_bench() -> ModuleType:
    """``bench/segmentation.py`` loaded as a module."""
    spec = importlib.util.spec_from_file_location("bench_segmentation", SEGMENTATION_BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def office_folder(tmp_path: Path, office: Office) -> Path:
    """``tmp_path`` holding ``office.png`` and its ground truth (the four 0.9 m doors closed by black lines 3 px wide)."""
    gt = office.image.copy()
    for (x0, y0), (x1, y1) in [((58, 130), (82, 130)), ((163, 130), (187, 130)),
                               ((220, 58), (220, 82)), ((228, 170), (252, 170))]:
        cv2.line(gt, (x0, y0), (x1, y1), 0, 3)
    cv2.imwrite(str(tmp_path / "office.png"), office.image)
    cv2.imwrite(str(tmp_path / "office_gt_segmentation.png"), gt)
    return tmp_path
