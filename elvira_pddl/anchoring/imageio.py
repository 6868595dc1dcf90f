"""Atomic PNG writing (``elvira_pddl.fileio`` writes text; images need the same temp-file-and-rename dance)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import cv2
import numpy as np

from elvira_pddl.errors import BadInput


def write_png_atomic(path: str | os.PathLike[str], image: np.ndarray) -> None:
    """Encode ``image`` (8- or 16-bit, grey or BGR) as PNG and write it through a temporary file."""
    ok, encoded = cv2.imencode(".png", image)
    if not ok:
        raise BadInput(f"{path}: cannot encode the image as PNG")
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(encoded.tobytes())
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
