"""``creds export``: an instance as an MPS or LP model for other MIP solvers, or as CSV tables."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

from .common import (
    SECONDS,
    add_log_handler,
    load_instance,
    objective_option,
    prepare_folder,
    prepare_output,
)

FORMATS = ("mps", "lp", "csv")


@click.command(help="""Write INSTANCE as a MILP model (--format mps|lp) or as CSV tables (--format csv).

\b
mps, lp: milp's arc-flow model (the deadlines as linear start windows, the
quench time and the area under tangent lines) with one objective,
FIGURE + W * (K - fires mitigated), W above any FIGURE and K the most fires
a solution has, whose optimum is the lexicographic one (the most fires, then
the least FIGURE); -o names a .mps or .lp file. Its
variables are named after the UAV and fire ids (assign_U1_f3, next_U1_f3_f5,
start_U1_f3, ...). Before writing, milp's cut loop tightens the tangents with
HiGHS until the model's optimum is the true one (--rounds 0: write the first
model unsolved); the file's header says whether it is tight. Read a solver's
values back with `creds import-solution`.

\b
csv: -o names a folder; instance.csv (format, name, area, meta), uavs.csv and
fires.csv hold every field of creds-instance/1 (instances.csv_io reads them
back). INSTANCE may also be a creds-solution/1 file: its routes are written
as routes.csv (uav, position, fire).""")
@click.argument("instance", metavar="INSTANCE")
@click.option("--format", "fmt", type=click.Choice(FORMATS), required=True,
              help="mps or lp (a model file), csv (a folder of tables).")
@click.option("-o", "--output", required=True, type=click.Path(),
              help="The .mps or .lp file, or the folder of the CSV files (created).")
@objective_option("mps, lp: the figure minimised after the number of fires mitigated.")
@click.option("--rounds", type=click.IntRange(min=0), default=None,
              help="mps, lp: at most this many solves of the cut loop (default 50; 0: no "
                   "tightening).")
@click.option("--time-limit", type=SECONDS, default=60.0, show_default=True,
              help="mps, lp: seconds for the cut loop; the model reached by then is written "
                   "(the header says it is not tight).")
@click.option("--force", is_flag=True, help="Replace existing output files.")
@click.option("--log", "--verbose", "log", is_flag=True,
              help="HiGHS's log of the cut loop on stderr.")
def command(instance: str, fmt: str, output: str, objective: str, rounds: int | None,
            time_limit: float, force: bool, log: bool) -> None:
    solution = _solution_doc(instance)
    if solution is not None:
        if fmt != "csv":
            raise click.BadParameter(f"{instance} is a creds-solution/1 file: a solution is "
                                     "exported only as --format csv (routes.csv)",
                                     param_hint="--format")
        _export_routes(instance, solution, output, force)
        return
    inst = load_instance(instance)
    if fmt == "csv":
        from instances.csv_io import INSTANCE_FILES, write_instance_csv

        folder = _csv_folder(output, INSTANCE_FILES, force)
        write_instance_csv(inst, folder)
        click.echo(f"wrote {', '.join(str(folder / f) for f in INSTANCE_FILES)}", err=True)
        return
    _export_model(inst, instance, fmt, output, objective, rounds, time_limit, force, log)


def _export_model(inst: Any, instance: str, fmt: str, output: str, objective: str,
                  rounds: int | None, time_limit: float, force: bool, log: bool) -> None:
    from exact import milp_export

    prepare_output(output, "--output", force=force, suffixes=(f".{fmt}",), inputs=(instance,))
    add_log_handler(log)
    export = milp_export.build(inst, objective,
                               rounds=milp_export.ROUNDS if rounds is None else rounds,
                               time_limit=time_limit)
    milp_export.write(export, output)
    model = export.model
    rows = model.static.n + model.cut_rows().n
    if export.tight:
        assert export.plan is not None
        from instances import evaluate

        ev = evaluate(inst, export.plan)
        what = (f"tight after {export.solves} solve(s) of the cut loop: its optimum is the "
                f"lexicographic optimum ({ev.mitigated} fires, {objective} "
                f"{export.model.prep.figure_of(ev):.10g})")
    elif export.stopped == "not run":
        what = "not tightened (--rounds 0): its optimum is a lower bound"
    else:
        what = (f"not tight (the cut loop stopped: {export.stopped}, after {export.solves} "
                "solve(s)): its optimum is a lower bound")
    click.echo(f"wrote {output}: {model.nb} binaries, {model.nc} continuous variables, {rows} "
               f"rows; {what}", err=True)


def _solution_doc(path: str) -> dict[str, Any] | None:
    """The document of ``path`` if it is a ``creds-solution/1`` file, else ``None``."""
    from instances import SOLUTION_FORMAT

    if path == "-" or path.startswith("lib:"):
        return None
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None  # not a readable JSON file: the instance reader says what is wrong
    if isinstance(doc, dict) and doc.get("format") == SOLUTION_FORMAT:
        return doc
    return None


def _csv_folder(output: str, files: tuple[str, ...], force: bool) -> Path:
    """The output folder, created; refused if a file to be written exists without ``force``."""
    folder = prepare_folder(output, "--output")
    for name in files:
        if (folder / name).exists() and not force:
            raise click.BadParameter(f"{folder / name}: exists; pass --force to overwrite it",
                                     param_hint="--output")
    return folder


def _export_routes(path: str, doc: dict[str, Any], output: str, force: bool) -> None:
    from instances.csv_io import ROUTES_FILE, check_routes, write_routes_csv
    from instances.errors import SolutionError
    from instances.io import check_solution_fields

    try:
        check_solution_fields(doc)
        if "routes" not in doc:
            raise SolutionError("missing", field="routes")
        routes = check_routes(doc["routes"])
    except SolutionError as exc:
        raise exc.with_source(path) from None
    folder = _csv_folder(output, (ROUTES_FILE,), force)
    click.echo(f"wrote {write_routes_csv(routes, folder)}", err=True)
