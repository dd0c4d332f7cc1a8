"""``creds generate``: write one instance or a set of instances."""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click

from instances import generators, write_instance

from .common import SEED, FiniteFloat, prepare_folder, prepare_output

#: Largest sizes ``creds generate`` writes (an instance file of 100,000 fires is about 15 MB;
#: beyond, a typo such as ``--fires 1000000000`` would fill the disk).
MAX_FIRES = 100_000
MAX_UAVS = 10_000
MAX_COUNT = 100_000
#: Largest number of fires over all the instances of a set (about 1.5 GB of files).
MAX_SET_FIRES = 10_000_000


def _floats(text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"expected comma-separated numbers, got {text!r}") from None
    if not vals:
        raise click.BadParameter("expected at least one number")
    return vals


def _given(name: str) -> bool:
    """Whether the option ``name`` was given on the command line (not its default)."""
    ctx = click.get_current_context()
    return ctx.get_parameter_source(name) not in (None, click.core.ParameterSource.DEFAULT)


def check_set_folder(out_dir: str, *, force: bool) -> list[Path]:
    """Check the folder of a new set up front; return the files of an old set it replaces.

    A set is written into a fresh folder: a missing or empty ``out_dir`` is
    accepted. A non-empty one is refused, unless ``force`` is given and it holds
    exactly a set this command wrote (its ``index.csv`` and the files that index
    lists, nothing else): those files are returned, to be replaced once the new
    set is complete. Any other file is never deleted: the folder is refused,
    naming the first such file.

    Parameters
    ----------
    out_dir
        The ``--out-dir`` given.
    force
        Whether an earlier set in ``out_dir`` may be replaced.

    Returns
    -------
    list of Path
        The files of the old set (empty when the folder is missing or empty).

    Raises
    ------
    click.BadParameter
        ``out_dir`` is a file, its parent is not writable, or it is not empty
        and may not (or cannot safely) be replaced.
    """
    import csv

    d = Path(out_dir).absolute()
    if d.exists() and not d.is_dir():
        raise click.BadParameter(f"{out_dir}: exists and is not a folder", param_hint="--out-dir")
    parent = d.absolute().parent
    prepare_folder(str(parent), "--out-dir")
    if not d.exists():
        return []
    entries = sorted(d.iterdir())
    if not entries:
        return []
    if not force:
        raise click.BadParameter(f"{out_dir}: folder is not empty ({len(entries)} entries); a set "
                                 "is written into a fresh folder (--force replaces a set "
                                 "generated there before)", param_hint="--out-dir")
    index = d / "index.csv"
    listed: set[str] = set()
    if index.is_file():
        try:
            with open(index, newline="", encoding="utf-8") as fh:
                listed = {(r.get("file") or "").strip() for r in csv.DictReader(fh)}
        except (OSError, UnicodeDecodeError, csv.Error):
            listed = set()
    for e in entries:
        if e.name == "index.csv" and listed:
            continue
        if not (e.is_file() and not e.is_symlink() and e.name in listed and e.suffix == ".json"):
            raise click.BadParameter(f"{out_dir}: --force replaces only a set generated there "
                                     f"before (index.csv and the files it lists), but the folder "
                                     f"also holds {e.name}; choose a fresh folder",
                                     param_hint="--out-dir")
    return entries


def write_set(out_dir: str, owned: Sequence[Path], kind: str, count: int, seed: int,
              params: dict[str, Any]) -> int:
    """Write a set into a temporary sibling of ``out_dir`` and rename it into place at the end.

    The files are written into ``.NAME.partial-PID`` beside ``out_dir``,
    ``index.csv`` last; only a complete set is renamed to ``out_dir`` (after
    the files of an old set, ``owned``, are removed). An interrupted or failed
    run (Ctrl-C included) removes the temporary folder: no partial set is left.

    Returns
    -------
    int
        The number of instances written.
    """
    d = Path(out_dir).absolute()
    tmp = d.absolute().parent / f".{d.name}.partial-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    try:
        paths = generators.generate_set(tmp, kind, count, seed, **params)
        if not (tmp / "index.csv").is_file():
            raise RuntimeError("the set was written without its index.csv")
        for f in owned:
            f.unlink()
        if d.exists():
            d.rmdir()  # empty now: fails (keeps everything) if anything new appeared in it
        os.replace(tmp, d)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return len(paths)


@click.command(help="""Generate an instance (-o FILE.json) or a set (--count N --out-dir DIR).

\b
Kinds: uniform, clustered, popup (need --uavs and --fires) and paper (the CREDS
paper's Monte-Carlo settings: --fires 15|20|25, --team, run = --seed).
A set is a folder of instance files plus index.csv; the same --seed gives
byte-identical files. A set is written into a fresh (missing or empty)
folder: it appears only when complete, with index.csv; --force replaces a set
generated there before, never other files. With --out-dir and no --count, one file is written into
the folder, named after the instance. -o refuses to replace an existing file
unless --force. At most 100,000 fires, 10,000 UAVs, 100,000 instances and
10,000,000 fires in a set.""")
@click.option("--kind", type=click.Choice(["uniform", "clustered", "popup", "paper"]),
              default="uniform", show_default=True)
