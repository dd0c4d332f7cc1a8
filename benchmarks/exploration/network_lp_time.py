import sys
import time

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from analysis.registry import get
from exact.incumbent import local_routes, plan_key
from exact.problem import prepare
from exact.time_network import build_network
from instances import generators

m, n = (int(x) for x in sys.argv[1].split("x")); r = int(sys.argv[2])
inst = generators.paper(n, n_uavs=m, run=r)
prep = prepare(inst, "area")
# the incumbent: creds-exchange's plan (exact/ has no heuristic of its own)
g = local_routes(prep, get("creds-exchange")(inst, objective="area").plan); key = plan_key(prep, g); k_goal = -key[0]
net = build_network(prep, 0.1, key[1], k_goal, 10**7)
E, N, nf = net.n_arcs, int(net.node_uav.size), prep.nf
idx = np.arange(E); fire = net.arc_fire(); real = net.arc_tail >= 0
A = sp.vstack([sp.csr_matrix((np.ones(E), (fire, idx)), shape=(nf, E)), sp.csr_matrix(-np.ones((1, E))),
    sp.csr_matrix((-np.ones(E), (net.arc_head, idx)), shape=(N, E)) + sp.csr_matrix((np.ones(int(real.sum())), (net.arc_tail[real], idx[real])), shape=(N, E)),
    sp.csr_matrix((np.ones(int((~real).sum())), (net.arc_uav[~real], idx[~real])), shape=(m, E))]).tocsr()
b = np.r_[np.ones(nf), -float(k_goal), np.zeros(N), np.ones(m)]
for meth, opts in [("highs-ds", {}), ("highs-ipm", {}), ("highs-ds", {"presolve": False}), ("highs-ipm", {"presolve": False})]:
    t = time.perf_counter()
    res = linprog(net.arc_cost, A_ub=A, b_ub=b, bounds=(0, 1), method=meth, options=opts)
    print(meth, opts, round(time.perf_counter() - t, 2), res.status, res.fun)
