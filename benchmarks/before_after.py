"""Before and after in one run: a benchmark script on two source trees, interleaved.

A refactoring must not slow the toolkit down. Timings on a shared 2-core
machine drift by tens of percent between runs minutes apart, so comparing a
figure with one recorded last week says little. This script runs one of the
benchmark scripts on a *base* revision and on the working tree, alternating
the order round by round (base, head; head, base; ...), each call a fresh
process with ``PYTHONPATH`` pointing at its tree and that tree's own copy of
the script. It then prints, per row of the benchmark, the median over the
rounds for each tree and their ratio ``head / base``, and checks that the
results (counts, figures, statuses) are the same on both trees.

Supported scripts and what is compared:

* ``plan_speed.py``: ``median_ms`` and ``cpu_median_ms`` per method and size
  (results: ``mitigated_mean``);
* ``exact_scaling.py``: ``wall_s`` per backend and size (median over the
  instances of a round; results: status, count and figure per instance);
* ``time_limits.py``: ``wall_s`` per method, size and limit (overrun
  ``max``; results: the statuses).

Run::

    .venv/bin/python benchmarks/before_after.py --base 6bd9d75 --rounds 3 -- \\
        plan_speed.py --methods creds,baseline --instances 3 --repeats 10
    .venv/bin/python benchmarks/before_after.py --base main~5 -- \\
        exact_scaling.py --runs 2 --limit 30 --sizes 3x10 5x15 --backends routes cpsat

The base revision is checked out with ``git worktree add`` into a temporary
folder (removed at the end) unless ``--base-tree`` names a checkout. The
rows, the medians and the machine's load are written to ``--out`` (JSON).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
Row = dict[str, Any]
#: script -> (option naming the output file, reader of that file into rows).
_READERS: dict[str, tuple[str, Callable[[Path], list[Row]]]] = {}


def _reader(script: str, option: str) -> Callable[[Callable[[Path], list[Row]]], Callable[[Path], list[Row]]]:
    def deco(fn: Callable[[Path], list[Row]]) -> Callable[[Path], list[Row]]:
        _READERS[script] = (option, fn)
        return fn
    return deco


@_reader("plan_speed.py", "--json")
def _plan_speed(path: Path) -> list[Row]:
    return [{"key": f"{r['method']} {r['m']}x{r['n']}",
             "times": {"median_ms": r["median_ms"], "cpu_median_ms": r["cpu_median_ms"]},
             "result": round(float(r["mitigated_mean"]), 9)}
            for r in json.loads(path.read_text())["rows"]]


@_reader("exact_scaling.py", "--out")
def _exact_scaling(path: Path) -> list[Row]:
    groups: dict[str, list[Row]] = defaultdict(list)
    for line in path.read_text().splitlines():
        if line.strip():
            r = json.loads(line)
            groups[f"{r['backend']} {r['size']} {r.get('team', '')}".strip()].append(r)
    return [{"key": k, "times": {"wall_s": statistics.median(r["wall_s"] for r in rs)},
             "result": [(r["run"], r["status"], r["mitigated"], round(float(r["area"]), 6))
                        for r in sorted(rs, key=lambda r: r["run"])]}
            for k, rs in groups.items()]


@_reader("time_limits.py", "--out")
def _time_limits(path: Path) -> list[Row]:
    groups: dict[str, list[Row]] = defaultdict(list)
    for r in json.loads(path.read_text())["rows"]:
        groups[f"{r['method']} {r['size']} {r['limit']:g}s"].append(r)
    return [{"key": k, "times": {"wall_s": statistics.median(r["wall_s"] for r in rs),
                                 "max_overrun_s": max(r["overrun_s"] for r in rs)},
             "result": sorted(r["status"] for r in rs)}
            for k, rs in groups.items()]


def _run(tree: Path, script: str, args: list[str], out: Path) -> list[Row]:
    option, read = _READERS[script]
    env = dict(os.environ, PYTHONPATH=str(tree))
    cmd = [sys.executable, str(tree / "benchmarks" / script), *args, option, str(out)]
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{script} failed on {tree} (exit {proc.returncode}): "
                         f"{proc.stderr.strip().splitlines()[-1:]}")
    return read(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="HEAD", help="base revision (git)")
    ap.add_argument("--base-tree", default=None, help="an existing checkout of the base instead")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--warmup", type=int, default=2,
                    help="rounds run first and discarded (a fresh checkout compiles its kernels)")
    ap.add_argument("--out", default=None, help="write the comparison to this JSON file")
    ap.add_argument("script", choices=sorted(_READERS))
    ap.add_argument("args", nargs=argparse.REMAINDER, help="the script's own options")
    ns = ap.parse_args(argv)
    if ns.rounds < 1:
        ap.error("--rounds must be at least 1")
    args = [a for a in ns.args if a != "--"]
    tmp = Path(tempfile.mkdtemp(prefix="before-after-"))
    made = None
    if ns.base_tree:
        base = Path(ns.base_tree).resolve()
    else:
        base = made = tmp / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(base), ns.base],
                       check=True)
    trees = {"base": base, "head": ROOT}
    times: dict[str, dict[str, dict[str, list[float]]]] = {t: defaultdict(lambda: defaultdict(list))
                                                           for t in trees}
    results: dict[str, dict[str, Any]] = {t: {} for t in trees}
    loads = []
    try:
        for name in trees:
            for w in range(ns.warmup):
                _run(trees[name], ns.script, args, tmp / f"{name}-warmup-{w}.json")
        for rnd in range(ns.rounds):
            order = ("base", "head") if rnd % 2 == 0 else ("head", "base")
            for name in order:
                loads.append(os.getloadavg()[0])
                rows = _run(trees[name], ns.script, args, tmp / f"{name}-{rnd}.json")
                for r in rows:
                    for metric, v in r["times"].items():
                        times[name][r["key"]][metric].append(float(v))
                    results[name].setdefault(r["key"], r["result"])
                print(f"round {rnd + 1}/{ns.rounds}: {name} done ({len(rows)} rows)", file=sys.stderr)
    finally:
        if made is not None:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(made)],
                           check=False)
    table = []
    same = True
    print(f"{ns.script} {' '.join(args)}: base {ns.base_tree or ns.base}, head the working tree; "
          f"{ns.rounds} rounds, medians; load {min(loads):.2f}-{max(loads):.2f}; "
          f"{platform.machine()} {os.cpu_count()} cores")
    print(f"{'row':34} {'metric':14} {'base':>10} {'head':>10} {'head/base':>9}  results")
    for key in times["base"]:
        eq = results["base"].get(key) == results["head"].get(key)
        same &= eq
        for metric, vals in times["base"][key].items():
            b = statistics.median(vals)
            h = statistics.median(times["head"][key][metric]) if times["head"][key][metric] else float("nan")
            ratio = h / b if b else float("nan")
            table.append({"row": key, "metric": metric, "base": b, "head": h, "ratio": ratio,
                          "same_results": eq})
            print(f"{key:34} {metric:14} {b:10.4g} {h:10.4g} {ratio:9.2f}  {'same' if eq else 'DIFFER'}")
    if ns.out:
        Path(ns.out).write_text(json.dumps({"script": ns.script, "args": args, "base": ns.base,
                                            "rounds": ns.rounds, "load": loads, "rows": table,
                                            "same_results": same}, indent=1) + "\n")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
