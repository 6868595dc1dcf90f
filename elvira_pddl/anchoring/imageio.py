"""Atomic PNG writing: encode with OpenCV, write with ``elvira_pddl.fileio``."""

from __future__ import annotations

import os

import cv2
import numpy as np

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import write_bytes_atomic


def write_png_atomic(path: str | os.PathLike[str], image: np.ndarray) -> None:
    """Encode ``image`` (8- or 16-bit, grey or BGR) as PNG and write it through a temporary file."""
    ok, encoded = cv2.imencode(".png", image)
    if not ok:
        raise BadInput(f"{path}: cannot encode the image as PNG")
    write_bytes_atomic(path, encoded.tobytes())
