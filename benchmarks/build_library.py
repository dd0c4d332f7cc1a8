"""Build the shipped instance sets under ``instances/library/`` and their best-value indexes.

Usage (from the repository root)::

    .venv/bin/python benchmarks/build_library.py                 # every set
    .venv/bin/python benchmarks/build_library.py --sets tiny     # one set
    .venv/bin/python benchmarks/build_library.py --jobs 2 --exact-time-limit 20
    .venv/bin/python benchmarks/build_library.py --sets paper --exact-time-limit 30 --db /tmp/paper.db

Sets (each a folder with the instance files, ``index.csv`` in the format of
:func:`instances.generators.generate_set`, ``best.csv`` and ``README.md``):

``tiny``
    24 instances, 2-3 UAVs x 4-6 fires, uniform and clustered, spread
    rates U(0.04, 0.22) m/s in a 600 m square (so that some fires are lost). Every instance has
    a certified optimum: brute-force enumeration (``enumerate``), cross-checked
    by every other exact method available.
``paper``
    The CREDS paper's settings: homogeneous and heterogeneous teams of 5 UAVs,
    15/20/25 fires at the paper's fixed centres (set 0), runs 0-9 of each case
    (60 instances), spread rate ``PAPER_SPREAD_RATE``; best known values from
    the heuristics and from ``routes`` and ``cpsat`` with ``--exact-time-limit``
    (the shipped set: 30 s; the MILP is hopeless at 15 fires and not run).
``paper-large``
    10 UAVs x 50 fires at the paper's density (a square of side 1000 sqrt(2) m),
    both teams, runs 0-4 each (10 instances); best values from the heuristics
    and ``routes`` (run with ``--exact-time-limit``; the shipped set: 300 s).
``paper-xl``
    20 UAVs x 100 fires at the paper's density (a 2000 m square), both teams,
    runs 0-4 each (10 instances); best values from the heuristics and ``routes``.
``scale``
    Large instances for runtime studies: 5x50, 10x100, 20x200 and 50x500
    (UAVs x fires), 3 seeds each, the area growing with the team so that the
    density of fires per UAV stays that of a 1 km square for 5 UAVs; spread
    rate fixed at 0.07 m/s (independent of the paper preset's calibration).

``best.csv`` has one row per instance: the best plan found by any method run
(``best_method``, its figures and routes as JSON), whether it is a proven
optimum (``proven``), and the tightest bound proven (``bound_mitigated``,
``bound_area``); for a proven one the exact methods whose runs proved it
(``certified_by``) and the fastest proof's seconds (``proof_s``), for an open
one the count bound's gap to the best plan (``count_gap``) and the exact runs'
longest seconds (``exact_s``). The canonical objective is used throughout (most fires
mitigated, then least destroyed area). Runs are stored in ``--db``
(resumable: rerunning only runs what is missing).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from analysis import registry
from analysis.campaign import build_tasks, run_campaign
from analysis.gaps import references
from analysis.reference import EASY_S, status_of
from analysis.report import prepare
from analysis.store import ResultsStore
from instances import Instance, generators, objectives, write_instance
from instances.library import ROOT

HEURISTICS = ("edf", "greedy", "creds", "baseline")
EXACT = ("enumerate", "routes", "cpsat", "milp")


def tiny() -> list[Instance]:
    out = []
    for k, (m, n) in enumerate(((2, 4), (2, 5), (3, 5), (3, 6))):
        for j in range(6):
            gen: Callable[..., Instance] = generators.uniform if j % 2 == 0 else generators.clustered
            kw: dict[str, Any] = {"cluster_std": 80.0, "n_clusters": 2} if j % 2 else {}
            seed = generators.instance_seed(100 + k, j)
            inst = gen(m, n, seed, width=600.0, height=600.0, spread_rate=(0.04, 0.22),
                       name=f"tiny-{m}x{n}-{'u' if j % 2 == 0 else 'c'}{j}", **kw)
            out.append(inst)
    return out


def paper() -> list[Instance]:
    return [generators.paper(n, team, run=r, set_seed=0)
            for team in ("homogeneous", "heterogeneous") for n in (15, 20, 25) for r in range(10)]


def paper_scaled(factor: int) -> list[Instance]:
    """``5 factor`` UAVs x ``25 factor`` fires at the paper's density (the team and the area
    ``factor`` times the paper's), 5 runs per team."""
    side = 1000.0 * math.sqrt(float(factor))
    return [generators.paper(25 * factor, team, run=r, set_seed=0, n_uavs=5 * factor, width=side,
                             height=side)
            for team in ("homogeneous", "heterogeneous") for r in range(5)]


