"""Integrity checks of a results store: re-score stored plans, rerun stored runs.

* :func:`rescore` re-evaluates the routes of every stored static solve with
  the shared evaluator (:func:`instances.evaluate`) on the stored instance and
  compares the figures with the stored ones: a mismatch means a row was
  altered or written by a different evaluator.
* :func:`rerun` reruns a sample of stored runs from their stored instance and
  parameters and compares the outcome (reproducibility across machines and
  code versions; a heuristic or mission is deterministic per seed).
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, field
from typing import Any

from instances import Instance, Plan, evaluate, objectives
from instances.evaluate import FIGURES

from .campaign import make_task, run_task
from .store import ResultsStore

RTOL = 1e-9


def _same(a: Any, b: Any, rtol: float = RTOL) -> bool:
    if a is None or b is None:
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        fa, fb = float(a), float(b)
        if math.isnan(fa) or math.isnan(fb):
            return math.isnan(fa) and math.isnan(fb)
        return math.isclose(fa, fb, rel_tol=rtol, abs_tol=1e-9)
    return bool(a == b)


@dataclass
class Check:
    """Outcome of a check: how many rows were checked, skipped, and the mismatches."""

    checked: int = 0
    skipped: int = 0
    mismatches: list[str] = field(default_factory=list)

    def line(self, what: str) -> str:
        """One line for a report."""
        return (f"{what}: {self.checked} checked, {len(self.mismatches)} mismatches"
                + (f", {self.skipped} skipped (no stored instance or plan)" if self.skipped else ""))


def rescore(store: ResultsStore) -> Check:
    """Re-score every stored static plan with the evaluator and compare the figures."""
    out = Check()
    cache: dict[str, Instance | None] = {}
    for r in store.rows():
        if r["kind"] != "solve" or r["status"] == "error" or r["routes"] is None:
            continue
        h = r["instance_hash"]
        if h not in cache:
            doc = store.instance_doc(h)
            cache[h] = None if doc is None else Instance.from_dict(doc)
        inst = cache[h]
        if inst is None:
            out.skipped += 1
            continue
        fig = evaluate(inst, Plan.from_ids(inst, r["routes"])).figures()
        out.checked += 1
        bad = [f for f in FIGURES if not _same(fig[f], r[f])]
        if bad:
            out.mismatches.append(f"{r['method']} on {r['instance_name']} (seed {r['seed']}): "
                                  + ", ".join(f"{f} stored {r[f]} vs {fig[f]}" for f in bad))
    return out


def rerun(store: ResultsStore, n: int, *, seed: int = 0, rtol: float = 1e-6,
          methods: set[str] | None = None) -> Check:
    """Rerun ``n`` random stored runs (not failed ones) and compare their figures.

    Exact methods stopped by a time limit need not reproduce; they are skipped.
    """
    out = Check()
    rows = [r for r in store.rows() if r["status"] not in ("error", "time_limit")
            and (methods is None or r["method"] in methods)]
    for r in random.Random(seed).sample(rows, min(n, len(rows))):
        doc = store.instance_doc(r["instance_hash"])
        if doc is None:
            out.skipped += 1
            continue
        p = r["params"]
        task = make_task(Instance.from_dict(doc), r["method"], kind=r["kind"], seed=r["seed"],
                         group=r["instance_group"], objective=p.get("objective", objectives.CANONICAL),
                         time_limit=p.get("time_limit"), observability=p.get("observability", "full"),
                         options=p.get("options"), mission=p.get("mission"))
        if task.key != r["run_key"]:
            out.mismatches.append(f"{r['method']} on {r['instance_name']}: rebuilt key differs")
            continue
        new = run_task(task)
        out.checked += 1
        bad = [f for f in (*FIGURES, "status", "iterations", "converged") if not _same(new.get(f), r[f], rtol)]
        if bad:
            out.mismatches.append(f"{r['method']} on {r['instance_name']} (seed {r['seed']}): "
                                  + ", ".join(f"{f} stored {r[f]} vs {new.get(f)}" for f in bad))
    return out
