"""Experimental CP-SAT phase-2 models for 3x10: time to prove the incumbent optimal."""
import math
import sys
import time

import numpy as np
from ortools.sat.python import cp_model

from analysis import registry
from exact.cpsat_model import AREA_UNIT, SCALE
from exact.cpsat_model import CircuitModel as _Model
from exact.cpsat_model import tangent_row as _tangent_row
from exact.problem import prepare
from instances import generators

NET_D = 0.1
def build(prep, h, cutoff, k_goal, variant, best=None):
    M = _Model(prep, h)
    if best is not None and 'R' in variant:
        M.refine(best, None)
    md = cp_model.CpModel()
    S, Q, C, A, visit, arc = {}, {}, {}, {}, {}, {}
    for p in M.pairs:
        S[p] = md.new_int_var(M.lo[p], M.hi[p], f"S{p}")
        vals = [c + b * M.hi[p] for c, b in (M._q_tangent(p, t) for t in M.q_points[p])]
        qcap = max(0, int(math.ceil(max(vals + [0.0])))) + 1
        Q[p] = md.new_int_var(0, qcap, f"Q{p}")
        visit[p] = md.new_bool_var(f"v{p}")
        if "C" in variant:
            C[p] = md.new_int_var(M.lo[p], M.hi[p] + qcap, f"C{p}")
            md.add(C[p] == S[p] + Q[p])
    for i in range(prep.m):
        ks = [k for k in range(prep.nf) if (i, k) in visit]
        arcs = [(0, 0, md.new_bool_var(f"e{i}"))]
        for k in ks:
            li, lo_ = md.new_bool_var(""), md.new_bool_var("")
            arc[(i, -1, k)] = li; arc[(i, k, -2)] = lo_
            arcs += [(0, k + 1, li), (k + 1, 0, lo_), (k + 1, k + 1, visit[(i, k)].Not())]
        for (ii, a, b) in M.fire_arcs:
            if ii != i: continue
            lit = md.new_bool_var(f"x{i},{a},{b}")
            arc[(i, a, b)] = lit
            arcs.append((a + 1, b + 1, lit))
            tau = int(math.floor(prep.travel[i, a, b] / h))
            if "C" in variant:
                md.add(S[(i, b)] >= C[(i, a)] + tau).only_enforce_if(lit)
            else:
                md.add(S[(i, b)] >= S[(i, a)] + Q[(i, a)] + tau).only_enforce_if(lit)
        md.add_circuit(arcs)
        if "I" in variant:
            ivs = []
            for k in ks:
                p = (i, k)
                ivs.append(md.new_optional_interval_var(S[p], Q[p], C[p] if "C" in variant else S[p] + Q[p], visit[p], ""))
            md.add_no_overlap(ivs)
    into = {}
    for (i, a, b), lit in arc.items():
        if a >= 0 and b >= 0:
            ea = float(prep.earliest[i, a])
            lb = max(ea + float(prep.quench(i, a, ea)) + float(prep.travel[i, a, b]), float(prep.t0[b]))
            g = int(math.floor(lb / h)) - M.lo[(i, b)]
            if g > 0: into.setdefault((i, b), []).append((lit, g))
    for p, lits in into.items():
        md.add(S[p] >= M.lo[p] + sum(g * l for l, g in lits))
    for p in M.pairs:
        if "P" in variant:  # perspective quench tangents
            ss = md.new_int_var(0, M.hi[p], ""); qq = md.new_int_var(0, Q[p].Proto().domain[-1], "")
            md.add(ss == S[p]).only_enforce_if(visit[p]); md.add(ss == 0).only_enforce_if(visit[p].Not())
            md.add(qq == Q[p]).only_enforce_if(visit[p]); md.add(qq == 0).only_enforce_if(visit[p].Not())
        for t in M.q_points[p]:
            qc, qb = M._q_tangent(p, t)
            kb, rhs = _tangent_row(qc, qb)
            md.add(SCALE * Q[p] - kb * S[p] >= rhs).only_enforce_if(visit[p])
            if "P" in variant:
                md.add(SCALE * qq - kb * ss - rhs * visit[p] >= 0)
    for k in range(prep.nf):
        ps = [p for p in M.pairs if p[1] == k]
        md.add(sum(visit[p] for p in ps) <= 1)
    md.add(sum(visit.values()) >= k_goal)
    terms = []; Aall = {}; SFd = {}; servedd = {}
    for p in M.pairs:
        k = p[1]
        top = max(c + b * M.hi[p] for c, b in (M._a_tangent(k, t) for t in M.a_points[k]))
        Av = md.new_int_var(0, int(math.ceil(max(top, 0.0))) + 1, f"A{p}")
        ss = md.new_int_var(0, M.hi[p], "")
        md.add(ss == S[p]).only_enforce_if(visit[p]); md.add(ss == 0).only_enforce_if(visit[p].Not())
        for t in M.a_points[k]:
            ac, ab = M._a_tangent(k, t)
            kb, rhs = _tangent_row(ac, ab)
            md.add(SCALE * Av - kb * ss - rhs * visit[p] >= 0)
            if "E" in variant:
                md.add(SCALE * Av - kb * S[p] >= rhs).only_enforce_if(visit[p])
        terms.append(Av); Aall[p] = Av
    if "F" in variant:
        for k in range(prep.nf):
            ps = [p for p in M.pairs if p[1] == k]
            lo = min(M.lo[p] for p in ps); hi = max(M.hi[p] for p in ps)
            SF = md.new_int_var(lo, hi, f"SF{k}")
            served = md.new_bool_var(f"s{k}"); SFd[k] = SF; servedd[k] = served
            md.add(sum(visit[p] for p in ps) == served)
            for p in ps:
                md.add(SF == S[p]).only_enforce_if(visit[p])
            if k_goal >= prep.nf:
                md.add(served == 1)
            AF = md.new_int_var(0, 10**9, f"AF{k}")
            md.add(AF == sum(Aall[p] for p in ps))
            for t in M.a_points[k]:
                ac, ab = M._a_tangent(k, t)
                kb, rhs = _tangent_row(ac, ab)
                md.add(SCALE * AF - kb * SF >= rhs).only_enforce_if(served)
    if "U" in variant:
        ivs = []
        for k in range(prep.nf):
            ps = [p for p in M.pairs if p[1] == k]
            tmin = min([float(prep.travel0[i, k]) for (i, _) in ps] + [float(prep.travel[i, a, k]) for (i, a, b) in M.fire_arcs if b == k])
            qmin = min(float(prep.quench(i, k, prep.earliest[i, k])) for (i, _) in ps)
            tm, qm = int(math.floor(tmin / h)), int(math.floor(qmin / h))
            ivs.append(md.new_optional_fixed_size_interval_var(SFd[k] - tm, tm + qm, servedd[k], ""))
        md.add_cumulative(ivs, [1] * len(ivs), prep.m)
    if "N" in variant:
        D = NET_D
        nf = prep.nf
        amin = np.array([float(prep.area(k, prep.earliest[:, k][prep.allowed[:, k]].min())) for k in range(nf)])
        slack = (cutoff - amin.sum()) if cutoff is not None else math.inf
        zin, zout = {}, {}
        nz = 0
        import heapq
        for i in range(prep.m):
            best_f = {}
            heap = []
            byarc = {}
            for b in range(nf):
                if (i, b) in visit:
                    tb = int(math.floor(prep.earliest[i, b] / D))
                    ex = float(prep.area(b, max(tb * D, prep.t0[b]))) - amin[b]
                    if ex > slack + 1e-9:
                        continue
                    z = md.new_bool_var(f"z{i},s,{b}")
                    md.add(z == arc[(i, -1, b)])
                    zin.setdefault((i, b, tb), []).append(z)
                    if ex < best_f.get((b, tb), math.inf):
                        best_f[(b, tb)] = ex
                        heapq.heappush(heap, (tb, b))
            for b in range(nf):
                if (i, b) in visit and (i, b, int(math.floor(prep.earliest[i, b] / D))) not in zin:
                    md.add(arc[(i, -1, b)] == 0)
            done_nodes = set()
            while heap:
                ta, a = heapq.heappop(heap)
                if (a, ta) in done_nodes:
                    continue
                done_nodes.add((a, ta))
                fa = best_f[(a, ta)]
                s0 = max(ta * D, prep.t0[a]); done = s0 + float(prep.quench(i, a, s0))
                for b in range(nf):
                    if (i, a, b) not in arc: continue
                    st = max(done + prep.travel[i, a, b], prep.t0[b]); tb = int(math.floor(st / D))
                    if not tb * D < prep.deadline[i, b]: continue
                    ex = float(prep.area(b, max(tb * D, prep.t0[b]))) - amin[b]
                    if fa + ex > slack + 1e-9: continue
                    z = md.new_bool_var(f"z{i},{a},{ta},{b},{tb}"); nz += 1
                    zin.setdefault((i, b, tb), []).append(z); zout.setdefault((i, a, ta), []).append(z)
                    byarc.setdefault((i, a, b), []).append(z)
                    if fa + ex < best_f.get((b, tb), math.inf):
                        best_f[(b, tb)] = fa + ex
                        heapq.heappush(heap, (tb, b))
            for (ii, a, b), lit in arc.items():
                if ii == i and a >= 0 and b >= 0:
                    md.add(sum(byarc.get((i, a, b), [])) == lit)
        for key, ins in zin.items():
            outs = zout.get(key, [])
            if outs:
                md.add(sum(outs) <= sum(ins))
        for p in M.pairs:
            i, b = p
            ticks = [(tb, zs) for (ii, bb, tb), zs in zin.items() if ii == i and bb == b]
            md.add(Aall[p] >= sum(int(math.floor(float(prep.area(b, max(tb * D, prep.t0[b]))) / AREA_UNIT)) * z for tb, zs in ticks for z in zs))
            md.add(S[p] >= sum(int(math.floor(tb * D / h)) * z for tb, zs in ticks for z in zs))
        print("network arcs", nz, flush=True)
    if cutoff is not None:
        md.add(sum(terms) <= int(math.floor(cutoff / AREA_UNIT)))
    md.minimize(sum(terms))
    return md