def paper_large() -> list[Instance]:
    """10 UAVs x 50 fires at the paper's density, 5 runs per team."""
    return paper_scaled(2)


def paper_xl() -> list[Instance]:
    """20 UAVs x 100 fires at the paper's density, 5 runs per team."""
    return paper_scaled(4)


def scale() -> list[Instance]:
    out = []
    for m, n in ((5, 50), (10, 100), (20, 200), (50, 500)):
        side = 1000.0 * math.sqrt(m / 5)
        for j in range(3):
            out.append(generators.uniform(m, n, generators.instance_seed(500 + m, j), width=side,
                                          height=side, spread_rate=0.07,
                                          name=f"scale-{m}x{n}-s{j}"))
    return out


#: ``lib:bench`` axes: spread rates (m/s) by level, teams, layouts and ignition kinds.
BENCH_SPREAD = {"lo": 0.05, "mid": generators.PAPER_SPREAD_RATE, "hi": 0.10}
BENCH_TEAMS = ("homogeneous", "heterogeneous", "mixed")
BENCH_LAYOUTS = ("uniform", "clustered")
BENCH_IGNITIONS = ("zero", "popup")
#: ``lib:bench`` sizes (UAVs, fires) crossed with every team, layout, ignition and spread.
#: The first build had 5x50 in place of 10x40: `routes` proved 7 of its 36 in 60 s, so it was
#: replaced (in place, so that every other member keeps its seed) by a size of which most
#: are proven; 10 fires per UAV stays in the set with 3x30.
BENCH_FULL = ((5, 10), (5, 15), (5, 20), (5, 25), (5, 30), (5, 35), (5, 40), (10, 40),
              (3, 15), (3, 30), (10, 20), (10, 30), (10, 50), (20, 40))
#: Larger sizes, one instance per team and layout (fires igniting at 0, the paper's spread).
BENCH_LARGE = ((20, 100), (50, 250), (50, 500))
#: Pop-up fires: the share igniting later, uniform in (0, horizon] s.
BENCH_POPUP = (0.3, 300.0)


def bench_instance(m: int, n: int, team: str, layout: str, ignition: str, spread: str,
                   seed: int) -> Instance:
    """One ``lib:bench`` instance: ``m`` UAVs and ``n`` fires at the paper's density.

    The area grows with the team (a square of side ``1000 sqrt(m / 5)`` m: the
    paper's 1 km square for 5 UAVs), so ``n / m`` is the load per UAV. Teams:
    ``homogeneous`` (20 m/s, 20 m^2/s), ``heterogeneous`` (the paper's pattern
    26/26, 26/26, 16/16, 16/16, 16/16, repeated) and ``mixed`` (speeds and quench
    rates drawn independently, uniform in [14, 28], to 0.1). Layouts: fires
    uniform, or in ``max(3, round(3 m / 5))`` Gaussian clusters of 100 m. Ignition:
    all at 0, or :data:`BENCH_POPUP` (a share of fires igniting later).
    """
    side = 1000.0 * math.sqrt(m / 5)
    if team == "homogeneous":
        speed: list[float] = [20.0] * m
        quench = [20.0] * m
    elif team == "heterogeneous":
        pat = generators.PAPER_TEAMS["heterogeneous"]
        speed = [pat[0][k % 5] for k in range(m)]
        quench = [pat[1][k % 5] for k in range(m)]
    else:
        rng = np.random.default_rng([seed, 31])
        speed = np.round(rng.uniform(14.0, 28.0, m), 1).tolist()
        quench = np.round(rng.uniform(14.0, 28.0, m), 1).tolist()
    kw: dict[str, Any] = {"width": side, "height": side, "speed": speed, "quench_rate": quench,
                          "spread_rate": BENCH_SPREAD[spread]}
    if layout == "clustered":
        kw.update(n_clusters=max(3, round(3 * m / 5)), cluster_std=100.0)
    tag = {"homogeneous": "homo", "heterogeneous": "hetero", "mixed": "mixed"}[team]
    name = f"bench-{m}x{n}-{tag}-{layout[:3]}-{'pop' if ignition == 'popup' else 'zero'}-{spread}"
    if ignition == "popup":
        inst = generators.popup(m, n, seed, popup_fraction=BENCH_POPUP[0],
                                horizon=BENCH_POPUP[1], base=layout, **kw)
    else:
        gen: Callable[..., Instance] = generators.uniform if layout == "uniform" else generators.clustered
        inst = gen(m, n, seed, **kw)
    axes = {"team": team, "n_uavs": m, "fires_per_uav": n // m if n % m == 0 else round(n / m, 2),
            "layout": layout, "ignition": ignition, "spread": spread}
    return inst.replace(name=name, meta=dict(inst.meta, axes=axes))


