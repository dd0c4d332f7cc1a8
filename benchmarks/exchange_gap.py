"""creds-exchange against CREDS and the certified optima of ``lib:paper``: count, area gap, plan time.

For every instance of the shipped set ``lib:paper`` of the chosen size (default
5x25: the 20 instances ``paper-{homo,hetero}-5x25-set0-run{0..9}``), every
method is run through the registry (full observability, complete graph,
``objective="area"``) and compared with the instance's entry in
``instances/library/paper/best.csv`` (:func:`analysis.reference.shipped`):

* ``count = opt``: instances where the method saves as many fires as the
  reference (a proven optimum where ``proven``; else the best known plan);
* ``area gap``: ``(area - optimum) / optimum`` (:func:`instances.objectives.rel_gap`)
  over the instances whose optimum is **proven** and where the method saves
  the optimum's count (mean, median, max); instances without a proven
  optimum are counted in ``unproven`` and left out of the gap;
* ``plan ms``: median over ``--repeats`` runs per instance of the method's own
  ``runtime_s`` (the first run of each method is a warm-up, not timed).

Run::

    .venv/bin/python benchmarks/exchange_gap.py                      # 5x25, creds + creds-exchange
    .venv/bin/python benchmarks/exchange_gap.py --methods creds,greedy,creds-exchange \\
        --option pair_exact=8 --json benchmarks/results/exchange_gap.json

The machine and its load average are printed: the gap columns are
deterministic, the times are not.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _value(text: str) -> Any:
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def main(argv: list[str] | None = None) -> int:
    """Run the comparison and print the table."""
    from analysis import reference, registry
    from analysis.paper import machine
    from instances import library, objectives

    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--size", default="5x25", help="UAVs x fires of the lib:paper instances")
    ap.add_argument("--methods", default="creds,creds-exchange")
    ap.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                    help="option for creds-exchange (repeatable), e.g. pair_exact=8")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per instance and method")
    ap.add_argument("--json", default=None, help="write the per-instance rows here")
    args = ap.parse_args(argv)
    opts = {}
    for kv in args.option:
        if "=" not in kv:
            raise SystemExit(f"--option needs KEY=VALUE, got {kv!r}")
        k, v = kv.split("=", 1)
        opts[k] = _value(v)
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    root = library.ROOT / "paper"
    names = sorted(p.stem for p in root.glob(f"paper-*-{args.size}-*.json"))
    if not names:
        raise SystemExit(f"no lib:paper instance of size {args.size}")
    refs = reference.shipped()
    load = os.getloadavg()
    print(f"machine: {machine()}")
    print(f"load average at start: {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}")
    print(f"instances: lib:paper {args.size}, {len(names)}; repeats {args.repeats}; "
          f"creds-exchange options {opts or 'default'}")
    rows: list[dict[str, Any]] = []
    for name in names:
        inst = library.load(f"paper/{name}")
        ref = refs.get(name, inst.content_hash, "area")
        for meth in methods:
            solve = registry.get(meth)
            kw = opts if meth == "creds-exchange" else {}
            res = solve(inst, **kw)  # warm-up (and the plan: the method is deterministic)
            times = [solve(inst, **kw).runtime_s for _ in range(max(1, args.repeats))]
            row = {"instance": name, "method": meth, "mitigated": int(res.figures["mitigated"]),
                   "area": float(res.figures["area"]), "plan_ms": 1e3 * statistics.median(times),
                   "ref_mitigated": ref.best_mitigated if ref else None,
                   "ref_area": ref.best_value if ref else None,
                   "proven": bool(ref.proven) if ref else False}
            if meth == "creds-exchange":
                ex = res.info.get("exchange", {})
                row.update(rounds=ex.get("rounds"), messages=ex.get("messages"),
                           bytes=ex.get("bytes"), fallback=ex.get("fallback"))
            rows.append(row)
    print()
    print("| method | instances | count = opt | worse count | area gap % mean | median | max "
          "| gap n | unproven | plan ms (median) | x CREDS |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    creds_ms = statistics.median([r["plan_ms"] for r in rows if r["method"] == "creds"] or [0.0])
    for meth in methods:
        rs = [r for r in rows if r["method"] == meth]
        same = [r for r in rs if r["ref_mitigated"] is not None
                and r["mitigated"] >= r["ref_mitigated"]]
        worse = [r for r in rs if r["ref_mitigated"] is not None
                 and r["mitigated"] < r["ref_mitigated"]]
        gaps = [100.0 * objectives.rel_gap(r["area"], r["ref_area"]) for r in same
                if r["proven"] and r["mitigated"] == r["ref_mitigated"]]
        unproven = sum(1 for r in rs if not r["proven"])
        ms = statistics.median([r["plan_ms"] for r in rs])
        ratio = f"{ms / creds_ms:.1f}" if creds_ms > 0 else "-"
        g = (f"{statistics.mean(gaps):.2f} | {statistics.median(gaps):.2f} | {max(gaps):.2f}"
             if gaps else "- | - | -")
        print(f"| {meth} | {len(rs)} | {len(same)} ({100.0 * len(same) / len(rs):.0f} %) | "
              f"{len(worse)} | {g} | {len(gaps)} | {unproven} | {ms:.2f} | {ratio} |")
    ex = [r for r in rows if r["method"] == "creds-exchange"]
    if ex:
        print(f"\ncreds-exchange: rounds mean {statistics.mean(r['rounds'] for r in ex):.1f}, "
              f"messages mean {statistics.mean(r['messages'] for r in ex):.0f}, "
              f"bytes mean {statistics.mean(r['bytes'] for r in ex):.0f}, "
              f"fallbacks {sum(bool(r['fallback']) for r in ex)}")
    end = os.getloadavg()
    print(f"load average at end: {end[0]:.2f} / {end[1]:.2f} / {end[2]:.2f}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"rows": rows, "options": opts,
                                               "load_start": load, "load_end": end}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
