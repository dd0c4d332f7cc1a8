"""``creds import-solution``: a MIP solver's values of an exported model, as a creds-solution/1 file."""

from __future__ import annotations

import click

from .common import load_instance, objective_option, prepare_output

VALUE_FORMATS = ("auto", "sol", "highs", "csv")


@click.command(help="""Read a solver's VALUES of the model `creds export` wrote for INSTANCE into a solution.

\b
VALUES holds one value per variable of the exported model (names such as
assign_U1_f3, next_U1_f3_f5): a .sol text file (NAME VALUE per line, lines
starting with # are comments; Gurobi, SCIP), HiGHS's solution file
(Highs.writeSolution, raw or sparse style), or a two-column CSV (name,value).
A variable left out is 0. The routes are rebuilt from the arc variables and
written as a creds-solution/1 file that `creds evaluate INSTANCE SOLUTION`
scores; a name the model does not have, or values that are not a solution of
it, are refused (exit 2).""")
@click.argument("instance", metavar="INSTANCE")
@click.argument("values", metavar="VALUES", type=click.Path(dir_okay=False))
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False),
              help="The creds-solution/1 file to write (an existing one only with --force).")
@click.option("--format", "fmt", type=click.Choice(VALUE_FORMATS), default="auto",
              show_default=True,
              help="The format of VALUES; auto: csv by the .csv suffix, highs by the file's "
                   "first line (Model status), else sol.")
@objective_option("The objective_name written into the solution (the exported model's figure).")
@click.option("--method", default="import", show_default=True,
              help="The method name written into the solution (e.g. the solver's).")
@click.option("--force", is_flag=True, help="Let -o replace an existing file.")
def command(instance: str, values: str, output: str, fmt: str, objective: str, method: str,
            force: bool) -> None:
    from exact.milp_import import plan_from_values, read_values
    from instances import make_result, write_solution

    inst = load_instance(instance)
    prepare_output(output, "--output", force=force, inputs=(instance, values))
    vals, read_as = read_values(values, None if fmt == "auto" else fmt)
    plan = plan_from_values(inst, vals, source=values)
    result = make_result(inst, plan, method, "feasible", runtime_s=0.0, objective=objective,
                         info={"imported": {"format": read_as, "values": len(vals)}})
    write_solution(result, inst, output)
    figure = result.figures[objective]
    click.echo(f"wrote {output}: {result.evaluation.mitigated} of {inst.n_fires} fires mitigated, "
               f"{objective} {figure:.10g} (the evaluator's)", err=True)