def bench() -> list[Instance]:
    """``lib:bench``: :data:`BENCH_FULL` sizes x teams x layouts x ignitions x spreads, plus
    :data:`BENCH_LARGE` per team and layout; seeds from ``instance_seed(900, k)``."""
    combos = [(m, n, t, lay, ig, sp) for m, n in BENCH_FULL for t in BENCH_TEAMS
              for lay in BENCH_LAYOUTS for ig in BENCH_IGNITIONS for sp in BENCH_SPREAD]
    combos += [(m, n, t, lay, "zero", "mid") for m, n in BENCH_LARGE for t in BENCH_TEAMS
               for lay in BENCH_LAYOUTS]
    return [bench_instance(m, n, t, lay, ig, sp, generators.instance_seed(900, k))
            for k, (m, n, t, lay, ig, sp) in enumerate(combos)]


SETS: dict[str, tuple[Callable[[], list[Instance]], tuple[str, ...], tuple[str, ...], str]] = {
    "tiny": (tiny, HEURISTICS, EXACT, "Tiny instances, 2-3 UAVs x 4-6 fires, every optimum certified by enumeration"),
    "paper": (paper, HEURISTICS, ("routes", "cpsat"), f"The CREDS paper's Monte-Carlo settings, spread rate {generators.PAPER_SPREAD_RATE:g} m/s (PAPER_SPREAD_RATE at build time)"),
    "paper-large": (paper_large, HEURISTICS, ("routes",), f"The paper's settings at twice the size: 10 UAVs x 50 fires in a {1000 * math.sqrt(2):.0f} m square (the paper's density), both teams, spread rate {generators.PAPER_SPREAD_RATE:g} m/s; best known values from the heuristics and `routes` (branch-and-price)"),
    "paper-xl": (paper_xl, HEURISTICS + ("creds-exchange", "cbba"), ("routes",), f"The paper's settings at four times the size: 20 UAVs x 100 fires in a 2000 m square (the paper's density), both teams, spread rate {generators.PAPER_SPREAD_RATE:g} m/s; best known values from the heuristics and `routes` (branch-and-price)"),
    "scale": (scale, ("edf", "creds", "baseline", "greedy", "creds-exchange", "cbba"), ("routes",),
              "Scale set, 5x50 up to 50x500 (UAVs x fires), best known values from the heuristics and `routes` (branch-and-price; proven or bounded)"),
    "bench": (bench, ("edf", "greedy", "creds", "baseline", "creds-exchange", "cbba"), ("routes",),
              "The benchmark set: 5x10 to 20x100 (UAVs x fires) at the paper's density across teams, "
              "loads per UAV, layouts, ignition times and spread rates, plus 50x250 and 50x500; "
              "each instance easy, hard or open. Its first build had 5x50 in place of 10x40; "
              "`routes` proved 7 of those 36 in 60 s, so they were replaced by a size of which "
              "most are proven (every other member kept its seed)"),
}



