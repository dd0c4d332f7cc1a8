"""Which definition of the fire expansion ratio (FER) reproduces the paper's values?

The seed defines FER as "the ratio of the change in the area of fire after
the start of the mission to the initial area of fire at the start of the
mission" and reports a mean per cell. That sentence admits several readings;
this script computes each one on the FO missions of the paper's cells (the
FO mission flies the static plan, so its schedule is the evaluator's) whose
published FER excludes failed missions, and prints them beside the paper's:

``pooled_area`` (the toolkit's, docs/design.md)
    sum over the mitigated fires of (area at start - initial area), over the
    sum of their initial areas.
``per_fire_area``
    the mean over the mitigated fires of (area at start - a0) / a0.
``pooled_radius``, ``per_fire_radius``
    the same with radii (equivalently perimeters) instead of areas.

Usage: ``python benchmarks/fer_definitions.py --runs 30 --sets 0 11 12 13 [--rate 0.075]``
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

DEFS = ("pooled_area", "per_fire_area", "pooled_radius", "per_fire_radius")


def fers(inst, plan) -> dict[str, float]:  # type: ignore[no-untyped-def]
    from instances import evaluate

    ev = evaluate(inst, plan)
    a_s = np.asarray(ev.fire_area_start, dtype=float)
    mit = np.isfinite(a_s)
    a0 = np.asarray(inst.initial_area, dtype=float)[mit]
    a_s = a_s[mit]
    r0, r_s = np.sqrt(a0 / math.pi), np.sqrt(a_s / math.pi)
    return {"pooled_area": float((a_s - a0).sum() / a0.sum()),
            "per_fire_area": float(np.mean((a_s - a0) / a0)),
            "pooled_radius": float((r_s - r0).sum() / r0.sum()),
            "per_fire_radius": float(np.mean((r_s - r0) / r0)),
            "success": bool(ev.success)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--sets", type=int, nargs="+", default=[0, 11, 12, 13])
    ap.add_argument("--rate", type=float, default=None)
    a = ap.parse_args(argv)
    from analysis import registry
    from analysis.paper import method_options, published
    from instances import generators

    rate = generators.PAPER_SPREAD_RATE if a.rate is None else a.rate
    cells = [c for c in published()["mission_indices"]
             if c["observability"] == "FO" and not c["fer"]["includes_failures"]]
    print(f"# FO, spread rate {rate} m/s, sets {a.sets}, {a.runs} runs each; mean over the "
          "successful missions")
    print("| team | fires | method | paper FER | " + " | ".join(DEFS) + " |")
    print("|---|---|---|---|" + "---|" * len(DEFS))
    for c in cells:
        vals: dict[str, list[float]] = {d: [] for d in DEFS}
        for s in a.sets:
            for k in range(a.runs):
                inst = generators.paper(int(c["n_fires"]), c["team"], run=k, set_seed=s,
                                        spread_rate=rate)
                res = registry.get(c["method"])(inst, **method_options(c["method"], inst.n_uavs))
                f = fers(inst, res.plan)
                if f["success"]:
                    for d in DEFS:
                        vals[d].append(f[d])
        print(f"| {c['team']} | {c['n_fires']} | {c['method']} | {c['fer']['mean']:.2f} | "
              + " | ".join(f"{np.mean(vals[d]):.2f}" for d in DEFS) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
