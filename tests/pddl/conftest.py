"""Shared Taskography paths (the training problems in ../shared; tests skip when they are absent)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TASKOGRAPHY = ROOT.parent / "shared" / "taskography"

if str(Path(__file__).parent) not in sys.path:
    sys.path.insert(0, str(Path(__file__).parent))


def taskography(folder: str, index: int) -> tuple[Path, Path]:
    """Domain and problem ``index`` of a Taskography folder, or skip the test when the data is absent."""
    base = TASKOGRAPHY / f"taskographyv2{folder}"
    if not (base / "domain.pddl").exists():
        pytest.skip(f"Taskography problems not found at {TASKOGRAPHY} (shared data absent)")
    return base / "domain.pddl", base / f"problem{index}.pddl"
