"""Helpers shared by the sub-commands.

Everything here validates *before* any work starts: an instance argument
(a file, ``lib:NAME`` or ``-`` for standard input), a method option, an
output path (its folder is created up front, a directory or an unwritable
folder is refused), a number that must be finite.
"""

from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

if TYPE_CHECKING:
    from instances import Instance



class ObjectiveChoice(click.Choice):
    """The known objectives (:func:`instances.objectives.names`), read when the option is used.

    Read late, so that an objective registered after this module is imported
    (a plug-in's) is a choice too, and ``creds --help`` never imports numpy.
    """

    def __init__(self) -> None:
        super().__init__(())

    @property
    def choices(self) -> tuple[str, ...]:
        from instances import objectives

        return objectives.names()

    @choices.setter
    def choices(self, value: object) -> None:
        pass


OBJECTIVE_CHOICE = ObjectiveChoice()


def objective_option(help: str | None = None) -> Any:
    """The ``--objective`` option: one of :data:`OBJECTIVE_CHOICE`, the canonical one by default."""
    from instances import objectives

    return click.option("--objective", type=OBJECTIVE_CHOICE, default=objectives.CANONICAL,
                        show_default=True, help=help)


class FiniteFloat(click.FloatRange):
    """A :class:`click.FloatRange` that also refuses ``nan``, ``inf`` and overflowing literals."""

    name = "float"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        rv = super().convert(value, param, ctx)
        if rv is not None and not math.isfinite(rv):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return rv


#: A time limit: a finite number of seconds > 0.
SECONDS = FiniteFloat(min=0, min_open=True)

#: A random seed: 0 <= seed <= 2^31 - 1, the range every backend takes (numpy's generators
#: refuse negatives, HiGHS' and CP-SAT's seeds are 32-bit signed). Negative seeds are refused
#: by every command, naming --seed, rather than accepted by some and failing in others.
SEED = click.IntRange(min=0, max=2**31 - 1)


def load_instance(path: str) -> Instance:
    """Read an instance file, a library instance (``lib:paper-example``) or ``-`` (stdin)."""
    from instances import read_instance

    if path == "-":
        from instances import read_instance_stream

        return read_instance_stream(source="<stdin>")
    if path.startswith("lib:"):
        from instances.library import path as lib_path

        try:
            return read_instance(lib_path(path[4:]))
        except KeyError:
            raise click.BadParameter(_library_hint(path[4:]),
                                     param_hint="INSTANCE") from None
    return read_instance(path)


def _library_hint(name: str) -> str:
    """For ``lib:NAME`` naming a set (a folder of the library) or nothing: what there is."""
    from instances import library

    sets = sorted(p.name for p in library.ROOT.iterdir()
                  if p.is_dir() and any(p.glob("*.json")))
    folder = library.ROOT / name
    if folder.is_dir():
        files = sorted(q.stem for q in folder.glob("*.json"))
        if files:
            return (f"lib:{name} is a set of {len(files)} instances, not one instance: give one "
                    f"as lib:{name}/NAME (e.g. lib:{name}/{files[0]}), or run the whole set with "
                    f"creds benchmark lib:{name}")
    return (f"no library instance {name!r}; instances: {', '.join(library.names())}; sets "
            f"(lib:SET/NAME): {', '.join(sets)}; creds library lists them")


def print_json(doc: Any) -> None:
    """Print ``doc`` as strict JSON on stdout (a non-finite number becomes ``null``)."""
    from instances import json_safe

    sys.stdout.write(json.dumps(json_safe(doc), indent=1, allow_nan=False) + "\n")


def prepare_output(path: str | None, option: str, *, force: bool = True,
                   suffixes: tuple[str, ...] | None = None,
                   inputs: Sequence[str] = ()) -> Path | None:
    """Check an output file path up front and create its folder.

    The rule of every ``-o`` (and other output file) of the command line: an
    input of the command is never overwritten (not even with ``--force``), and
    an existing file only with ``force`` (``--force``).

    Parameters
    ----------
    path
        The path given (``None``: nothing to do).
    option
        The option's name, for the message (``--output``).
    force
        Whether an existing file may be replaced (else it is refused).
    suffixes
        Accepted file name endings (lower case, with the dot), if restricted.
    inputs
        The command's input files as given (``lib:NAME`` and ``-`` are resolved
        or skipped): ``path`` may not be one of them.

    Raises
    ------
    click.BadParameter
        The path is a folder, an input, has a refused suffix, exists (without
        ``force``) or its folder cannot be created or written.
    """
    if path is None:
        return None
    p = Path(path)
    if p.is_dir():
        raise click.BadParameter(f"{path}: is a directory, give a file name", param_hint=option)
    for given in inputs:
        if _same_file(p, given):
            raise click.BadParameter(f"{path}: is the input {given}; write to another file "
                                     "(an input is never overwritten)", param_hint=option)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise click.BadParameter(f"{path}: expected a {' or '.join(suffixes)} file",
                                 param_hint=option)
    if p.exists() and not force:
        raise click.BadParameter(f"{path}: exists; pass --force to overwrite it", param_hint=option)
    folder = prepare_folder(str(p.parent) if str(p.parent) else ".", option)
    _try_writing(folder, path, option)
    return p


