"""Instances named on the command line: files, set folders (checked against ``index.csv``), ``lib:NAME`` and ``-``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from instances import Instance, read_instance


def expand_instances(specs: Sequence[str], group: str | None = None) -> list[tuple[Instance, str]]:
    """Instances from files, folders of ``*.json`` (sets), ``lib:NAME`` (instance or set) and ``-``.

    ``-`` reads one instance from standard input.

    The group of an instance is ``group`` if given, else the name of the set
    folder it was found in (or of the file's folder).
    """
    from instances import library

    out: list[tuple[Instance, str]] = []
    if list(specs).count("-") > 1:
        raise ValueError("standard input ('-') can be read only once")
    for spec in specs:
        if spec == "-":
            from instances import read_instance_stream

            out.append((read_instance_stream(source="<stdin>"), group or "stdin"))
            continue
        if spec.startswith("lib:"):
            name = spec[4:].rstrip("/")
            cand = library.ROOT / name
            if cand.is_dir():
                out += _read_set(cand, group or cand.name, spec)
                continue
            out.append((library.load(name), group or "library"))
            continue
        p = Path(spec)
        if p.is_dir():
            out += _read_set(p, group or p.resolve().name, spec)
        else:
            out.append((read_instance(p), group or p.resolve().parent.name))
    return out


def _read_set(folder: Path, group: str, spec: str) -> list[tuple[Instance, str]]:
    """The instances of a set folder, checked against its ``index.csv`` when it has one.

    Parameters
    ----------
    folder
        The folder of ``*.json`` instance files.
    group
        Group label of its instances.
    spec
        The folder as the user named it (for messages).

    Returns
    -------
    list of (Instance, str)
        The instances in file-name order, each with ``group``.

    Raises
    ------
    ValueError
        The folder holds no ``*.json`` file, or its files and ``index.csv``
        disagree (a file the index does not list, a listed file that is
        missing, or a file whose content hash is not the one the index gives):
        one line naming the folder and the first such file.
    """
    paths = sorted(folder.glob("*.json"))
    index = folder / "index.csv"
    listed = _index_rows(index, spec) if index.is_file() else None
    if not paths:
        raise ValueError(f"{spec}: folder holds no instance files (*.json)")
    if listed is not None:
        names = {q.name for q in paths}
        extra = [q.name for q in paths if q.name not in listed]
        missing = sorted(set(listed) - names)
        if extra:
            raise ValueError(f"{spec}: files and index.csv disagree: {extra[0]} is not listed in "
                             f"index.csv ({len(extra)} such files; an interrupted or mixed set?)")
        if missing:
            raise ValueError(f"{spec}: files and index.csv disagree: index.csv lists {missing[0]}, "
                             f"which is missing ({len(missing)} such files)")
    out = []
    for q in paths:
        inst = read_instance(q)
        want = listed.get(q.name) if listed is not None else None
        if want and inst.content_hash != want:
            raise ValueError(f"{spec}: files and index.csv disagree: {q.name} does not have the "
                             "content hash index.csv gives (edited after the set was written?)")
        out.append((inst, group))
    return out


def _index_rows(index: Path, spec: str) -> dict[str, str]:
    """``file -> hash`` (``""`` when the index has no hash column) of a set's ``index.csv``."""
    import csv

    try:
        with open(index, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{spec}: cannot read index.csv ({exc})") from None
    out: dict[str, str] = {}
    for row in rows:
        name = (row.get("file") or "").strip()
        if not name:
            raise ValueError(f"{spec}: index.csv has a row without a file name "
                             "(expected a 'file' column)")
        out[name] = (row.get("hash") or "").strip()
    return out