def write_set(name: str, insts: list[Instance]) -> Path:
    folder = ROOT / name
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.json"):
        old.unlink()
    rows = []
    for inst in insts:
        p = write_instance(inst, folder / f"{inst.name}.json")
        rows.append({"name": inst.name, "file": p.name, "n_uavs": inst.n_uavs,
                     "n_fires": inst.n_fires, "seed": inst.meta.get("seed", ""),
                     "set_seed": inst.meta.get("params", {}).get("set_seed", ""),
                     "generator": inst.meta.get("generator", ""),
                     "params": json.dumps(inst.meta.get("params", {}), sort_keys=True),
                     "hash": inst.content_hash, **dict(inst.meta.get("axes", {}))})
    _csv(folder / "index.csv", rows)
    return folder


def _csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


#: The second certificates of shipped optima: ``benchmarks/milp_certify.py`` and
#: ``benchmarks/cpsat_certify.py`` (each backend in cutoff mode from the shipped plan).
CERTIFICATES = Path(__file__).parent / "results"


def certificates(folder: Path = CERTIFICATES) -> dict[str, dict[str, float]]:
    """Per instance name, the backends whose cutoff run certified a shipped optimum, with the
    certified area (``milp``: exact; ``cpsat``: within its tolerance, 1e-3 relative by
    default, so it is listed as ``cpsat(1e-3)``)."""
    out: dict[str, dict[str, float]] = {}
    for path in sorted(folder.glob("milp_certify_*.jsonl")):
        for line in path.read_text(encoding="utf-8").splitlines():
            r = json.loads(line)
            if r.get("verdict") == "certified" and r.get("status") == "optimal":
                out.setdefault(r["instance"], {})["milp"] = float(r["area"])
    for path in sorted(folder.glob("cpsat_certify_*.jsonl")):
        for line in path.read_text(encoding="utf-8").splitlines():
            r = json.loads(line)
            if r.get("status") == "optimal" and r["area"] <= r["shipped_area"] * (1 + 1e-12):
                out.setdefault(r["name"], {})["cpsat(1e-3)"] = float(r["area"])
    return out


def best_index(name: str, insts: list[Instance], db: Path) -> list[dict[str, Any]]:
    with ResultsStore(db, create=False) as st:
        df = prepare(st.dataframe(decode_json=True))
    df = df[(df["instance_group"] == name) & (df["status"] != "error") & (df["kind"] == "solve")]
    refs = references(df)
    certs = certificates()
    rows = []
    for inst in insts:
        g = df[df["instance_hash"] == inst.content_hash]
        g = g.sort_values("status", key=lambda s: s != "optimal", kind="stable")  # proofs first
        opt = g[g["status"] == "optimal"]
        for r in opt.itertuples():  # every exact method that claims optimality must agree
            if objectives.compare(r._asdict(), opt.iloc[0].to_dict()) != 0:
                raise AssertionError(f"{inst.name}: {r.method} and {opt.iloc[0]['method']} "
                                     "both claim optimality with different values")
        best = None
        for r in g.itertuples():
            if best is None or objectives.compare(r._asdict(), best._asdict()) < 0:
                best = r
        ref = refs.loc[(inst.content_hash, "area")] if (inst.content_hash, "area") in refs.index else None
        proven = bool(ref is not None and ref["ref_kind"] == "optimum")
        if ref is not None and proven and best is not None:  # the optimum is the best plan found
            if objectives.compare(best._asdict(), {"mitigated": ref["ref_mitigated"],
                                                   "area": ref["ref_value"]}) != 0:
                raise AssertionError(f"{inst.name}: {best.method} beats the proven optimum")
        b = g[g["bound_mitigated"].notna()]
        rows.append({
            "name": inst.name, "hash": inst.content_hash, "n_uavs": inst.n_uavs,
            "n_fires": inst.n_fires,
            "best_method": "" if best is None else best.method,
            "best_mitigated": "" if best is None else int(best.mitigated),
            "best_area": "" if best is None else repr(float(best.area)),
            "proven": proven,
            "bound_mitigated": "" if ref is None else int(ref["ref_mitigated"]),
            "bound_area": "" if ref is None else repr(float(ref["ref_value"])),
            "bound_method": "" if ref is None else ref["ref_method"],
            "methods_run": ",".join(sorted(g["method"].unique())),
            "exact_runs": int(len(b)),
            # every exact method whose run proved the optimum, and the fastest proof
            "certified_by": ",".join(sorted(set(opt["method"].unique()) | {
                m for m, area in certs.get(inst.name, {}).items()
                if best is not None and abs(area - float(best.area)) <= 1e-6 * float(best.area)}))
            if proven else "",
            "proof_s": repr(round(float(opt["runtime_s"].min()), 3)) if proven and len(opt) else "",
            "status": status_of(proven, float(opt["runtime_s"].min()) if proven and len(opt) else None),
            # unproven: the count bound's gap to the best plan, and the exact runs' longest time
            "count_gap": "" if proven or ref is None or best is None
            else int(ref["ref_mitigated"]) - int(best.mitigated),
            "exact_s": repr(round(float(b["runtime_s"].max()), 3)) if len(b) else "",
            "found_at": "" if best is None else str(best.finished_at or ""),
            "toolkit_version": "" if best is None else str(best.toolkit_version or ""),
            "best_routes": "" if best is None else json.dumps(best.routes, sort_keys=True),
        })
    return rows


