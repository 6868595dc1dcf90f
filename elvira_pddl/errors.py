"""The project's exceptions; ``cli.py`` maps them to exit codes (see the README)."""

from __future__ import annotations


class ElviraError(Exception):
    """Base of every error the project raises on purpose; ``exit_code`` is what the CLI returns."""

    exit_code = 3


class UsageError(ElviraError):
    """The command line asks for something that makes no sense (exit 2)."""

    exit_code = 2


class UnknownSearch(UsageError):
    """A search an engine does not run (exit 2): ``names`` are those it does, ``strings`` says that it also takes
    Fast Downward search strings, ``where`` names the engine in the message when it matters."""

    def __init__(self, search: str, names: tuple[str, ...], strings: bool = False, where: str = "") -> None:
        self.search, self.names, self.strings, self.where = search, names, strings, where
        tail = " or a Fast Downward search string" if strings else ""
        super().__init__(f"unknown search {search!r}{where}: use {', '.join(names)}{tail}")


class OutputError(ElviraError):
    """An output the command was asked to write cannot be written there (exit 2): a folder, a device, a link,
    a read-only folder, a full device."""

    exit_code = 2


class BadInput(ElviraError):
    """An input file or value is malformed or inconsistent (exit 3)."""

    exit_code = 3


class Unsolvable(ElviraError):
    """The task has no plan (exit 1)."""

    exit_code = 1


class PlannerTimeout(ElviraError):
    """The planner ran out of time (exit 4)."""

    exit_code = 4


class PlannerFailure(ElviraError):
    """The planner crashed or returned something we cannot use (exit 5)."""

    exit_code = 5


class ClusterError(ElviraError):
    """The Dask cluster cannot be reached or went away during the run (exit 6)."""

    exit_code = 6
