"""``creds evaluate``: score a solution file with the shared evaluator."""

from __future__ import annotations

import click

from .common import load_instance, print_json


@click.command(help="""Score SOLUTION (creds-solution/1) on INSTANCE with the shared evaluator.

\b
The solution must have been made for INSTANCE: its instance_hash must be the
instance's content hash (a file without one, e.g. hand-written, is accepted
when the instance name it gives, if any, matches; a note says so). An unknown
status, or a claimed objective that differs from the evaluator's re-scoring
of the routes, is an error (exit 2).""")
@click.argument("instance", metavar="INSTANCE")
@click.argument("solution", metavar="SOLUTION", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True,
              help="Print the solution object with every figure and the per-fire schedule.")
def command(instance: str, solution: str, as_json: bool) -> None:
    from instances import binding_note, check_claims, make_result, objectives, read_solution

    inst = load_instance(instance)
    plan, doc = read_solution(solution, inst)
    status = doc.get("status", "feasible")
    result = make_result(inst, plan, str(doc.get("method", "unknown")), "feasible",
                         runtime_s=_seconds(doc.get("runtime_s")),
                         bound=doc.get("bound"), objective=str(doc.get("objective_name", objectives.CANONICAL)))
    check_claims(doc, result.evaluation, source=solution)
    result = make_result(inst, plan, result.method, status, runtime_s=result.runtime_s,
                         bound=result.bound, objective=result.objective)
    note = binding_note(doc, inst)
    if note:
        click.echo(f"creds: note: {solution}: {note}", err=True)
    if as_json:
        print_json(result.to_solution(inst, schedule=True))
    else:
        from .display import print_schedule

        click.echo(f"{inst.name}: {solution} (method {result.method}, status {result.status})")
        print_schedule(inst, result.evaluation)


def _seconds(value: object) -> float:
    try:
        return float(value) if value is not None else 0.0  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return 0.0
