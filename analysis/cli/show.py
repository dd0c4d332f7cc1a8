"""``creds show``: draw an instance and optionally a solution."""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from .common import load_instance, prepare_output

if TYPE_CHECKING:
    from instances import Instance, Plan


@click.command(help="""Draw INSTANCE (and SOLUTION's routes) to scale into a PNG file.

\b
SOLUTION must have been made for INSTANCE (same instance_hash; see `creds
evaluate --help`). The output folder is created if missing.""")
@click.argument("instance", metavar="INSTANCE")
@click.argument("solution", metavar="[SOLUTION]", required=False, type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=click.Path(dir_okay=False), required=True,
              help="Image file (.png, .svg or .pdf).")
@click.option("--no-labels", is_flag=True, help="Do not write ids.")
def command(instance: str, solution: str | None, output: str, no_labels: bool) -> None:
    from instances import binding_note, read_solution

    inst = load_instance(instance)
    prepare_output(output, "--output", suffixes=(".png", ".svg", ".pdf"))
    plan = None
    if solution:
        plan, doc = read_solution(solution, inst)
        note = binding_note(doc, inst)
        if note:
            click.echo(f"creds: note: {solution}: {note}", err=True)
    save_map(inst, plan, output, labels=not no_labels)
    click.echo(f"wrote {output}", err=True)


def save_map(inst: Instance, plan: Plan | None, output: str, *, labels: bool = True) -> None:
    """Draw ``inst`` (and ``plan``) into ``output``, complete or not at all (temporary name, rename).

    Ids the plotting font cannot draw are written as ``\\uXXXX`` (:func:`.display.drawable`).
    """
    import matplotlib

    matplotlib.use("Agg")
    from analysis.plots.plot_instance import plot_instance, save_figure
    from instances import atomic_path

    from .display import drawable_instance

    ax = plot_instance(drawable_instance(inst), plan, labels=labels)
    with atomic_path(output) as tmp:
        save_figure(ax, str(tmp))
