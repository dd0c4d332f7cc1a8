"""Write docs/benchmark.md: every method's results on ``lib:bench`` from its results store.

Usage (from the repository root)::

    .venv/bin/python benchmarks/bench_doc.py --db benchmarks/results/bench.db.gz

The store holds the runs of ``benchmarks/build_library.py --sets bench`` (the six
heuristics and ``routes``) and of the ``cpsat`` and ``milp`` campaign on the
smallest members (docs/benchmark.md gives both commands). The script writes the
``creds report`` of the store (ranking views: performance profiles, primal
integral, success by axis, paired tests) into ``docs/reports/bench`` and the
tables of docs/benchmark.md: per method and axis the success rate (every fire
mitigated, Wilson 95 % interval), the share of runs mitigating as many fires as
the proven optimum, the mean area gap where they do, the runtime; the
``creds-exchange`` targets of the issue; the large members against their bounds.
"""

from __future__ import annotations

import argparse
import csv
import gzip
import math
import shutil
import sqlite3
import sys
import tempfile
from pathlib import Path
from typing import Any

import pandas as pd

from analysis.axes import by_axis, instance_axes
from analysis.report import load, write_report
from analysis.stats import wilson
from analysis.store import ResultsStore
from instances.library import ROOT as LIBRARY

REPO = Path(__file__).resolve().parents[1]
#: The methods in the order of the tables: the heuristics, then the exact methods.
ORDER = ("edf", "greedy", "creds", "baseline", "cbba", "creds-exchange", "routes", "cpsat", "milp")
AXES = ("fires_per_uav", "n_uavs", "team", "layout", "ignition", "spread")


PREAMBLE = """# Every method on `lib:bench`

`lib:bench` (`instances/library/bench/`, its README gives the counts per status and axis) is
the toolkit's benchmark set: 5x10 to 20x100 (UAVs x fires) at the paper's density, crossed
with three teams (homogeneous, heterogeneous as in the paper, mixed: speeds and quench rates
drawn independently), eight loads per UAV (2 to 8 and 10 fires), two layouts (uniform, clustered),
two ignition kinds (all at 0, 30 % popping up within 300 s) and three spread rates (0.05,
0.075, 0.10 m/s), plus six 20x100, six 50x250 and six 50x500 instances. Each member is
`easy` (proven optimal in at most 60 s), `hard` (proven, longer) or `open`.

This page is written by `benchmarks/bench_doc.py` from one results store,
`benchmarks/results/bench.db.gz` (gzip of the SQLite store). One command, `sh benchmarks/bench_all.sh`, runs these three steps in order (each resumes what the store holds); the first two filled the store (2-core x86_64 VM, two runs at a
time, one run per instance and method, default options):

```sh
.venv/bin/python benchmarks/build_library.py --sets bench --exact-time-limit 60 \\
    --hard-time-limit 120 --hard-max-fires 50 --hard-max-gap 0.05 --jobs 2 \\
    --db benchmarks/results/bench.db
.venv/bin/creds benchmark instances/library/bench/bench-5x10-*.json \\
    instances/library/bench/bench-5x15-*.json instances/library/bench/bench-3x15-*.json \\
    --methods cpsat,milp --time-limit 20 --jobs 1 --db benchmarks/results/bench.db --resume
.venv/bin/python benchmarks/bench_doc.py --db benchmarks/results/bench.db \\
    --ship benchmarks/results/bench.db.gz
```

The first runs the six heuristics (`edf`, `greedy`, `creds`, `baseline`, `cbba`,
`creds-exchange`) and `routes` (60 s) on every member, then `routes` again (120 s) on the
open members of at most 50 fires whose count was proven and whose area was within 5 % of
its bound; the second runs `cpsat` and `milp` (20 s) on the 108 members of 5x10, 5x15 and
3x15; `enumerate` (at most 8 fires) applies to no member. The third writes this page, the
`creds report` of the store and the shipped copy of the store (`bench_doc.py --db
benchmarks/results/bench.db.gz` rewrites the page from it). The gaps are to the proven
optima of the store and of the shipped `best.csv` files.
"""


