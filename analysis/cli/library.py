"""``creds library``: list the shipped instances and sets, or the members of one set."""

from __future__ import annotations

import csv
from collections import Counter
from pathlib import Path

import click

from instances import library


@click.command(help="""List the shipped library instances and sets (use them as lib:NAME).

\b
With SET (e.g. `creds library bench`), list the set's members instead: size,
status (easy: proven within 60 s, hard: proven, longer; open: no proof),
the best known plan (fires mitigated, destroyed area, method) and the
proven bound, from the set's best.csv; --status keeps one status.""")
@click.argument("set_name", required=False, metavar="[SET]")
@click.option("--status", "status", type=click.Choice(["easy", "hard", "open", "proven"]),
              default=None, help="With SET: only members of this status (proven: easy or hard).")
def command(set_name: str | None, status: str | None) -> None:
    if set_name is None:
        if status is not None:
            raise click.BadParameter("--status needs a SET", param_hint="--status")
        for name in library.names():
            inst = library.load(name)
            click.echo(f"lib:{name:<24} {inst.n_uavs} UAVs x {inst.n_fires} fires  {library.path(name)}")
        for s in _sets():
            n = sum(1 for _ in s.glob("*.json"))
            click.echo(f"set {s.name:<26} {n} instances{_proven(s)}  {s}")
        return
    folder = library.ROOT / set_name.removeprefix("lib:")
    if folder not in _sets():
        raise click.BadParameter(f"no shipped set {set_name!r}; shipped: "
                                 f"{', '.join(s.name for s in _sets())}", param_hint="SET")
    rows = _best(folder)
    if not rows:
        raise click.BadParameter(f"set {folder.name!r} has no best.csv", param_hint="SET")
    shown = 0
    for r in rows:
        st = _status(r)
        if status is not None and not (st == status or (status == "proven" and st != "open")):
            continue
        bound = (f"bound {r.get('bound_mitigated')} fires, {_num(r.get('bound_area'))}"
                 if r.get("bound_mitigated") not in (None, "") else "no bound")
        click.echo(f"lib:{folder.name}/{r['name']:<40} {r['n_uavs']:>3}x{r['n_fires']:<4} {st:<5} "
                   f"best {r.get('best_mitigated')} fires, {_num(r.get('best_area'))} "
                   f"({r.get('best_method') or '-'}); {bound}")
        shown += 1
    counts = Counter(_status(r) for r in rows)
    click.echo(f"{folder.name}: {len(rows)} instances, " +
               ", ".join(f"{counts.get(k, 0)} {k}" for k in ("easy", "hard", "open")) +
               (f"; {shown} shown" if status is not None else ""), err=True)


def _sets() -> list[Path]:
    return sorted(p for p in library.ROOT.iterdir() if (p / "index.csv").exists())


def _best(folder: Path) -> list[dict[str, str]]:
    best = folder / "best.csv"
    if not best.exists():
        return []
    with open(best, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _status(row: dict[str, str]) -> str:
    """The row's ``status`` (sets built before it was recorded: ``proven`` or ``open``)."""
    st = (row.get("status") or "").strip()
    if st:
        return st
    return "proven" if row.get("proven") == "True" else "open"


def _num(v: str | None) -> str:
    try:
        return f"area {float(v or ''):.6g}"
    except ValueError:
        return "area -"


def _proven(folder: Path) -> str:
    """``, K proven optima`` (and the statuses, when recorded) from the set's ``best.csv``."""
    rows = _best(folder)
    if not rows:
        return ""
    out = f", {sum(r.get('proven') == 'True' for r in rows)} proven optima"
    if any(r.get("status") for r in rows):
        c = Counter(_status(r) for r in rows)
        out += f" ({c.get('easy', 0)} easy, {c.get('hard', 0)} hard, {c.get('open', 0)} open)"
    return out
