"""Network + LP duals + Lagrangian reduced-cost pruning: how many arcs survive?"""
import heapq
import math
import sys
import time

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from analysis import registry
from exact.problem import prepare
from instances import generators

run=int(sys.argv[1]); m,n=int(sys.argv[2]),int(sys.argv[3]); D=float(sys.argv[4])
inst = generators.paper(n, n_uavs=m, run=run)
t0=time.perf_counter(); ref = registry.get("routes")(inst); tr=time.perf_counter()-t0
prep = prepare(inst, "area"); cut = ref.figures["area"]; nf = prep.nf; k_goal = ref.figures["mitigated"]
amin = np.array([float(prep.area(k, prep.earliest[:, k][prep.allowed[:, k]].min())) if prep.allowed[:,k].any() else 0 for k in range(nf)])
slack = cut - np.sort(amin)[:k_goal].sum()
t0 = time.perf_counter()
nodes = []  # (i, b, tick, cost)
nid = {}
arcs = []  # (i, u, v, cost) u=-1-i source
for i in range(m):
    best_f = {}; heap = []
    for b in range(nf):
        if not prep.allowed[i, b]: continue
        tb = int(math.floor(prep.earliest[i, b] / D)); c = float(prep.area(b, max(tb * D, prep.t0[b])))
        if c - amin[b] > slack: continue
        nid[(i, b, tb)] = len(nodes); nodes.append((i, b, tb, c)); best_f[(b, tb)] = c - amin[b]
        arcs.append((i, -1, nid[(i, b, tb)], c)); heapq.heappush(heap, (tb, b))
    while heap:
        ta, a = heapq.heappop(heap)
        fa = best_f.pop((a, ta), None)
        if fa is None: continue
        u = nid[(i, a, ta)]
        s0 = max(ta * D, prep.t0[a]); done = s0 + float(prep.quench(i, a, s0))
        for b in range(nf):
            if b == a or not prep.allowed[i, b]: continue
            st = max(done + prep.travel[i, a, b], prep.t0[b]); tb = int(math.floor(st / D))
            if not tb * D < prep.deadline[i, b]: continue
            c = float(prep.area(b, max(tb * D, prep.t0[b])))
            if fa + c - amin[b] > slack: continue
            key = (i, b, tb)
            if key not in nid:
                nid[key] = len(nodes); nodes.append((i, b, tb, c)); best_f[(b, tb)] = math.inf; heapq.heappush(heap, (tb, b))
            if (b, tb) in best_f: best_f[(b, tb)] = min(best_f[(b, tb)], fa + c - amin[b])
            arcs.append((i, u, nid[key], c))
tb_ = time.perf_counter() - t0
N, E = len(nodes), len(arcs)
# LP: min c z; cover_b: sum_{arcs into b} z <= 1 ; count: sum all z >= k ; flow: out(v) - in(v) <= 0 ; source_i: out <= 1
cost = np.array([a[3] for a in arcs]); head = np.array([a[2] for a in arcs]); tail = np.array([a[1] for a in arcs])
fire_of = np.array([nodes[v][1] for v in head]); uav = np.array([a[0] for a in arcs])
rows = []; cols = []; vals = []
E_ = np.arange(E)
A_cover = sp.csr_matrix((np.ones(E), (fire_of, E_)), shape=(nf, E))
A_count = sp.csr_matrix(-np.ones((1, E)))
inn = sp.csr_matrix((-np.ones(E), (head, E_)), shape=(N, E))
real = tail >= 0
out = sp.csr_matrix((np.ones(real.sum()), (tail[real], E_[real])), shape=(N, E))
src = sp.csr_matrix((np.ones((~real).sum()), (uav[~real], E_[~real])), shape=(m, E))
A = sp.vstack([A_cover, A_count, inn + out, src]).tocsr()
b = np.r_[np.ones(nf), -k_goal, np.zeros(N), np.ones(m)]
t0 = time.perf_counter()
res = linprog(cost, A_ub=A, b_ub=b, bounds=(0, 1), method="highs")
tl = time.perf_counter() - t0
y = res.ineqlin.marginals  # <= 0 for <= rows in a min problem
lam = np.maximum(0.0, -y[:nf]); mu = max(0.0, -y[nf])
pi = mu - lam  # reward per visit of fire b
rc = cost - pi[fire_of]
# DP per UAV: nodes ordered by tick (arcs go forward in tick)
order = np.argsort([nd[2] for nd in nodes], kind="stable")
f = np.full(N, np.inf); g = np.zeros(N)  # g: best continuation (may stop: 0)
# forward
arcs_in = [[] for _ in range(N)]; arcs_out = [[] for _ in range(N)]
for e in range(E):
    arcs_in[head[e]].append(e)
    if tail[e] >= 0: arcs_out[tail[e]].append(e)
for v in order:
    best = math.inf
    for e in arcs_in[v]:
        fu = 0.0 if tail[e] < 0 else f[tail[e]]
        best = min(best, fu + rc[e])
    f[v] = best
for v in order[::-1]:
    best = 0.0
    for e in arcs_out[v]:
        best = min(best, rc[e] + g[head[e]])
    g[v] = best
sp_i = np.zeros(m)
for e in range(E):
    if tail[e] < 0: sp_i[uav[e]] = min(sp_i[uav[e]], rc[e] + g[head[e]])
L = mu * k_goal - lam.sum() + sp_i.sum()
through = np.where(tail >= 0, f[np.maximum(tail, 0)], 0.0) + rc + g[head]
bound_e = L - sp_i[uav] + through
keep = bound_e <= cut + 1e-6 * abs(cut)
print(f"run {run} {m}x{n} D={D}: nodes {N} arcs {E} build {tb_:.2f}s LP {res.fun:.1f} ({tl:.2f}s) Lagr {L:.1f} opt {cut:.1f} gap {(cut-L)/cut:.3%} kept {keep.sum()} arcs; routes {tr:.1f}s")
