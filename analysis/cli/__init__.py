"""The ``creds`` command line.

Each sub-command lives in its own module of this package and registers a
click command named after it. Bad input (a file that does not parse or
validate, an unknown method, an invalid option) prints one line on stderr and
exits with status 2, never a traceback. Set ``CREDS_DEBUG=1`` to see
tracebacks of internal errors.

Start-up is kept fast: this module imports only click, and a sub-command's
module (with numpy, pandas, the solvers...) is imported only when that
sub-command runs, so ``creds --help`` lists the commands from the short help
texts below. Ctrl-C at any time, including during the imports, exits with
status 130 and one line, never a traceback.
"""

from __future__ import annotations

import os
import signal
import sys


def _interrupted_at_start(signum: int, frame: object) -> None:
    """SIGINT before :func:`main` runs (start-up imports): one line, status 130."""
    try:
        sys.stderr.write("creds: interrupted\n")
        sys.stderr.flush()
    finally:
        os._exit(130)


if (os.path.basename(sys.argv[0] if sys.argv else "") in ("creds", "creds.exe", "-c")
        and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        and not {"pytest", "execnet"} & set(sys.modules)):
    # only in the console script (or ``python -c``), not when a host such as pytest imports
    # us (an xdist worker is a ``python -c`` process too: this handler would os._exit it)
    signal.signal(signal.SIGINT, _interrupted_at_start)

import importlib  # noqa: E402 - after the start-up SIGINT handler on purpose
from typing import Any  # noqa: E402

import click  # noqa: E402

#: Sub-command modules, with their one-line help (shown by ``creds --help`` without importing
#: the module). A bare name is also accepted: its help is read from the module. A module that
#: does not exist yet is skipped. A command's module is its name with ``-`` as ``_``.
_COMMANDS: tuple[str | tuple[str, str], ...] = (
    ("solve", "Solve INSTANCE with a method and print the solution."),
    ("evaluate", "Score SOLUTION (creds-solution/1) on INSTANCE with the shared evaluator."),
    ("show", "Draw INSTANCE (and SOLUTION's routes) to scale into a PNG file."),
    ("generate", "Generate an instance (-o FILE.json) or a set (--count N --out-dir DIR)."),
    ("simulate", "Simulate a mission on INSTANCE (a file or lib:NAME) and print its metrics."),
    ("convergence", "Convergence study of CREDS (DPMC) vs the baseline, like the paper's table."),
    ("compare", "Solve each INSTANCE with each method and print one comparison table."),
    ("benchmark", "Run METHODS on every INSTANCE (files, set folders, lib:NAME) into a store."),
    ("report", "Write a report of the results store --db into --out DIR."),
    ("best", "Update a reference file (best-known values, proven optima) from a results store."),
    ("paper", "Rerun the CREDS paper's Monte-Carlo study into --out DIR."),
    ("library", "List the shipped library instances (use them as lib:NAME)."),
    ("methods", "List the solution methods and whether each is available here."),
    ("schema", "Print the JSON Schema of creds-instance/1 or creds-solution/1."),
    ("export", "Write INSTANCE as an MPS or LP model (milp's) for other solvers, or as CSV tables."),
    ("import-solution", "Read a solver's values of an exported model into a creds-solution/1 file."),
)


def _table() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for entry in _COMMANDS:
        name, text = (entry, None) if isinstance(entry, str) else entry
        out[name] = text
    return out


class _LazyGroup(click.Group):
    """A group whose sub-commands are imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(_table()) | set(self.commands))

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name in self.commands:
            return self.commands[cmd_name]
        if cmd_name not in _table():
            return None
        module = f"{__name__}.{cmd_name.replace('-', '_')}"  # import-solution: import_solution
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name == module:
                return None
            raise
        cmd: click.Command = mod.command
        self.add_command(cmd, cmd_name)
        return cmd

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = []
        table = _table()
        for name in self.list_commands(ctx):
            text = table.get(name)
            if text is None:
                cmd = self.get_command(ctx, name)
                if cmd is None or cmd.hidden:
                    continue
                text = cmd.get_short_help_str(limit=formatter.width - 6 - len(name))
            rows.append((name, text))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


@click.group(cls=_LazyGroup,
             context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(package_name="creds-toolkit", prog_name="creds")
def cli() -> None:
    """Plan and benchmark multi-UAV wildfire mitigation (CREDS, exact solvers, campaigns)."""


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``creds`` console script; returns the exit status."""
    if signal.getsignal(signal.SIGINT) is _interrupted_at_start:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # KeyboardInterrupt from now on
    guard = _StdoutGuard()
    try:
        return _main(argv)
    except KeyboardInterrupt:
        # also while an error message is printed or a handler below runs
        _say_interrupted()
        return 130
    finally:
        guard.close()


