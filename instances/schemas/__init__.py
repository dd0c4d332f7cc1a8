"""JSON Schemas (draft 2020-12) of the two file formats, shipped with the package.

``creds-instance-1.schema.json`` and ``creds-solution-1.schema.json`` describe
the structure, types and ranges of ``creds-instance/1`` and
``creds-solution/1`` documents. The readers (:func:`instances.read_instance`,
:func:`instances.read_solution`) check everything a schema says and a few
things a schema cannot: unique ids, positions inside the area, routes naming
the instance's own UAVs and fires, the instance hash. ``creds schema
instance|solution`` prints them.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: Schema name -> file, beside this module.
FILES = {
    "instance": "creds-instance-1.schema.json",
    "solution": "creds-solution-1.schema.json",
}

ROOT = Path(__file__).resolve().parent


def path(name: str) -> Path:
    """The file of schema ``name`` (``"instance"`` or ``"solution"``)."""
    if name not in FILES:
        raise KeyError(f"unknown schema {name!r}; choose one of {', '.join(FILES)}")
    return ROOT / FILES[name]


def text(name: str) -> str:
    """The schema ``name`` as shipped (JSON text)."""
    return path(name).read_text(encoding="utf-8")


def load(name: str) -> dict[str, Any]:
    """The schema ``name`` as a dict."""
    doc: dict[str, Any] = json.loads(text(name))
    return doc
