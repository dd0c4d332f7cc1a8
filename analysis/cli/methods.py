"""``creds methods``: list the registered methods (and, with ``--options``, their options)."""

from __future__ import annotations

import click

from analysis import registry


@click.command(help="""List the solution methods and whether each is available here.

\b
With --options, list each method's options (name, valid values, default,
help), as given with --option KEY=VALUE to solve, compare and benchmark.""",
               epilog="A package of your own adds a method through the entry-point group "
                      "creds_toolkit.methods (docs/design.md, 'Adding a method').")
@click.option("--options", "show_options", is_flag=True,
              help="Also list every method's options: type and range, default, help.")
def command(show_options: bool) -> None:
    width = max((len(n) for n in registry.names()), default=10)
    for name in registry.names():
        spec = registry.METHODS[name]
        mark = "yes" if registry.available(name) else "no "
        origin = "" if spec.origin == "built-in" else f"  [plug-in: {spec.origin}]"
        why = registry.problem(name)
        note = f"  ({why})" if why and spec.origin != "built-in" else ""
        click.echo(f"{name:<{width}} {spec.kind:<9} available: {mark}  "
                   f"{spec.description}{origin}{note}")
        if show_options:
            _print_options(name)


def _print_options(name: str) -> None:
    from analysis import options

    if options.declared(name) is None:
        click.echo("    (options not declared: checked by trying the method once)")
        return
    rows = options.describe(name)
    if not rows:
        click.echo("    (no options)")
        return
    key_w = max(len(r[0]) for r in rows)
    rng_w = max(len(r[1]) for r in rows)
    for key, rng, default, text in rows:
        click.echo(f"    {key:<{key_w}}  {rng:<{rng_w}}  default {default}: {text}")
