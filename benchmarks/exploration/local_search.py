import sys
import time

from analysis import registry
from exact.common import greedy_routes, improve_routes, plan_key, prepare
from instances import generators

m, n = (int(x) for x in sys.argv[1].split("x"))
for r in range(3):
    inst = generators.paper(n, n_uavs=m, run=r)
    prep = prepare(inst, "area")
    g = greedy_routes(prep)
    t = time.perf_counter(); imp = improve_routes(prep, g, 2.0); dt = time.perf_counter() - t
    c = registry.get("creds")(inst)
    print(r, plan_key(prep, g), plan_key(prep, imp), f"{dt:.2f}s", "creds", c.figures["area"])
