"""Trace every HiGHS call of the ``routes`` backend: columns, kept columns, limit, time taken.

    .venv/bin/python benchmarks/exploration/routes_highs_trace.py          # lib:paper homo 5x25 run 7, 30 s
    .venv/bin/python benchmarks/exploration/routes_highs_trace.py 1        # paper generator 4x16 run 1, 60 s
"""
import sys
import time

import exact.routes as R
from instances import generators, read_instance
from instances.library import ROOT

orig = R._highs_packing


def wrapped(A, lo, hi, cost, integer, tl, seed, keep=None, start=None):
    t = time.perf_counter()
    out = orig(A, lo, hi, cost, integer, tl, seed, keep=keep, start=start)
    print(f"  highs integer={integer} cols={A.shape[1]} kept={None if keep is None else int(keep.sum())} "
          f"limit={tl:.1f} took={time.perf_counter()-t:.1f} optimal={out['optimal']} "
          f"value={out['value']:.1f} bound={out['bound']:.1f}", flush=True)
    return out


R._highs_packing = wrapped
if len(sys.argv) > 1:
    inst, limit = generators.paper(16, n_uavs=4, run=int(sys.argv[1])), 60
else:
    inst, limit = read_instance(ROOT / "paper" / "paper-homo-5x25-set0-run7.json"), 30
t = time.perf_counter()
res = R.solve(inst, time_limit=limit)
print(res.info)
print(time.perf_counter() - t, res.status, res.figures["mitigated"], res.figures["area"], res.bound)