def _pct(x: float, d: int = 1) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.{d}f}"


def _md(df: pd.DataFrame) -> str:
    cols = list(df.columns)
    out = ["| " + " | ".join(str(c) for c in cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        out.append("| " + " | ".join(str(r[c]) for c in cols) + " |")
    return "\n".join(out)


def _methods(df: pd.DataFrame) -> list[str]:
    have = set(df["method"])
    return [m for m in ORDER if m in have] + sorted(have - set(ORDER))


def overall(df: pd.DataFrame) -> pd.DataFrame:
    """One row per method over every instance it ran."""
    rows = []
    for m in _methods(df):
        g = df[df["method"] == m]
        ok = (g["success"].fillna(False).astype(bool) & (g["status"] != "error"))
        lo, hi = wilson(int(ok.sum()), len(g))
        opt = g[g["gap_opt_missed"].notna()]
        tied = opt[opt["gap_opt_missed"] <= 0]
        rel = tied["gap_opt_rel"].astype(float)
        rel = rel[rel.map(math.isfinite)]
        rows.append({"method": m, "runs": len(g), "failed": int((g["status"] == "error").sum()),
                     "optimal": int((g["status"] == "optimal").sum()),
                     "success % [95 % CI]": f"{100 * ok.mean():.1f} [{lo:.1f}, {hi:.1f}]",
                     "runs with a proven optimum": len(opt),
                     "at the optimum's count %": _pct(100 * len(tied) / len(opt) if len(opt) else math.nan),
                     "mean area gap %": _pct(100 * float(rel.mean()) if len(rel) else math.nan, 2),
                     "max area gap %": _pct(100 * float(rel.max()) if len(rel) else math.nan, 2),
                     "median s": f"{float(g['runtime_s'].median()):.3g}",
                     "max s": f"{float(g['runtime_s'].max()):.3g}"})
    return pd.DataFrame(rows)


def axis_tables(df: pd.DataFrame, axes: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Per axis: rows = axis values, columns = methods, cells ``count % / gap %``."""
    long = by_axis(df, axes, by="method")
    out = {}
    for axis in AXES:
        g = long[long["axis"] == axis]
        if g.empty:
            continue
        values = list(dict.fromkeys(g["value"]))
        rows = []
        for v in values:
            row: dict[str, Any] = {axis: v, "runs": int(g[g["value"] == v]["runs"].max())}
            for m in _methods(df):
                c = g[(g["value"] == v) & (g["method"] == m)]
                row[m] = "-" if c.empty else (f"{_pct(float(c['opt_count_pct'].iloc[0]), 0)} / "
                                               f"{_pct(float(c['opt_gap_mean_pct'].iloc[0]), 2)}")
            rows.append(row)
        out[axis] = pd.DataFrame(rows)
    return out


def exchange_targets(df: pd.DataFrame, axes: pd.DataFrame) -> tuple[list[str], pd.DataFrame]:
    """The issue's ``creds-exchange`` figures: overall lines and a per-axis table."""
    g = df[(df["method"] == "creds-exchange") & df["gap_opt_missed"].notna()]
    every = g[g["opt_mitigated"] == g["n_fires"]]
    rel = every.loc[every["gap_opt_missed"] <= 0, "gap_opt_rel"].astype(float)
    missing = int((every["gap_opt_missed"] > 0).sum())
    tied = int((g["gap_opt_missed"] <= 0).sum())
    lines = [
        f"* Over the {len(every)} proven instances whose optimum mitigates every fire: mean area "
        f"gap {_pct(100 * float(rel.mean()) if len(rel) else math.nan, 2)} % over the {len(rel)} "
        f"where `creds-exchange` also mitigates every fire ({missing} where it misses one or more; "
        "target: at most 1 %).",
        f"* It mitigates as many fires as the optimum on {tied} of the {len(g)} proven instances "
        f"({_pct(100 * tied / len(g) if len(g) else math.nan)} %; target: at least 95 %).",
    ]
    recs = []
    for axis in AXES:
        if axis not in axes.columns:
            continue
        for v, h in g.groupby(g["instance_hash"].map(axes[axis]).astype(str), sort=True):
            e = h[h["opt_mitigated"] == h["n_fires"]]
            r = e.loc[e["gap_opt_missed"] <= 0, "gap_opt_rel"].astype(float)
            recs.append({"axis": axis, "value": v, "proven": len(h),
                         "at the optimum's count %": _pct(100 * float((h["gap_opt_missed"] <= 0).mean())),
                         "optimum saves all": len(e),
                         "mean area gap % there": _pct(100 * float(r.mean()) if len(r) else math.nan, 2)})
    return lines, pd.DataFrame(recs)


def large(df: pd.DataFrame) -> pd.DataFrame:
    """The members of 100 fires and more: each method's count against the best and the bound."""
    big = df[df["n_fires"] >= 100]
    rows = []
    for (size, m), g in big.groupby([big["n_uavs"].astype(str) + "x" + big["n_fires"].astype(str),
                                      "method"], sort=True):
        best = g["best_mitigated"].astype(float)
        bound = g["bound_ref_mitigated"].astype(float)
        rows.append({"size": size, "method": m, "instances": len(g),
                     "mean fires mitigated": f"{float(g['mitigated'].mean()):.1f}",
                     "mean fires below the best known": f"{float((best - g['mitigated']).mean()):.1f}",
                     "mean count gap to the bound %": _pct(100 * float(((bound - g["mitigated"]) / bound).mean()), 1),
                     "median s": f"{float(g['runtime_s'].median()):.3g}"})
    out = pd.DataFrame(rows)
    if len(out):
        out["_o"] = out["method"].map({m: k for k, m in enumerate(ORDER)}).fillna(99)
        out = out.sort_values(["size", "_o"]).drop(columns="_o")
    return out


def set_status() -> tuple[dict[str, int], int]:
    path = LIBRARY / "bench" / "best.csv"
    if not path.exists():
        return {"easy": 0, "hard": 0, "open": 0}, 0
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    c = {k: sum(r["status"] == k for r in rows) for k in ("easy", "hard", "open")}
    return c, len(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--db", required=True)
    ap.add_argument("--out", default=str(REPO / "docs" / "benchmark.md"))
    ap.add_argument("--report-dir", default=str(REPO / "docs" / "reports" / "bench"))
    ap.add_argument("--ship", default=None,
                    help="also write the store of the set's members, gzipped, here")
    args = ap.parse_args(argv)
    db = Path(args.db)
    if not db.exists():
        print(f"bench_doc: {db}: no such results store", file=sys.stderr)
        return 2
    tmp = Path(tempfile.mkdtemp()) / "bench.db"
    if db.suffix == ".gz":  # the shipped store is compressed: read a decompressed copy
        with gzip.open(db, "rb") as src, open(tmp, "wb") as dst:
            shutil.copyfileobj(src, dst)
    else:
        with sqlite3.connect(db) as src, sqlite3.connect(tmp) as dst:
            src.backup(dst)
    with open(LIBRARY / "bench" / "index.csv", newline="", encoding="utf-8") as fh:
        members = sorted({r["hash"] for r in csv.DictReader(fh)})
    with sqlite3.connect(tmp) as con:  # the set's members only (a member replaced since: left out)
        con.execute("CREATE TEMP TABLE members (hash TEXT PRIMARY KEY)")
        con.executemany("INSERT INTO members VALUES (?)", [(h,) for h in members])
        gone = con.execute("DELETE FROM runs WHERE instance_hash NOT IN (SELECT hash FROM members)").rowcount
        con.execute("DELETE FROM instances WHERE hash NOT IN (SELECT hash FROM members)")
    con = sqlite3.connect(tmp)
    con.execute("VACUUM")
    con.close()
    if gone:
        print(f"bench_doc: left out {gone} runs of instances no longer in lib:bench", file=sys.stderr)
    db = tmp
    if args.ship:
        with open(tmp, "rb") as src, gzip.open(args.ship, "wb", compresslevel=9) as dst:
            shutil.copyfileobj(src, dst)
    df = load(db)
    df = df[df["kind"] == "solve"]
    with ResultsStore(db, readonly=True) as st:
        docs = {h: st.instance_doc(h) for h in df["instance_hash"].unique()}
    axes = instance_axes(df, docs)
    files = write_report(db, args.report_dir)
    big = [n for n in ("runs.csv", "profile_runs.csv") if (Path(args.report_dir) / n).exists()]
    for n in big:  # megabytes of per-run rows: the shipped store holds them
        (Path(args.report_dir) / n).unlink()
    if big:
        with open(Path(args.report_dir) / "report.md", "a", encoding="utf-8") as fh:
            fh.write(f"\n{' and '.join(big)} are left out of this copy (the per-run rows, "
                     "megabytes): `creds report` on the shipped store "
                     "`benchmarks/results/bench.db.gz` (gunzipped) writes them.\n")
    files = {k: v for k, v in files.items() if v.exists()}
    rep = Path(args.report_dir)
    rel = Path("reports") / rep.name
    status, n = set_status()
    hosts = sorted(set(df["host"].dropna()))
    versions = sorted(set(df["toolkit_version"].dropna()))
    text = [PREAMBLE.rstrip(), "",
            f"The store: {len(df)} static solves of {df['instance_hash'].nunique()} instances by "
            f"{df['method'].nunique()} methods, one run each (seed 0), on {len(hosts)} host(s), "
            f"toolkit version(s) {', '.join(versions)}. `lib:bench` today: {n} instances, "
            f"{status['easy']} easy, {status['hard']} hard, {status['open']} open.", "",
            "## Every method, over the whole set", "",
            "Success: every fire mitigated (Wilson 95 % interval). *At the optimum's count*: the "
            "share of the runs on instances with a proven optimum that mitigate as many fires as "
            "it; *area gap*: (area - optimum) / optimum over those runs. Runtimes are wall seconds "
            "per run, two runs at a time on the machine. `routes` counts the runs of both passes (the "
            "second pass's too), so its gaps are those of first-pass runs stopped at 60 s on "
            "members a longer run proved; `cpsat` and `milp` ran on 5x10, 5x15 and 3x15 only.", "",
            _md(overall(df)), ""]
    text += ["## By axis", "",
             "Each cell: the share (%) of the runs at the optimum's count / the mean area gap (%) "
             "where they are, over the instances with a proven optimum. Where a heuristic breaks "
             "down shows in the first table (load per UAV).", ""]
    for axis, t in axis_tables(df, axes).items():
        text += [f"### {axis}", "", _md(t), ""]
    lines, per_axis = exchange_targets(df, axes)
    text += ["## `creds-exchange` against the proven optima", "", *lines, "", _md(per_axis), ""]
    big = large(df)
    if len(big):
        text += ["## The large members against their bounds", "",
                 "20x100, 50x250 and 50x500 (six of each: three teams, two layouts): fires "
                 "mitigated against the best known plan and the proven count bound (`routes`' "
                 "bound at its time limit; a trivial bound is the number of fires).", "",
                 _md(big), ""]
    names = sorted(p.name for p in files.values() if p.suffix == ".png")
    text += ["## Ranking views", "",
             f"`creds report` of the store, in [{rel}]({rel}/report.md) (CSV beside each figure):",
             "", *[f"* [{n}]({rel}/{n})" for n in names], ""]
    for png in ("profile_time.png", "profile_value.png", "primal_integral.png", "by_axis.png"):
        if (rep / png).exists():
            text += [f"![{png}]({rel}/{png})", ""]
    Path(args.out).write_text("\n".join(text), encoding="utf-8")
    print(f"bench_doc: wrote {args.out} and {rep}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
