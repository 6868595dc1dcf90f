"""The CLI's error boundary and lazy command loading.

``LazyGroup`` imports a command's module the first time the command is asked for, and turns every failure into
one line on stderr with the documented exit code: our errors (``ElviraError``) with their own code, click's usage
errors with 2, anything else with 5 ("internal error").
"""

from __future__ import annotations

import importlib
import sys
from typing import Any, NoReturn

import click

from elvira_pddl.errors import ElviraError, PlannerFailure, UsageError


def fail(message: str, code: int) -> NoReturn:
    """Print ``elvira-pddl: error: message`` on stderr and exit with ``code``."""
    click.echo(f"elvira-pddl: error: {message}", err=True)
    sys.exit(code)


def _version(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    if not value or ctx.resilient_parsing:
        return
    from importlib.metadata import version

    click.echo(f"elvira-pddl, version {version('elvira-pddl')}")
    ctx.exit()


class LazyGroup(click.Group):
    """A click group whose commands are imported on first use and whose errors are one line."""

    def __init__(self, *args: Any, commands_by_path: dict[str, str] | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.commands_by_path = dict(commands_by_path or {})
        self.params.append(click.Option(["--version"], is_flag=True, expose_value=False, is_eager=True,
                                        callback=_version, help="Show the version and exit."))

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(super().list_commands(ctx)) | set(self.commands_by_path))

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name in self.commands_by_path and cmd_name not in self.commands:
            module, attr = self.commands_by_path[cmd_name].split(":")
            self.add_command(getattr(importlib.import_module(module), attr), cmd_name)
        return super().get_command(ctx, cmd_name)

    def main(self, *args: Any, **kwargs: Any) -> Any:  # type: ignore[override]
        """Run without click's multi-line usage messages: every error is one line."""
        kwargs["standalone_mode"] = False
        try:
            return super().main(*args, **kwargs)
        except click.exceptions.UsageError as exc:
            hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
            fail(f"{exc.format_message()}{hint}", UsageError.exit_code)
        except click.exceptions.Abort:
            fail("aborted", 130)
        except click.ClickException as exc:
            fail(exc.format_message(), exc.exit_code)

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except ElviraError as exc:
            fail(str(exc), exc.exit_code)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException, SystemExit):
            raise
        except KeyboardInterrupt:
            fail("interrupted", 130)
        except MemoryError:
            fail("out of memory", PlannerFailure.exit_code)
        except Exception as exc:  # noqa: BLE001 - the promise is: never a traceback
            fail(f"internal error: {type(exc).__name__}: {exc}", PlannerFailure.exit_code)
