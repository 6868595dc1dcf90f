"""Images in and out: size-checked, quiet decoding of PNG/PGM files, and atomic PNG writing.

Decoding reads the file in Python, checks the pixel count announced in the header before anything is
decompressed (a small file can claim a huge image), and silences the C libraries' own messages (libpng prints
warnings on stderr by itself), so that a bad image is one ``BadInput`` line and nothing else.
"""

from __future__ import annotations

import os
import re
import struct
import sys
from collections.abc import Iterator
from contextlib import contextmanager

import cv2
import numpy as np

from elvira_pddl.errors import BadInput
from elvira_pddl.fileio import write_bytes_atomic

#: the largest image accepted (pixels): 400 megapixels, e.g. a 20,000 x 20,000 map
MAX_IMAGE_PIXELS = 400_000_000
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNM_HEADER = re.compile(rb"^P[1-6]\s+(?:#[^\n]*\n\s*)*(\d+)\s+(?:#[^\n]*\n\s*)*(\d+)")


def announced_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) that a PNG or PNM header announces, or None for other formats."""
    if data.startswith(_PNG_SIGNATURE) and len(data) >= 24 and data[12:16] == b"IHDR":
        width, height = struct.unpack(">II", data[16:24])
        return int(width), int(height)
    match = _PNM_HEADER.match(data[:1024])
    if match:
        return int(match.group(1)), int(match.group(2))
    return None


@contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Send what C code writes on file descriptor 2 to /dev/null for the duration."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def read_image(path: str | os.PathLike[str], flags: int = cv2.IMREAD_UNCHANGED) -> np.ndarray:
    """The decoded image at ``path``; ``BadInput`` (one line) when it is unreadable, too large or not an image."""
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except IsADirectoryError:
        raise BadInput(f"{path}: is a folder, not an image") from None
    except OSError as exc:
        raise BadInput(f"{path}: cannot read ({exc.strerror or exc})") from None
    size = announced_size(data)
    if size is not None:
        width, height = size
        if width == 0 or height == 0:
            raise BadInput(f"{path}: the image is empty ({width} x {height} pixels)")
        if width * height > MAX_IMAGE_PIXELS:
            raise BadInput(f"{path}: {width} x {height} pixels is too large (at most {MAX_IMAGE_PIXELS:,} pixels)")
    with _quiet_stderr():
        image = cv2.imdecode(np.frombuffer(data, np.uint8), flags) if data else None
    if image is None or image.size == 0:
        raise BadInput(f"{path}: cannot decode the image (not a complete PNG/PGM file?)")
    return image


def write_png_atomic(path: str | os.PathLike[str], image: np.ndarray) -> None:
    """Encode ``image`` (8- or 16-bit, grey or BGR) as PNG and write it through a temporary file."""
    ok, encoded = cv2.imencode(".png", image)
    if not ok:
        raise BadInput(f"{path}: cannot encode the image as PNG")
    write_bytes_atomic(path, encoded.tobytes())