class _StdoutGuard:
    """Keep file descriptor 1 away from everything but the command's own output.

    Solver libraries (HiGHS, CP-SAT, numba's compiler) write to the descriptor,
    not to :data:`sys.stdout`, and a banner or a log line there corrupts
    ``--json`` or ``--csv`` output. The guard moves the real standard output to
    a private descriptor that only :data:`sys.stdout` writes to, and points
    descriptor 1 at standard error: whatever a library prints reaches stderr
    (where ``--log`` wants it) and never stdout. Child processes inherit the
    same arrangement. Nothing is done when :data:`sys.stdout` is not descriptor
    1 (a test runner's captured stream).
    """

    def __init__(self) -> None:
        self._saved: int | None = None
        self._old: Any = None
        try:
            if sys.stdout is None or sys.stdout.fileno() != 1:
                return
            sys.stdout.flush()
        except (AttributeError, OSError, ValueError):
            return

        try:
            self._saved = os.dup(1)
            os.dup2(2, 1)
        except OSError:
            self._saved = None
            return
        self._old = sys.stdout
        stream = open(os.dup(self._saved), "w", buffering=-1, encoding=sys.stdout.encoding,
                         errors=sys.stdout.errors, newline=None, closefd=True)
        if self._old.line_buffering:
            stream.reconfigure(line_buffering=True)
        sys.stdout = stream

    def close(self) -> None:
        """Flush the command's output and give descriptor 1 back."""
        if self._saved is None:
            return
        try:
            try:
                sys.stdout.flush()
            except BrokenPipeError:
                # the reader went away (``creds library | head -1``): nothing more to say
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, sys.stdout.fileno())
                os.close(devnull)
            except (OSError, ValueError):
                pass
            try:
                sys.stdout.close()
            except (OSError, ValueError):
                pass
            sys.stdout = self._old
            os.dup2(self._saved, 1)
        finally:
            os.close(self._saved)
            self._saved = None


def _say_interrupted() -> None:
    try:
        sys.stderr.write("creds: interrupted\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _main(argv: list[str] | None) -> int:
    try:
        cli.main(args=argv, prog_name="creds", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return int(exc.exit_code or 0)
    except click.exceptions.NoArgsIsHelpError as exc:
        # bare ``creds``: the normal help, not squashed into one line; status 2 as for every
        # other command line that names no work (click's own convention)
        click.echo(exc.ctx.get_help(), err=True)
        return 2
    except click.ClickException as exc:
        # one line, as for every other bad input (click's default adds a usage block)
        ctx = getattr(exc, "ctx", None)
        hint = f" (see '{ctx.command_path} --help')" if ctx is not None else ""
        click.echo(f"creds: error: {_one_line(exc.format_message())}{hint}", err=True)
        return exc.exit_code
    except (click.exceptions.Abort, KeyboardInterrupt):
        _say_interrupted()
        return 130
    except SystemExit as exc:
        if type(sys.stdout).__name__.endswith("PacifyFlushWrapper"):
            # click's answer to a closed pipe (``creds library | head -1``) is exit 1; the
            # reader has all it asked for, which is success
            return 0
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else 1)
    except BrokenPipeError:
        return 0
    except Exception as exc:  # noqa: BLE001 - the last guard against tracebacks
        if _caused_by_interrupt(exc):
            # Ctrl-C inside code that wraps what it catches (Python 3.11 turns an exception
            # raised in a class body's __set_name__ into a RuntimeError, for one)
            _say_interrupted()
            return 130
        return _failed(exc)
    return 0


def _caused_by_interrupt(exc: BaseException) -> bool:
    """Whether ``exc`` was raised because of a KeyboardInterrupt (its cause or context)."""
    seen: set[int] = set()
    cur: BaseException | None = exc
    while cur is not None and id(cur) not in seen:
        if isinstance(cur, KeyboardInterrupt):
            return True
        seen.add(id(cur))
        cur = cur.__cause__ or cur.__context__
    return False


def _failed(exc: Exception) -> int:
    """Print one line for ``exc``; 2 for bad input, 1 for an internal error."""
    # imported here: ``creds --help`` must not pay for numpy (instances/__init__ imports it)
    from instances.errors import InputError

    if isinstance(exc, (InputError, FileNotFoundError, IsADirectoryError, PermissionError,
                        FileExistsError, NotADirectoryError)):
        click.echo(f"creds: error: {_one_line(exc)}", err=True)
        return 2
    if os.environ.get("CREDS_DEBUG"):
        raise exc
    if isinstance(exc, (KeyError, ValueError, ImportError)):
        msg: Any = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        click.echo(f"creds: error: {_one_line(msg)}", err=True)
        return 2
    click.echo(f"creds: internal error: {type(exc).__name__}: {_one_line(exc)} "
               "(set CREDS_DEBUG=1 for a traceback)", err=True)
    return 1


def _one_line(exc: object) -> str:
    return " ".join(str(exc).split())


def run() -> None:
    """Console-script wrapper that exits with :func:`main`'s status."""
    sys.exit(main())
