"""Files in and out: the one JSON reader, atomic writes and appends that never leave a half-written file behind.

Output rules, the same for every command:

- missing parent folders are created;
- an existing target must be a regular file: a folder, a device, a FIFO, a socket or a symbolic link is refused
  (``OutputError``), so a write never replaces ``/dev/full`` with a file nor follows a link somewhere else;
- a whole file is written to a temporary file in the same folder and renamed over the target (``os.replace``);
  on any failure (full device, read-only folder) the temporary file is removed and the target is untouched;
  a temporary file left by a writer killed mid-write (SIGKILL allows no cleanup) carries that writer's process
  id and is removed by the next write of the same target;
- an append adds one whole record and ``fsync``s it; a target that is a link is refused (``O_NOFOLLOW``).
"""

from __future__ import annotations

import errno
import json
import os
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from elvira_pddl.errors import BadInput, OutputError

PathLike = str | os.PathLike[str]


def _reason(exc: OSError) -> str:
    if exc.errno == errno.ENOSPC:
        return "no space left on the device"
    return exc.strerror or str(exc)


def check_output_target(path: PathLike) -> Path:
    """``path`` if a file may be written there (absent, or an existing regular file), else ``OutputError``."""
    target = Path(path)
    try:
        mode = os.lstat(target).st_mode
    except FileNotFoundError:
        return target
    except OSError as exc:
        raise OutputError(f"{target}: cannot write ({_reason(exc)})") from None
    if stat.S_ISLNK(mode):
        raise OutputError(f"{target}: is a symbolic link; refusing to write through it")
    if stat.S_ISDIR(mode):
        raise OutputError(f"{target}: is a folder, not a file")
    if not stat.S_ISREG(mode):
        raise OutputError(f"{target}: is not a regular file (a device, FIFO or socket); refusing to write over it")
    return target


def make_folder(path: PathLike) -> Path:
    """Create ``path`` and its parents if missing; ``OutputError`` when it exists as something else or cannot be made."""
    folder = Path(path)
    if folder.is_symlink() and not folder.is_dir():
        raise OutputError(f"{folder}: is a broken symbolic link, not a folder")
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot create the folder ({_reason(exc)})") from None
    return folder


