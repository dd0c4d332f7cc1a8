"""``creds solve``: solve one instance with one method."""

from __future__ import annotations

import time

import click

from analysis import registry

from .common import (
    SECONDS,
    SEED,
    add_log_handler,
    check_method_options,
    load_instance,
    objective_option,
    parse_method_options,
    prepare_output,
    print_json,
)


@click.command(help="""Solve INSTANCE (a file, lib:NAME, or - for standard input) with a method.

\b
Options of the method are given as --option KEY=VALUE (repeatable; values are
JSON when they parse as JSON), e.g. --option max_fires=10 for enumerate.""")
@click.argument("instance", metavar="INSTANCE")
@click.option("-m", "--method", default="creds", show_default=True,
              help=f"Method name: {', '.join(registry.names())} (see `creds methods`).")
@objective_option("Figure minimised after the number of fires mitigated.")
@click.option("--time-limit", type=SECONDS, default=None,
              help="Time limit in seconds (exact solvers; CREDS stops consensus at it).")
@click.option("--seed", type=SEED, default=0, show_default=True,
              help="Random seed, 0 to 2^31 - 1.")
@click.option("--option", "option", multiple=True, metavar="KEY=VALUE",
              help="A method option (repeatable), e.g. max_fires=10.")
@click.option("--log", "--verbose", "log", is_flag=True,
              help="Log progress on stderr; sets CREDS_SOLVER_LOG=1, the switch for the "
                   "backends' own solver logs (HiGHS, CP-SAT).")
@click.option("--json", "as_json", is_flag=True, help="Print exactly a creds-solution/1 object.")
@click.option("--schedule", is_flag=True, help="With --json, add the per-fire schedule under `fires`.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Also write the solution to this file (its folder is created); never the "
                   "instance, and an existing file only with --force.")
@click.option("--force", is_flag=True, help="Let -o replace an existing file.")
def command(instance: str, method: str, objective: str, time_limit: float | None, seed: int,
            option: tuple[str, ...], log: bool, as_json: bool, schedule: bool,
            output: str | None, force: bool) -> None:
    started = time.perf_counter()  # an exact method's time limit counts from here (imports, reading)
    try:
        fn = registry.get(method)
    except KeyError as exc:
        raise click.BadParameter(str(exc.args[0]), param_hint="--method") from None
    opts = parse_method_options(option, method)
    inst = load_instance(instance)
    prepare_output(output, "--output", force=force, inputs=(instance,))
    check_method_options(method, opts)
    add_log_handler(log)
    from analysis.runner import budget_from

    with budget_from(started):
        result = fn(inst, objective=objective, time_limit=time_limit, seed=seed, **opts)
    if output:
        from instances import write_solution

        write_solution(result, inst, output, schedule=schedule)
    if as_json:
        print_json(result.to_solution(inst, schedule=schedule))
    else:
        from .display import print_result

        print_result(inst, result)
