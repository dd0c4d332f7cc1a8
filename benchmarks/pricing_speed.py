"""Compiled against vectorised ng-route pricing at the duals of a real count phase.

Runs ``routes`` (count phase only) on an instance for a few seconds, keeps the
pricing problems it met (the UAV, the per-fire prices, the completion table),
and times both pricings on the ``--problems`` largest ones (by the compiled
pricing's time): median of ``--repeats`` runs each, in this one process. Each
pair must give the same minimum (checked); the labels the compiled pricing
stored are printed with and without the completion bound's best-first order.

    .venv/bin/python benchmarks/pricing_speed.py lib:scale/scale-5x50-s0
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from exact import ng_pricing, routes  # noqa: E402
from exact.bp_pricing import CompletionBound  # noqa: E402
from exact.labelling import _price  # noqa: E402
from exact.problem import Budget, prepare  # noqa: E402
from instances import library  # noqa: E402


def _problems(inst: Any, seconds: float) -> list[tuple[float, tuple[Any, ...]]]:
    """The count phase's pricing problems: ``(compiled seconds, arguments)``."""
    seen: list[tuple[float, tuple[Any, ...]]] = []
    orig = ng_pricing.price

    def spy(prep, i, prices, ng, budget, cap, mode, H, delta, G, per_layer, max_routes,
            stats=None):  # type: ignore[no-untyped-def]
        t = time.perf_counter()
        out = orig(prep, i, prices, ng, budget, cap, mode, H, delta, G, per_layer, max_routes,
                   stats)
        if mode == 0 and H is not None:
            seen.append((time.perf_counter() - t, (i, prices.copy(), ng.copy())))
        return out

    ng_pricing.price = spy  # type: ignore[assignment]
    try:
        routes.solve(inst, time_limit=seconds, count_only=True)
    finally:
        ng_pricing.price = orig  # type: ignore[assignment]
    return sorted(seen, key=lambda s: -s[0])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("instance", nargs="?", default="lib:scale/scale-5x50-s0")
    ap.add_argument("--seconds", type=float, default=20.0, help="count phase run to collect")
    ap.add_argument("--problems", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    name = args.instance.removeprefix("lib:")
    inst = library.load(name)
    prep = prepare(inst, "area")
    probs = _problems(inst, args.seconds)[: args.problems]
    print(f"# pricing_speed: {args.instance}, {len(probs)} count-phase pricings, "
          f"{args.repeats} repeats; machine {platform.machine()} {os.cpu_count()} cores, "
          f"load {os.getloadavg()[0]:.2f}")
    print("uav  vectorised_s  compiled_s  ratio  labels_best_first  labels_time_order")
    cache: dict[bytes, CompletionBound] = {}
    for _, (i, prices, ng) in probs:
        cb = CompletionBound.shared(prep, prep.allowed, cache, i)
        H = cb.table(-prices, True)
        tv, tc = [], []
        for _ in range(args.repeats):
            t = time.perf_counter()
            a = _price(prep, i, prices, ng, Budget(None), 5_000_000, True,
                       functools.partial(cb.lookup, H), with_rc=True)
            tv.append(time.perf_counter() - t)
            st: dict[str, int] = {}
            t = time.perf_counter()
            b = ng_pricing.price(prep, i, prices, ng, Budget(None), 5_000_000, 0, H, cb.delta,
                                 cb.G, 8, 20, st)
            tc.append(time.perf_counter() - t)
            assert a is not None and b is not None and np.isclose(a[0], b[0], atol=1e-9), (a, b)
        flat: dict[str, int] = {}
        ng_pricing.BEST_FIRST = False
        try:
            ng_pricing.price(prep, i, prices, ng, Budget(None), 5_000_000, 0, H, cb.delta, cb.G,
                             8, 20, flat)
        finally:
            ng_pricing.BEST_FIRST = True
        mv, mc = statistics.median(tv), statistics.median(tc)
        print(f"U{i + 1:<3} {mv:12.3f}  {mc:10.4f}  {mv / mc:5.0f}  {st['labels']:17d}  "
              f"{flat['labels']:17d}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
