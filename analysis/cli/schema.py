"""``creds schema``: print the JSON Schema of a file format."""

from __future__ import annotations

import click


@click.command(help="""Print the JSON Schema (draft 2020-12) of creds-instance/1 or creds-solution/1.

\b
The schemas are shipped with the package (instances/schemas/). Validate a file
with any JSON Schema tool, e.g.
  creds schema instance > instance.schema.json
  python -m jsonschema -i my-instance.json instance.schema.json
The readers check a little more than a schema can say: unique ids, positions
inside the area, routes that name the instance's UAVs and fires, the hash.""")
@click.argument("kind", type=click.Choice(["instance", "solution"]))
def command(kind: str) -> None:
    from instances import schemas

    click.echo(schemas.text(kind), nl=False)