@click.option("--uavs", type=click.IntRange(min=1, max=MAX_UAVS), default=5, show_default=True)
@click.option("--fires", type=click.IntRange(min=0, max=MAX_FIRES), default=20, show_default=True)
@click.option("--seed", type=SEED, default=0, show_default=True,
              help="Seed (for paper: the run of a single file, the set seed of a set).")
@click.option("--team", type=click.Choice(["homogeneous", "heterogeneous"]),
              default="heterogeneous", show_default=True, help="paper kind only.")
@click.option("--spread-rate", type=FiniteFloat(min=0), default=generators.PAPER_SPREAD_RATE,
              show_default=True, help="Radial spread rate (m/s).")
@click.option("--speed", default=None, help="UAV speed(s) m/s, one value or comma list per UAV.")
@click.option("--quench-rate", default=None, help="UAV quench rate(s) m^2/s, one or per UAV.")
@click.option("--size", type=FiniteFloat(min=0, min_open=True), default=1000.0,
              show_default=True, help="Side of the square area (m).")
@click.option("--clusters", type=click.IntRange(min=1), default=3, show_default=True,
              help="clustered kind: number of ignition points.")
@click.option("--popup-fraction", type=FiniteFloat(0, 1), default=0.3, show_default=True,
              help="popup kind: fraction of fires igniting later.")
@click.option("--horizon", type=FiniteFloat(min=0, min_open=True), default=600.0,
              show_default=True, help="popup kind: latest ignition time (s).")
@click.option("--count", type=click.IntRange(min=1, max=MAX_COUNT), default=None,
              help="Generate a set of N instances (needs --out-dir).")
@click.option("--out-dir", type=click.Path(file_okay=False), default=None, help="Folder of the set.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="File of a single instance (stdout if neither -o nor --out-dir).")
@click.option("--force", is_flag=True,
              help="Let -o replace an existing file, --count replace a set in --out-dir.")
def command(kind: str, uavs: int, fires: int, seed: int, team: str, spread_rate: float,
            speed: str | None, quench_rate: str | None, size: float, clusters: int,
            popup_fraction: float, horizon: float, count: int | None, out_dir: str | None,
            output: str | None, force: bool) -> None:
    if output is not None and out_dir is not None:
        raise click.BadParameter("give either -o FILE or --out-dir DIR", param_hint="--out-dir")
    if count is not None and out_dir is None:
        raise click.BadParameter("a set needs --out-dir", param_hint="--count")
    if count is not None and count * max(fires, 1) > MAX_SET_FIRES:
        raise click.BadParameter(f"{count} instances of {fires} fires exceed the "
                                 f"{MAX_SET_FIRES:,} fires a set may hold", param_hint="--count")
    if kind != "paper" and _given("team"):
        raise click.BadParameter(f"--team applies to --kind paper only, not {kind}",
                                 param_hint="--team")
    prepare_output(output, "--output", force=force)
    if out_dir is not None and count is None:
        prepare_folder(out_dir, "--out-dir")
    owned: list[Path] = []
    if count is not None and out_dir is not None:
        owned = check_set_folder(out_dir, force=force)
    sp, qr = _floats(speed), _floats(quench_rate)
    for label, vals in (("--speed", sp), ("--quench-rate", qr)):
        if vals is not None and any(not (0 < v < float("inf")) for v in vals):
            raise click.BadParameter("must be positive and finite", param_hint=label)
        if vals is not None and len(vals) not in (1, uavs):
            raise click.BadParameter(f"give 1 or {uavs} values", param_hint=label)
    params: dict[str, Any] = {"spread_rate": spread_rate}
    if kind == "paper":
        params.update(n_fires=fires, team=team)
        if uavs != 5:
            params["n_uavs"] = uavs
        if sp is not None:
            params["speed"] = sp
        if qr is not None:
            params["quench_rate"] = qr
    else:
        params.update(n_uavs=uavs, n_fires=fires, width=size, height=size)
        if sp is not None:
            params["speed"] = sp
        if qr is not None:
            params["quench_rate"] = qr
        if kind == "clustered":
            params["n_clusters"] = clusters
        if kind == "popup":
            params.update(popup_fraction=popup_fraction, horizon=horizon)
    if count is not None and out_dir is not None:
        n = write_set(out_dir, owned, kind, count, seed, params)
        click.echo(f"wrote {n} instances and index.csv to {out_dir}", err=True)
        return
    if kind == "paper":
        p = dict(params)
        inst = generators.paper(int(p.pop("n_fires")), str(p.pop("team")), run=seed, **p)
    else:
        p = dict(params)
        n_u, n_f = int(p.pop("n_uavs")), int(p.pop("n_fires"))
        inst = generators.GENERATORS[kind](n_u, n_f, seed, **p)
    if out_dir is not None:
        output = str(Path(out_dir) / f"{inst.name}.json")
        prepare_output(output, "--out-dir", force=force)
    if output:
        write_instance(inst, Path(output))
        click.echo(f"wrote {output}", err=True)
    else:
        click.echo(inst.to_json(), nl=False)