def write_bytes_atomic(path: PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and ``os.replace``."""
    target = check_output_target(path)
    make_folder(target.parent)
    _remove_dead_writers_files(target)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f"{temporary_prefix(target)}{os.getpid()}.", suffix=".tmp",
                                   dir=target.parent)
    except OSError as exc:
        raise OutputError(f"{target}: cannot write in {target.parent} ({_reason(exc)})") from None
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        _remove(tmp)
        raise OutputError(f"{target}: cannot write ({_reason(exc)})") from None
    except BaseException:
        _remove(tmp)
        raise


def temporary_prefix(target: Path) -> str:
    """How the temporary files of writes to ``target`` begin: ``.NAME.``, then the writer's process id."""
    return f".{target.name}."


def _remove_dead_writers_files(target: Path) -> None:
    """Remove the temporary files of ``target`` that a writer killed mid-write left (SIGKILL ends a process
    before any cleanup): those whose writer's process id is no longer running."""
    prefix = temporary_prefix(target)
    try:
        names = [n for n in os.listdir(target.parent) if n.startswith(prefix) and n.endswith(".tmp")]
    except OSError:
        return
    for name in names:
        pid = name[len(prefix):].split(".", 1)[0]
        if pid.isdigit() and not _running(int(pid)):
            _remove(str(target.parent / name))


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # running, under another user
        return True
    return True


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def write_text_atomic(path: PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_json_atomic(path: PathLike, data: Any, indent: int | None = 1) -> None:
    """Serialise ``data`` as JSON and write it atomically."""
    write_text_atomic(path, json.dumps(data, indent=indent) + "\n")


def append_line(path: PathLike, line: bytes) -> None:
    """Append one newline-terminated record to ``path`` (created with its folders if missing), fsynced.

    A previous truncated line (no newline at the end of the file) is closed off first, so one bad write never
    spoils the next record. A symbolic link or a file that is not regular is refused.
    """
    target = check_output_target(path)
    make_folder(target.parent)
    try:
        fd = os.open(target, os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW, 0o644)
    except OSError as exc:
        raise OutputError(f"{target}: cannot append ({_reason(exc)})") from None
    try:
        size = os.fstat(fd).st_size
        data = line
        if size and os.pread(fd, 1, size - 1) != b"\n":
            data = b"\n" + data
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
    except OSError as exc:
        raise OutputError(f"{target}: cannot append ({_reason(exc)})") from None
    finally:
        os.close(fd)


BYTE_ORDER_MARK = "\ufeff"
MAX_INTEGER_DIGITS = 308  # an integer of at most this many digits is below 1e308: a float holds it


class NumberTooLarge(ValueError):
    """A JSON integer too large for any number of ours (and for a float): refused while parsing, so that no
    loader meets an ``OverflowError`` (nor Python's limit of 4,300 digits on integer conversion)."""

    def __init__(self, digits: int) -> None:
        super().__init__(f"a number of {digits} digits, more than {MAX_INTEGER_DIGITS}")


def _parse_int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INTEGER_DIGITS:
        raise NumberTooLarge(digits)
    return int(text)


def loads_json(text: str | bytes) -> Any:
    """``json.loads`` that refuses integers a float cannot hold (``NumberTooLarge``, a ``ValueError``) and
    ignores a leading byte-order mark (RFC 8259 allows a parser to); the other errors are ``json.loads``'s."""
    if isinstance(text, bytes):
        text = text.decode("utf-8")
    return json.loads(text.removeprefix(BYTE_ORDER_MARK), parse_int=_parse_int)


def read_text(path: PathLike) -> str:
    """A UTF-8 text file's content, without a leading byte-order mark (editors on Windows write one);
    ``BadInput`` with a one-line reason when it cannot be read."""
    source = str(path)
    try:
        return Path(path).read_text(encoding="utf-8").removeprefix(BYTE_ORDER_MARK)
    except IsADirectoryError:
        raise BadInput(f"{source}: is a folder, not a file") from None
    except OSError as exc:
        raise BadInput(f"{source}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise BadInput(f"{source}: not a UTF-8 text file") from None


def parse_json(text: str | bytes, source: str) -> Any:
    """Parse JSON text; ``BadInput`` naming ``source`` (and the line) when it is not valid JSON."""
    try:
        return loads_json(text)
    except json.JSONDecodeError as exc:
        raise BadInput(f"{source}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except NumberTooLarge as exc:
        raise BadInput(f"{source}: not a usable JSON file ({exc})") from None
    except RecursionError:
        raise BadInput(f"{source}: JSON nested too deeply") from None
    except UnicodeDecodeError:
        raise BadInput(f"{source}: not UTF-8 text") from None


def check_format(data: Any, source: str, fmt: str, supported: tuple[int, ...], required: bool = False) -> None:
    """``BadInput`` unless ``data`` is an object of format ``fmt`` in a supported ``format_version``.

    A missing ``format`` is accepted unless ``required``; a missing ``format_version`` means the newest.
    """
    if not isinstance(data, dict):
        raise BadInput(f"{source}: expected a JSON object of format {fmt!r}")
    if data.get("format", None if required else fmt) != fmt:
        raise BadInput(f"{source}: format is {data.get('format')!r}, expected {fmt!r}")
    version = data.get("format_version", supported[-1])
    if isinstance(version, bool) or version not in supported:
        raise BadInput(f"{source}: format_version {version!r} is not supported "
                       f"(supported: {', '.join(map(str, supported))})")


def read_json(path: PathLike) -> Any:
    """Read and parse a JSON file; ``BadInput`` with a one-line reason when it is unreadable or not JSON."""
    return parse_json(read_text(path), str(path))


@contextmanager
def structure_of(source: str, what: str) -> Iterator[None]:
    """Report a missing key or a value of the wrong shape met while reading ``source`` as one ``BadInput`` line.

    For nested files read by code that indexes them directly (checkpoints): ``data["ga"]["population"]``.
    """
    try:
        yield
    except BadInput:
        raise
    except KeyError as exc:
        raise BadInput(f"{source}: not a usable {what} (missing key {exc})") from None
    except (TypeError, ValueError, AttributeError, IndexError) as exc:
        raise BadInput(f"{source}: not a usable {what} (a value of the wrong kind or form: {exc})"[:400]) from None


class AnonymousFile:
    """Bytes in an unnamed in-memory file (``memfd``) that other processes of this user read through its
    ``path`` (``/proc/PID/fd/N``) while it is open; it vanishes when closed or when this process ends, however it
    ends, so nothing is ever left on disk."""

    def __init__(self, data: bytes) -> None:
        self.fd = os.memfd_create("elvira-context", 0)
        view = memoryview(data)
        while view:
            view = view[os.write(self.fd, view):]
        self.path = f"/proc/{os.getpid()}/fd/{self.fd}"

    def close(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1