def _try_writing(folder: Path, path: str, option: str) -> None:
    """Create and remove a temporary file in ``folder``: a file system that refuses new files
    (``/proc``, read-only mounts) fails now, naming ``path``, not after the work."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".creds-probe-", delete=True):
            pass
    except OSError as exc:
        raise click.BadParameter(f"{path}: cannot write there ({exc.strerror or exc})",
                                 param_hint=option) from None


def _same_file(out: Path, given: str) -> bool:
    """Whether the output ``out`` is the input ``given`` (a path or ``lib:NAME``; ``-`` is not)."""
    if given == "-":
        return False
    src: Path
    if given.startswith("lib:"):
        try:
            from instances.library import path as lib_path

            src = Path(lib_path(given[4:]))
        except (KeyError, ValueError, OSError):
            return False
    else:
        src = Path(given)
    try:
        if out.exists() and src.exists():
            return os.path.samefile(out, src)
        return out.resolve() == src.resolve()
    except OSError:
        return False


def prepare_folder(path: str, option: str) -> Path:
    """Create the output folder ``path`` (and its parents) up front; refuse a file or no access."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise click.BadParameter(f"{path}: exists and is not a folder", param_hint=option)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise click.BadParameter(f"{path}: cannot create the folder ({exc.strerror})",
                                 param_hint=option) from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise click.BadParameter(f"{path}: folder is not writable", param_hint=option)
    return p


def parse_value(text: str) -> Any:
    """An option value: JSON when it parses as JSON (numbers, true, null, lists), else the string."""
    try:
        return json.loads(text)
    except ValueError:
        return text


class MethodOptions(dict[str, Any]):
    """Parsed method options; ``raw`` keeps each value's text as given, for messages."""

    def __init__(self) -> None:
        super().__init__()
        self.raw: dict[str, str] = {}


def parse_method_options(items: tuple[str, ...], method: str) -> dict[str, Any]:
    """``("max_fires=10",)`` -> ``{"max_fires": 10}`` for one method (``METHOD.KEY=`` also accepted)."""
    out = MethodOptions()
    for item in items:
        key, eq, value = item.partition("=")
        key = key.strip()
        prefix, dot, rest = key.partition(".")
        if dot and prefix == method:
            key = rest
        if not (eq and key):
            raise click.BadParameter(f"expected KEY=VALUE, got {item!r}", param_hint="--option")
        out[key] = parse_value(value)
        out.raw[key] = value
    return out


def probe_instance() -> Instance:
    """One UAV, one fire: the smallest instance a method can be tried on."""
    from instances import Instance

    return Instance.from_dict({
        "format": "creds-instance/1", "name": "option-probe",
        "area": {"width": 100, "height": 100},
        "uavs": [{"id": "U1", "x": 0, "y": 0, "speed": 10, "quench_rate": 10,
                  "sensing_radius": 50}],
        "fires": [{"id": "f1", "x": 30, "y": 40, "radius": 1, "spread_rate": 0.01}]})


def check_method_options(method: str, options: Mapping[str, Any], option: str = "--option") -> None:
    """Refuse options that ``method`` does not take, or bad values, before any run starts.

    A built-in method's options are declared in :mod:`analysis.options` (name,
    type, range); they are checked against the declarations, without running
    anything. A method that declares nothing there (a plug-in) is called once on
    a one-UAV, one-fire instance with the options, so that an unknown or
    ill-typed option fails now, with the method's own message, instead of in
    every run.

    Raises
    ------
    click.BadParameter
        An unknown option or a bad value; the message names ``--option KEY=VALUE``.
    """
    from analysis import options as declared

    if declared.declared(method) is not None:
        for key, value in options.items():
            try:
                declared.check(method, {key: value})
            except ValueError as exc:
                raise click.UsageError(f"--option {_given(options, key)}: {method}: "
                                       f"{_one_line(exc)}") from None
        try:
            declared.check(method, options)
        except ValueError as exc:
            raise click.UsageError(f"--option: {method}: {_one_line(exc)}") from None
        return
    if not options:
        return
    from analysis import registry

    fn = registry.backend(method)  # the method itself, without the exact-method wrapper
    try:
        fn(probe_instance(), time_limit=1.0, seed=0, **dict(options))
    except (ValueError, TypeError) as exc:
        raise click.BadParameter(f"{method}: {_one_line(exc)}", param_hint=option) from None
    except Exception:  # noqa: BLE001 - not an option problem; the real runs will tell
        return


def _given(options: Mapping[str, Any], key: str) -> str:
    """``"graph=line"``: the option as given on the command line (its value re-written if unknown)."""
    raw = getattr(options, "raw", {}).get(key)
    if raw is None:
        value = options[key]
        raw = value if isinstance(value, str) else json.dumps(value)
    return f"{key}={raw}"


def _one_line(exc: object) -> str:
    return " ".join(str(exc).split())


def add_log_handler(verbose: bool) -> None:
    """Show the toolkit's and the backends' progress logs on stderr (``--log``/``--verbose``).

    Routes Python logging at INFO level to stderr and sets
    ``CREDS_SOLVER_LOG=1`` (inherited by worker and watchdog processes): the
    switch for a backend to turn on its own solver output (HiGHS, CP-SAT) and
    send it to stderr, so that ``--json`` output on stdout stays clean
    (:func:`exact.solvers.solver_log`).
    """
    if not verbose:
        return
    import logging

    os.environ["CREDS_SOLVER_LOG"] = "1"
    logging.basicConfig(level=logging.INFO, stream=sys.stderr,
                        format="%(asctime)s %(name)s: %(message)s")


def quiet_progress(as_json: bool = False) -> bool:
    """Whether progress bars must stay off: ``--json``, or stdout or stderr not a terminal."""
    return as_json or not (sys.stderr.isatty() and sys.stdout.isatty())
