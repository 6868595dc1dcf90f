"""Atomic file writing: never leave a half-written file behind."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and ``os.replace``."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json_atomic(path: str | os.PathLike[str], data: Any, indent: int | None = 1) -> None:
    """Serialise ``data`` as JSON and write it atomically."""
    write_text_atomic(path, json.dumps(data, indent=indent) + "\n")


def read_text(path: str | os.PathLike[str]) -> str:
    """A UTF-8 text file's content; ``BadInput`` with a one-line reason when it cannot be read."""
    from elvira_pddl.errors import BadInput

    source = str(path)
    try:
        return Path(path).read_text(encoding="utf-8")
    except IsADirectoryError:
        raise BadInput(f"{source}: is a folder, not a file") from None
    except OSError as exc:
        raise BadInput(f"{source}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise BadInput(f"{source}: not a UTF-8 text file") from None


def parse_json(text: str, source: str) -> Any:
    """Parse JSON text; ``BadInput`` naming ``source`` (and the line) when it is not valid JSON."""
    from elvira_pddl.errors import BadInput

    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise BadInput(f"{source}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except RecursionError:
        raise BadInput(f"{source}: JSON nested too deeply") from None


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read and parse a JSON file; ``BadInput`` with a one-line reason when it is unreadable or not JSON."""
    return parse_json(read_text(path), str(path))