def main():
    run = int(sys.argv[1]); variant = sys.argv[2]; lim = float(sys.argv[3])
    lin = int(sys.argv[4]) if len(sys.argv) > 4 and sys.argv[4] != "-" else None
    workers = int(sys.argv[5]) if len(sys.argv) > 5 else 2
    global NET_D
    NET_D = float(sys.argv[6]) if len(sys.argv) > 6 else 0.1
    m, n = 3, 10
    inst = generators.paper(n, n_uavs=m, run=run)
    ref = registry.get("routes")(inst)
    prep = prepare(inst, "area")
    kg = ref.figures["mitigated"]
    cut = ref.figures["area"] if "X" in variant else None
    best = [[prep.free.index(j) for j in r] for r in ref.plan.routes]
    tb0 = time.perf_counter()
    md = build(prep, 0.01, cut, kg, variant, best)
    print(f'build {time.perf_counter()-tb0:.2f}s', flush=True)
    if 'L' in variant: s_log = True
    else: s_log = False
    s = cp_model.CpSolver()
    s.parameters.num_workers = workers
    s.parameters.max_time_in_seconds = lim
    s.parameters.log_search_progress = s_log
    import os
    for kv in os.environ.get('CPP', '').split(','):
        if kv:
            k, v = kv.split('=')
            if k == 'subsolvers':
                s.parameters.subsolvers.extend(v.split('+')); continue
            setattr(s.parameters, k, type(getattr(s.parameters, k))(eval(v)))
    if lin is not None: s.parameters.linearization_level = lin
    t = time.perf_counter()
    st = s.solve(md)
    print(f"run {run} var {variant} lin {lin} w {workers}: {s.status_name(st)} {time.perf_counter()-t:.1f}s obj {s.objective_value*AREA_UNIT if st in (2,4) else None} bound {s.best_objective_bound*AREA_UNIT:.1f} ref {ref.figures['area']:.1f}", flush=True)
main()
