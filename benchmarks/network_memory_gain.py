"""What the fire-remembering walks gain on ``lib:paper``'s 5x25 networks: bound, arcs kept, build time.

For each named member the cutoff is its shipped optimum (``best.csv``) less
``cpsat``'s tolerance (1e-3), as in cutoff mode, and the count its shipped
count. Two measurements per instance:

1. *First level* (30 x the 0.1 s resolution, as the levelled build starts):
   the Lagrangian bound of the plain network at its LP duals (HiGHS interior
   point), of the remembering walks at the same duals, and of the remembering
   walks after the subgradient ascent (:mod:`exact.network_memory`), each as
   a gap below the optimum, with the seconds each took.
2. *Levelled build* (:func:`exact.time_network.pruned_network` at 0.1 s, no
   guessed cutoffs) with and without ``memory``: seconds, arcs kept, bound.

Run::

    .venv/bin/python benchmarks/network_memory_gain.py
    .venv/bin/python benchmarks/network_memory_gain.py --names paper-homo-5x25-set0-run0 --no-levels

Single process; the load average is printed per instance (the machine is shared).
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import time
from dataclasses import replace

from exact import network_memory, time_network
from exact.problem import prepare
from instances import library

DEFAULT = ["paper-hetero-5x25-set0-run0", "paper-homo-5x25-set0-run0"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--names", nargs="*", default=DEFAULT)
    ap.add_argument("--no-levels", action="store_true", help="first level only")
    ap.add_argument("--limit", type=float, default=150.0, help="seconds per levelled build")
    args = ap.parse_args()
    with open(library.ROOT / "paper" / "best.csv", newline="") as f:
        best = {row["name"]: row for row in csv.DictReader(f)}
    print(f"# network_memory_gain: {platform.machine()} {os.cpu_count()} cores, one process")
    for name in args.names:
        inst = library.load(f"paper/{name}")
        prep = prepare(inst, "area")
        opt, k = float(best[name]["best_area"]), int(best[name]["best_mitigated"])
        cut = opt * (1.0 - 1e-3)
        print(f"{name}: optimum {opt:.1f}, cutoff {cut:.1f}, load {os.getloadavg()[0]:.2f}")

        def gap(L: float) -> str:
            return f"{(opt - L) / opt:.2%} below"  # noqa: B023

        t = time.perf_counter()
        raw = time_network.build_network(prep, 30 * 0.1, cut, k, time_network.BUILD_MAX_ARCS)
        assert raw is not None
        mult = time_network._multipliers(raw, prep, k, None, method="highs-ipm")
        assert mult is not None
        t_lp = time.perf_counter() - t
        plain = time_network.lagrangian_prune(raw, prep, cut, k, multipliers=mult)
        mem = time_network.lagrangian_prune(raw, prep, cut, k, multipliers=mult, memory=True)
        t = time.perf_counter()
        _, _, asc = network_memory.memory_multipliers(mem, prep.m, k, mult, cut, 60.0, first=True)
        t_asc = time.perf_counter() - t
        t = time.perf_counter()
        start = (mult[0] * 0.0, cut / k)
        _, _, cold = network_memory.memory_multipliers(replace(raw, memory=True), prep.m, k,
                                                       start, cut, 60.0, first=True)
        t_cold = time.perf_counter() - t
        print(f"  first level, {raw.n_arcs} arcs: plain LP {gap(plain.lagrangian_bound)} ({t_lp:.1f} s"
              f" with the build); remembering at the LP duals {gap(mem.lagrangian_bound)}; after the"
              f" ascent from them {gap(asc)} (+{t_asc:.1f} s); ascent from lambda = 0 without the LP"
              f" {gap(cold)} ({t_cold:.1f} s)")
        if args.no_levels:
            continue
        for memory in (False, True):
            t = time.perf_counter()
            net = time_network.pruned_network(prep, 0.1, cut, k, 150_000, time_limit=args.limit,
                                              memory=memory)
            dt = time.perf_counter() - t
            what = ("none (too large or too slow)" if net is None else
                    f"{net.n_arcs} arcs kept, bound {gap(net.lagrangian_bound)}")
            print(f"  levelled build, memory={memory}: {dt:.1f} s, {what},"
                  f" load {os.getloadavg()[0]:.2f}", flush=True)


if __name__ == "__main__":
    main()