def _figure_gap(row: dict[str, Any]) -> float:
    """An open row's relative figure gap to its bound at a proven count (``inf`` otherwise)."""
    try:
        if int(row["bound_mitigated"]) != int(row["best_mitigated"]):
            return math.inf
        best, bound = float(row["best_area"]), float(row["bound_area"])
    except (TypeError, ValueError):
        return math.inf
    return (best - bound) / best if best > 0 else math.inf


def axes_readme(name: str, desc: str, insts: list[Instance], rows: list[dict[str, Any]],
                methods: list[str], args: argparse.Namespace) -> str:
    """The README of a set whose instances carry ``meta["axes"]``: status counts per axis."""
    status = {r["hash"]: r["status"] for r in rows}
    axes = {i.content_hash: dict(i.meta.get("axes", {}), size=f"{i.n_uavs}x{i.n_fires}")
            for i in insts}
    n = len(insts)
    tot = {k: sum(v == k for v in status.values()) for k in ("easy", "hard", "open")}
    cmd = (f"benchmarks/build_library.py --sets {name} --exact-time-limit {args.exact_time_limit:g}"
           + (f" --hard-time-limit {args.hard_time_limit:g}" if args.hard_time_limit else "")
           + (f" --hard-max-fires {args.hard_max_fires}" if args.hard_max_fires else "")
           + (f" --hard-max-gap {args.hard_max_gap:g}" if args.hard_max_gap is not None else "")
           + f" --jobs {args.jobs}")
    lines = [f"# Instance set `{name}`", "", f"{desc}.", "",
             f"{n} instances: {tot['easy']} easy, {tot['hard']} hard, {tot['open']} open "
             f"({100 * (tot['easy'] + tot['hard']) / max(n, 1):.1f} % proven).", "",
             f"Status: `easy` = proven optimal (most fires mitigated, then least destroyed area) "
             f"by an exact run in at most {EASY_S:g} s, `hard` = proven by a longer run, `open` = "
             "no proof (the best known plan and the best proven bound are given). Exact runs: "
             f"{', '.join(m for m in methods if m in EXACT)} with a time limit of "
             f"{args.exact_time_limit:g} s"
             + (f", then {args.hard_time_limit:g} s on the instances still open"
                + (f" of at most {args.hard_max_fires} fires" if args.hard_max_fires else "")
                + (f" whose count was proven and area within {100 * args.hard_max_gap:g} % of its "
                   "bound" if args.hard_max_gap is not None else "")
                if args.hard_time_limit else "")
             + f"; heuristics run: {', '.join(m for m in methods if m not in EXACT)}. The runs "
             "were made on a 2-core x86_64 machine, two at a time, so a proof time (`proof_s` in "
             "`best.csv`) depends on the machine and its load.", "",
             f"Rebuilt by `{cmd}` (the instances come from recorded seeds: "
             "`bench_instance` and `bench` in that script; `index.csv` lists each instance's "
             "generator, seed and axes).", ""]
    for axis in ("size", "n_uavs", "fires_per_uav", "team", "layout", "ignition", "spread"):
        vals = sorted({a.get(axis) for a in axes.values()}, key=lambda v: (str(type(v)), v))
        lines += [f"## By {axis}", "", f"| {axis} | instances | easy | hard | open |",
                  "|---|---|---|---|---|"]
        for v in vals:
            hs = [h for h, a in axes.items() if a.get(axis) == v]
            c = [sum(status.get(h) == k for h in hs) for k in ("easy", "hard", "open")]
            lines.append(f"| {v} | {len(hs)} | {c[0]} | {c[1]} | {c[2]} |")
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sets", default="tiny,paper,scale")
    ap.add_argument("--db", default="/tmp/creds-library.db", help="results store of the runs")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--exact-time-limit", type=float, default=10.0)
    ap.add_argument("--exact", default=None,
                    help="exact methods for the paper set (comma list, or 'none'); "
                         "default routes,cpsat (those available)")
    ap.add_argument("--hard-time-limit", type=float, default=None,
                    help="then rerun the exact methods with this limit on the instances still "
                         "open (the proofs that make an instance 'hard')")
    ap.add_argument("--hard-max-fires", type=int, default=None,
                    help="the second pass only on open instances of at most this many fires")
    ap.add_argument("--hard-max-gap", type=float, default=None,
                    help="the second pass only on open instances whose count is proven and whose "
                         "figure's relative gap to its bound is at most this (e.g. 0.05)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    for name in args.sets.split(","):
        if name not in SETS:
            print(f"build_library: unknown set {name!r}; choose from {', '.join(SETS)}", file=sys.stderr)
            return 2
        make, heur, exact, desc = SETS[name]
        if name in ("paper", "paper-large", "paper-xl", "scale") and args.exact is not None:
            exact = () if args.exact == "none" else tuple(args.exact.split(","))
        insts = make()
        folder = write_set(name, insts)
        methods = [m for m in heur + exact if registry.available(m)]
        if name == "tiny" and "enumerate" not in methods:
            print("build_library: the tiny set needs the enumerate method", file=sys.stderr)
            return 2
        tasks = build_tasks([(i, name) for i in insts], methods, [0],
                            time_limit=args.exact_time_limit)
        with ResultsStore(args.db) as st:
            s = run_campaign(tasks, st, jobs=args.jobs, resume=True,
                             progress=not args.no_progress and None)
        print(f"{name}: {s.line()}", file=sys.stderr)
        rows = best_index(name, insts, Path(args.db))
        if args.hard_time_limit is not None and exact:
            still = {r["hash"] for r in rows if not r["proven"]
                     and (args.hard_max_fires is None or r["n_fires"] <= args.hard_max_fires)
                     and (args.hard_max_gap is None or _figure_gap(r) <= args.hard_max_gap)}
            hard = [(i, name) for i in insts if i.content_hash in still]
            tasks = build_tasks(hard, [m for m in exact if registry.available(m)], [0],
                                time_limit=args.hard_time_limit)
            with ResultsStore(args.db) as st:
                s = run_campaign(tasks, st, jobs=args.jobs, resume=True,
                                 progress=not args.no_progress and None)
            print(f"{name} (open ones at {args.hard_time_limit:g} s): {s.line()}", file=sys.stderr)
            rows = best_index(name, insts, Path(args.db))
        _csv(folder / "best.csv", rows)
        n_proven = sum(r["proven"] for r in rows)
        if any(i.meta.get("axes") for i in insts):
            (folder / "README.md").write_text(
                axes_readme(name, desc, insts, rows, methods, args), encoding="utf-8")
            print(f"{name}: wrote {len(insts)} instances, {n_proven} proven optima -> {folder}",
                  file=sys.stderr)
            continue
        (folder / "README.md").write_text(
            f"# Instance set `{name}`\n\n{desc}. {len(insts)} instances; "
            f"{n_proven} with a proven optimum.\n\n"
            "Built by `benchmarks/build_library.py` (see its docstring); `index.csv` lists the "
            "files, `best.csv` the best plan found and the best proven bound of each instance "
            f"(methods run: {', '.join(methods)}; exact time limit {args.exact_time_limit:g} s).\n",
            encoding="utf-8")
        print(f"{name}: wrote {len(insts)} instances, {n_proven} proven optima -> {folder}",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
