"""``creds generate``: write one instance or a set of instances."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from instances import generators, write_instance

from .common import FiniteFloat, prepare_folder, prepare_output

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


@click.command(help="""Generate an instance (-o FILE.json) or a set (--count N --out-dir DIR).

\b
Kinds: uniform, clustered, popup (need --uavs and --fires) and paper (the CREDS
paper's Monte-Carlo settings: --fires 15|20|25, --team, run = --seed).
A set is a folder of instance files plus index.csv; the same --seed gives
byte-identical files. With --out-dir and no --count, one file is written into
the folder, named after the instance. -o refuses to replace an existing file
unless --force. At most 100,000 fires, 10,000 UAVs, 100,000 instances and
10,000,000 fires in a set.""")
@click.option("--kind", type=click.Choice(["uniform", "clustered", "popup", "paper"]),
              default="uniform", show_default=True)
@click.option("--uavs", type=click.IntRange(min=1, max=MAX_UAVS), default=5, show_default=True)
@click.option("--fires", type=click.IntRange(min=0, max=MAX_FIRES), default=20, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True,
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
@click.option("--force", is_flag=True, help="Let -o replace an existing file.")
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
    prepare_output(output, "--output", force=force)
    if out_dir is not None:
        prepare_folder(out_dir, "--out-dir")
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
        paths = generators.generate_set(out_dir, kind, count, seed, **params)
        click.echo(f"wrote {len(paths)} instances and index.csv to {out_dir}", err=True)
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
