"""LP bound of a time-indexed relaxation, to judge whether it is worth a CP-SAT model."""
import math
import sys
import time

import numpy as np
import scipy.sparse as sp
from scipy.optimize import Bounds, LinearConstraint, milp

from analysis import registry
from exact.problem import prepare
from instances import generators

run=int(sys.argv[1]); m,n=int(sys.argv[2]),int(sys.argv[3]); D=float(sys.argv[4]); integral = len(sys.argv)>5
inst = generators.paper(n, n_uavs=m, run=run)
ref = registry.get("routes")(inst)
prep = prepare(inst, "area")
cut = ref.figures["area"]
# horizon per fire from the cutoff: area_j(t) <= cut - sum_{others} min area
amin = np.array([float(prep.area(k, prep.earliest[:, k][prep.allowed[:, k]].min())) for k in range(prep.nf)])
cols = []  # (i, k, t, cost)
for i in range(m):
    for k in range(prep.nf):
        if not prep.allowed[i, k]: continue
        tmin_in = min([prep.travel0[i, k]] + [prep.travel[i, a, k] for a in range(prep.nf) if a != k])
        lo = int(math.floor(prep.earliest[i, k] / D)); hi = int(math.ceil(prep.deadline[i, k] / D)) - 1
        slack = cut - (amin.sum() - amin[k])
        for t in range(lo, hi + 1):
            ts = max(t * D, prep.earliest[i, k])
            a = float(prep.area(k, ts))
            if a > slack + 1e-9: break
            q = float(prep.quench(i, k, ts))
            u0 = math.ceil(((t + 1) * D - tmin_in) / D); u1 = math.floor((t * D + q) / D) - 1
            cols.append((i, k, t, a, u0, u1))
print("columns", len(cols))
T = max(c[5] for c in cols) + 2
rows, cidx, vals = [], [], []
# fire rows 0..nf-1 (== 1), occupancy rows nf + i*T + u (<= 1)
for c, (i, k, t, a, u0, u1) in enumerate(cols):
    rows.append(k); cidx.append(c); vals.append(1)
    for u in range(max(u0, 0), u1 + 1):
        rows.append(prep.nf + i * T + u); cidx.append(c); vals.append(1)
Amat = sp.csr_matrix((vals, (rows, cidx)), shape=(prep.nf + m * T, len(cols)))
lb = np.r_[np.ones(prep.nf), np.zeros(m * T)]; ub = np.r_[np.ones(prep.nf), np.ones(m * T)]
cost = np.array([c[3] for c in cols])
t0 = time.perf_counter()
res = milp(cost, constraints=LinearConstraint(Amat, lb, ub), bounds=Bounds(0, 1),
           integrality=np.ones(len(cols)) if integral else None, options={"time_limit": 60})
print(f"D={D} {'MIP' if integral else 'LP'} bound {res.fun:.1f} opt {cut:.1f} gap {(cut-res.fun)/cut:.2%} in {time.perf_counter()-t0:.1f}s nnz {Amat.nnz}")
