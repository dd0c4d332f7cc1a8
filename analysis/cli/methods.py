"""``creds methods``: list the registered methods."""

from __future__ import annotations

import click

from analysis import registry


@click.command(help="List the solution methods and whether each is available here.",
               epilog="A package of your own adds a method through the entry-point group "
                      "creds_toolkit.methods (docs/design.md, 'Adding a method').")
def command() -> None:
    width = max((len(n) for n in registry.names()), default=10)
    for name in registry.names():
        spec = registry.METHODS[name]
        mark = "yes" if registry.available(name) else "no "
        origin = "" if spec.origin == "built-in" else f"  [plug-in: {spec.origin}]"
        why = registry.problem(name)
        note = f"  ({why})" if why and spec.origin != "built-in" else ""
        click.echo(f"{name:<{width}} {spec.kind:<9} available: {mark}  "
                   f"{spec.description}{origin}{note}")
