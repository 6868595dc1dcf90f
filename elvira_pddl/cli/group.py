"""The CLI's error boundary and lazy command loading.

``LazyGroup`` imports a command's module the first time the command is asked for, and turns every failure into
one line on stderr with the documented exit code: our errors (``ElviraError``) with their own code, click's usage
errors with 2, input that cannot be read or is nested too deeply with 3, a closed standard output (``| head``)
with 2, SIGTERM and Ctrl-C with 143 and 130 after the command has cleaned up (worker processes stopped, temporary
folders removed), anything else with 5 ("internal error", with a hint to report it).
"""

from __future__ import annotations

import atexit
import gc
import importlib
import os
import signal
import sys
from collections.abc import Callable
from typing import Any, NoReturn

import click

from elvira_pddl.errors import ElviraError, PlannerFailure, UsageError
from elvira_pddl.lifetime import start_command

#: exit codes of the signals the CLI stops on (128 + the signal number, as shells report them)
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143

# At exit, before the interpreter's final collection, which would walk every object a large world made (0.7 s on
# elvira-xl, past a --timeout): frozen objects are skipped.
atexit.register(gc.freeze)


class Terminated(BaseException):
    """SIGTERM arrived: unwind like Ctrl-C so that every ``finally`` and ``with`` cleans up."""


#: what click (8.2 on) raises for a group called without a command (8.1 prints the help itself)
_NO_ARGS_IS_HELP: type[Exception] | tuple[()] = getattr(click.exceptions, "NoArgsIsHelpError", ())


def _on_sigterm(signum: int, frame: object) -> None:
    raise Terminated


#: the signal to send again for an interruption that Python swallowed (see ``_redelivering``)
_REDELIVER = {Terminated: signal.SIGTERM, KeyboardInterrupt: signal.SIGINT}


def _redelivering(previous_hook: Callable[[Any], object]) -> Callable[[Any], None]:
    """``sys.unraisablehook`` while a command runs (``previous_hook``: the hook it replaces).

    A signal that lands while Python runs a weakref callback, a ``__del__`` or the garbage collector raises its
    exception there, where Python cannot let it propagate: it prints it as "Exception ignored" and goes on, so the
    command would finish as if never signalled (exit 0). The signal is sent again instead, silently, a moment
    later from another thread (sent from here, its handler would run here again), to land in the command's own
    code and unwind it. Every other unraisable exception goes to ``previous_hook``.
    """
    def hook(unraisable: Any) -> None:
        for kind, signum in _REDELIVER.items():
            if unraisable.exc_type is not None and issubclass(unraisable.exc_type, kind):
                import threading

                resend = threading.Timer(0.01, os.kill, (os.getpid(), signum))
                resend.daemon = True
                resend.start()
                return
        previous_hook(unraisable)
    return hook


def fail(message: str, code: int) -> NoReturn:
    """Print ``elvira-pddl: error: message`` (one line) on stderr and exit with ``code``."""
    line = " ".join(message.split())
    try:
        click.echo(f"elvira-pddl: error: {line}", err=True)
    except OSError:
        pass
    sys.exit(code)


def _stdout_closed() -> NoReturn:
    """Standard output went away (``elvira-pddl plan ... | head -1``): say so once, exit without a traceback."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the interpreter's last flush must not fail again
    except (OSError, ValueError):
        pass
    fail("standard output was closed before the output was written", UsageError.exit_code)


def _version(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    if not value or ctx.resilient_parsing:
        return
    from importlib.metadata import version

    click.echo(f"elvira-pddl, version {version('elvira-pddl')}")
    ctx.exit()


def threading_main() -> bool:
    """True in the main thread (the only one that may set signal handlers)."""
    import threading

    return threading.current_thread() is threading.main_thread()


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
        # Called with no arguments, click reads sys.argv: the command is this process, and its time limits count
        # from the process start; called with arguments (a test's runner), from now.
        start_command(whole_process=not args and kwargs.get("args") is None)
        previous = None
        if threading_main():
            previous = signal.signal(signal.SIGTERM, _on_sigterm)
            previous_hook = sys.unraisablehook
            sys.unraisablehook = _redelivering(previous_hook)
        try:
            return super().main(*args, **kwargs)
        except click.exceptions.UsageError as exc:
            if isinstance(exc, _NO_ARGS_IS_HELP) and exc.ctx is not None:  # a bare group: its help, as is
                click.echo(exc.ctx.get_help(), err=True)
                sys.exit(UsageError.exit_code)
            hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
            fail(f"{exc.format_message()}{hint}", UsageError.exit_code)
        except click.exceptions.Abort:
            fail("aborted", EXIT_INTERRUPTED)
        except click.ClickException as exc:
            fail(exc.format_message(), exc.exit_code)
        except BrokenPipeError:
            _stdout_closed()
        except Terminated:
            fail("terminated", EXIT_TERMINATED)
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
                sys.unraisablehook = previous_hook

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except ElviraError as exc:
            fail(str(exc), exc.exit_code)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException, SystemExit, Terminated):
            raise
        except BrokenPipeError:
            _stdout_closed()
        except KeyboardInterrupt:
            fail("interrupted", EXIT_INTERRUPTED)
        except MemoryError:
            fail("out of memory", PlannerFailure.exit_code)
        except RecursionError:
            fail("input nested too deeply", 3)
        except OSError as exc:
            where = f"{exc.filename}: " if exc.filename else ""
            fail(f"{where}{exc.strerror or exc}", 3)
        except Exception as exc:  # noqa: BLE001 - the promise is: never a traceback
            fail(f"internal error: {type(exc).__name__}: {exc} (please report it, with the command line, "
                 f"to the elvira-pddl developers)", PlannerFailure.exit_code)
