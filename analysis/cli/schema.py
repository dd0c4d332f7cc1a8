"""``creds schema``: print the JSON Schema of a file format."""

from __future__ import annotations

import click


@click.command(help="""Print the JSON Schema (draft 2020-12) of creds-instance/1 or creds-solution/1.

\b
The schemas are shipped with the package (instances/schemas/). Validate a file
with any JSON Schema (draft 2020-12) tool, e.g. check-jsonschema
(pip install check-jsonschema):
  creds schema instance > instance.schema.json
  check-jsonschema --schemafile instance.schema.json my-instance.json
or let the toolkit's own readers check it (they exit 2 with one line on a bad file):
  creds solve my-instance.json --method edf > /dev/null
The readers check a little more than a schema can say: unique ids, positions
inside the area, routes that name the instance's UAVs and fires, the hash.""")
@click.argument("kind", type=click.Choice(["instance", "solution"]))
def command(kind: str) -> None:
    from instances import schemas

    click.echo(schemas.text(kind), nl=False)
