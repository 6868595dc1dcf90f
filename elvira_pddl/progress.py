"""Progress of a long job on stderr: a live bar on a terminal, plain periodic lines in a log, or nothing.

The bar is drawn by ``rich`` (imported only when a bar is shown, so a command that never shows one, and
``elvira-pddl --help``, do not pay for it). When the stream is not a terminal (a log file, a pipe, CI) the same
progress is written as plain lines: the first update, then at most one line every ``interval_s`` seconds, and
always the last one. ``finish`` moves the progress to 100%. With ``ProgressStyle.QUIET`` nothing is written.

    with Progress("optimize", total=30, unit="generations", style=progress_style(quiet)) as bar:
        for k in range(30):
            ...
            bar.update(k + 1, status=f"best {best:.4g} s")
"""

from __future__ import annotations

import enum
import sys
import time
from collections.abc import Callable
from types import TracebackType
from typing import Any, Self, TextIO


class ProgressStyle(enum.StrEnum):
    """How progress is shown: a live bar, plain lines, or not at all."""

    BAR = "bar"
    LINES = "lines"
    QUIET = "quiet"


def progress_style(quiet: bool = False, stream: TextIO | None = None) -> ProgressStyle:
    """QUIET when asked, a BAR when ``stream`` (default stderr) is a terminal, LINES otherwise."""
    if quiet:
        return ProgressStyle.QUIET
    stream = sys.stderr if stream is None else stream
    try:
        return ProgressStyle.BAR if stream.isatty() else ProgressStyle.LINES
    except (AttributeError, ValueError):
        return ProgressStyle.LINES


def _duration(seconds: float) -> str:
    s = max(0, round(seconds))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


def _plain_number(value: float) -> str:
    return f"{value:g}" if value != int(value) else str(int(value))


class Progress:
    """One job's progress; use it as a context manager (the bar is stopped on exit, whatever happens).

    ``total`` is the amount of work (None when unknown); ``update`` sets the amount done, ``advance`` adds to
    it; ``status`` is a short text shown after the figures; ``log`` prints a line above the bar (or as a plain
    line). ``format_amount`` renders amounts (default: the number and ``unit``).
    """

    def __init__(self, description: str, total: float | None, *, style: ProgressStyle = ProgressStyle.LINES,
                 unit: str = "", stream: TextIO | None = None, interval_s: float = 5.0,
                 format_amount: Callable[[float], str] | None = None) -> None:
        self.description, self.total, self.style, self.unit = description, total, style, unit
        self.stream = sys.stderr if stream is None else stream
        self.interval_s = interval_s
        self.format_amount = format_amount or self._amount
        self.completed = 0.0
        self.status = ""
        self._start = time.monotonic()
        self._last_line: float | None = None
        self._finished = False
        self._done_written = False
        self._bar: Any = None
        self._task: Any = None

    # ----------------------------------------------------------------- context
    def __enter__(self) -> Self:
        self._start = time.monotonic()
        if self.style is ProgressStyle.BAR:
            self._start_bar()
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()

    def close(self) -> None:
        """Stop the bar (it stays on screen as it was)."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

    # ----------------------------------------------------------------- reporting
    def update(self, completed: float, status: str | None = None) -> None:
        """Set the amount done (clipped to ``total``) and, optionally, the status text."""
        self.completed = min(completed, self.total) if self.total is not None else completed
        if status is not None:
            self.status = status
        if self._bar is not None:
            self._bar.update(self._task, completed=self.completed, status=self.status,
                             amount=self._amount_text())
        elif self.style is not ProgressStyle.QUIET:  # lines (or a bar used outside its ``with``)
            now = time.monotonic()
            done = self.total is not None and self.completed >= self.total
            if done and self._done_written:
                return
            if self._last_line is None or now - self._last_line >= self.interval_s or done:
                self._write(self.line())
                self._last_line = now
                self._done_written = done

    def advance(self, amount: float = 1.0, status: str | None = None) -> None:
        """Add ``amount`` to the amount done."""
        self.update(self.completed + amount, status)

    def finish(self, status: str | None = None) -> None:
        """Mark the job complete: 100% (or, with no total, the amount done so far as the total)."""
        if self._finished:
            return
        if self.total is None:
            self.total = self.completed
            if self._bar is not None:
                self._bar.update(self._task, total=max(self.total, 1e-9))
        self._finished = True
        self._last_line = None  # the last line is always written
        self.update(self.total, status)

    def stop(self, status: str | None = None) -> None:
        """End the job before its total (a run stopped by Ctrl-C): the last line shows the amount done, not 100%."""
        if self._finished:
            return
        self._finished = True
        self._last_line = None  # the last line is always written
        self.update(self.completed, status)

    def log(self, message: str) -> None:
        """A line of its own (above the bar on a terminal)."""
        if self._bar is not None:
            self._bar.console.print(message, markup=False, highlight=False, soft_wrap=True)
        elif self.style is not ProgressStyle.QUIET:
            self._write(message)

    # ----------------------------------------------------------------- text
    def elapsed(self) -> float:
        """Seconds since the progress started."""
        return time.monotonic() - self._start

    def fraction(self) -> float | None:
        """Done / total, or None without a total."""
        if self.total is None:
            return None
        return 1.0 if self.total <= 0 else self.completed / self.total

    def line(self) -> str:
        """The plain-line form: description, percentage, amounts, elapsed and remaining time, status."""
        elapsed = self.elapsed()
        parts = [f"{self.description}:"]
        fraction = self.fraction()
        if fraction is not None:
            parts.append(f"{100 * fraction:5.1f}%")
        parts.append(self._amount_text())
        timing = f"elapsed {_duration(elapsed)}"
        if fraction is not None and 0 < fraction < 1:
            timing += f", eta {_duration(elapsed * (1 - fraction) / fraction)}"
        parts.append(timing)
        if self.status:
            parts.append(f" {self.status}")
        return " ".join(parts)

    def _amount(self, value: float) -> str:
        return _plain_number(value)

    def _amount_text(self) -> str:
        done = self.format_amount(self.completed)
        total = "" if self.total is None else f"/{self.format_amount(self.total)}"
        unit = f" {self.unit}" if self.unit else ""
        return f"({done}{total}{unit})"

    def _write(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def _start_bar(self) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            TaskProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.progress import Progress as RichProgress

        console = Console(file=self.stream, highlight=False)
        self._bar = RichProgress(
            TextColumn("{task.description}"), BarColumn(), TaskProgressColumn(),
            TextColumn("{task.fields[amount]}"), TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
            TextColumn("{task.fields[status]}"), console=console, refresh_per_second=4,
        )
        self._bar.start()
        self._task = self._bar.add_task(self.description, total=self.total, completed=self.completed,
                                        status=self.status, amount=self._amount_text())
