"""Method discovery reads the entry points of ``sys.path`` itself, as ``importlib.metadata`` does."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any


def _as_tuples(eps: Any) -> list[tuple[str, str, str | None]]:
    return [(e.name, e.value, e.dist.name) for e in eps]


def test_method_discovery_reads_what_importlib_metadata_reads(tmp_path: Path,
                                                              monkeypatch: Any) -> None:
    """``analysis.registry`` reads the entry points of ``sys.path`` itself (start-up speed):
    the same list as ``importlib.metadata``, here and with plug-ins, a duplicate, comments."""
    from importlib.metadata import entry_points

    from analysis import registry

    assert _as_tuples(registry._group_entry_points()) == _as_tuples(
        entry_points(group=registry.GROUP))
    first, later = tmp_path / "first", tmp_path / "later"
    for where, folder, name, body in (
            (first, "my_plugin-1.0.dist-info", "My.Plugin", "[creds_toolkit.methods]\n# a note\n"
             "zeta = my_plugin.solve:run\nalpha=my_plugin:spec [extra]\n\n[other]\nx = y:z\n"),
            (later, "My_Plugin-0.9.dist-info", "my-plugin", "[creds_toolkit.methods]\nold = a:b\n"),
            (first, "second.thing-2.egg-info", "second.thing",
             "[creds_toolkit.methods]\n edf = s:t \n"),
            (first, "nothing-1.dist-info", "nothing", "[console_scripts]\nn = m:f\n")):
        (where / folder).mkdir(parents=True)
        meta = "PKG-INFO" if folder.endswith(".egg-info") else "METADATA"
        (where / folder / meta).write_text(f"Metadata-Version: 2.1\nName: {name}\n\n")
        (where / folder / "entry_points.txt").write_text(body)
    monkeypatch.setattr(sys, "path", [str(first), *sys.path, str(later)])
    ours = _as_tuples(registry._group_entry_points())
    assert sorted(ours) == sorted(_as_tuples(entry_points(group=registry.GROUP)))
    assert ("zeta", "my_plugin.solve:run", "My.Plugin") in ours
    assert ("alpha", "my_plugin:spec [extra]", "My.Plugin") in ours
    assert not any(n in ("old", "x", "n") for n, _, _ in ours)
