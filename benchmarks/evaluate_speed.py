"""Time of the shared plan evaluator, ``instances.evaluate``, against plan size.

For each size (UAVs x fires: 5x25 and 50x500 by default, the sizes of
``benchmarks/plan_speed.py``), ``--instances`` instances are generated as
``plan_speed.py`` generates them and planned once by ``creds``; the plan is
then evaluated ``--repeats`` times (after one untimed call, which fills the
instance's cached matrices). Reported: median, minimum and maximum over all
timed calls (at least 100 per size by default: 5 instances x 40), with the
load average. A mid-mission state (a later clock, locked tasks) is timed
too, since replanning missions score plans that way.

Targets (quiet 2-core machine): a 25-fire plan in at most 50 us, a
500-fire plan in at most 2 ms (median).

With ``--cli N``, the whole ``creds evaluate`` command is timed instead, as
fresh processes (before its fast path: 80 s for the human table of 100,000 fires, 6 s
with ``--json``): a uniform instance of 100 UAVs and N fires and a solution
routing 4 fires per UAV are written to a temporary folder, then ``creds
evaluate INSTANCE SOLUTION`` (the human table, stdout to a file) and the same
with ``--json`` are each run ``--runs`` times; reported: median, minimum and
maximum wall time per variant.

Usage::

    .venv/bin/python benchmarks/evaluate_speed.py [--sizes 5x25,50x500] [--instances 5]
        [--repeats 40] [--json FILE]
    .venv/bin/python benchmarks/evaluate_speed.py --cli 100000 [--runs 5] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from plan_speed import make_instance  # noqa: E402

#: Median targets (s).
TARGETS_S = {(5, 25): 50e-6, (50, 500): 2e-3}


def measure(m: int, n: int, instances: int, repeats: int) -> dict[str, Any]:
    """Median evaluator time for plans of size ``m x n``, from the start and mid-mission."""
    from creds.planner import plan_creds
    from instances import MissionState, evaluate

    fresh: list[float] = []
    mid: list[float] = []
    for seed in range(instances):
        inst = make_instance(m, n, seed)
        plan = plan_creds(inst).plan
        evaluate(inst, plan)
        locked = [r[0] if r else None for r in plan.routes]
        state = MissionState.at(inst, 1.0, locked=locked)
        evaluate(inst, plan, state)
        for _ in range(repeats):
            t = time.perf_counter()
            evaluate(inst, plan)
            fresh.append(time.perf_counter() - t)
            t = time.perf_counter()
            evaluate(inst, plan, state)
            mid.append(time.perf_counter() - t)
    target = TARGETS_S.get((m, n))
    med = statistics.median(fresh)
    return {"m": m, "n": n, "runs": len(fresh), "median_us": 1e6 * med,
            "min_us": 1e6 * min(fresh), "max_us": 1e6 * max(fresh),
            "mid_mission_median_us": 1e6 * statistics.median(mid),
            "target_us": None if target is None else 1e6 * target,
            "meets_target": None if target is None else med <= target}


def measure_cli(n_fires: int, runs: int, folder: Path) -> list[dict[str, Any]]:
    """Wall time of ``creds evaluate`` (human table and ``--json``) as fresh processes.

    Parameters
    ----------
    n_fires
        Fires of the instance (100 UAVs, each routed to 4 fires).
    runs
        Processes per variant.
    folder
        Where the instance, the solution and the outputs are written.

    Returns
    -------
    list of dict
        One row per variant: its name, runs, median, min and max seconds and
        the size of its standard output.
    """
    import subprocess

    from instances import generators, write_instance

    inst = generators.uniform(100, n_fires, 1)
    ipath = write_instance(inst, folder / "big.json")
    per = min(4, n_fires // inst.n_uavs)
    routes = {u: list(inst.fire_ids[k * per:(k + 1) * per]) for k, u in enumerate(inst.uav_ids)}
    spath = folder / "big.sol.json"
    spath.write_text(json.dumps({"format": "creds-solution/1", "instance": inst.name,
                                 "instance_hash": inst.content_hash, "routes": routes}),
                     encoding="utf-8")
    creds = str(Path(sys.executable).with_name("creds"))
    rows = []
    for name, extra in (("human table", []), ("--json", ["--json"])):
        times: list[float] = []
        size = 0
        for _ in range(runs):
            with open(folder / "out.txt", "wb") as out:
                t = time.perf_counter()
                proc = subprocess.run([creds, "evaluate", str(ipath), str(spath), *extra],
                                      stdout=out, stderr=subprocess.PIPE, check=False)
                times.append(time.perf_counter() - t)
            if proc.returncode != 0:
                raise RuntimeError(f"creds evaluate failed: {proc.stderr.decode()[-500:]}")
            size = (folder / "out.txt").stat().st_size
        rows.append({"variant": name, "n_fires": n_fires, "runs": runs,
                     "median_s": statistics.median(times), "min_s": min(times),
                     "max_s": max(times), "stdout_bytes": size})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="5x25,50x500")
    ap.add_argument("--instances", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=40)
    ap.add_argument("--cli", type=int, default=None, metavar="N",
                    help="Time the whole `creds evaluate` command on N fires instead.")
    ap.add_argument("--runs", type=int, default=5, help="With --cli: processes per variant.")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    load = os.getloadavg()
    print(f"machine: {platform.machine()} cpus={os.cpu_count()} "
          f"python={platform.python_version()} load={[round(x, 2) for x in load]}")
    if args.cli is not None:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            rows = measure_cli(args.cli, args.runs, Path(tmp))
        for r in rows:
            print(f"creds evaluate, {r['n_fires']:,} fires, {r['variant']:<11} runs {r['runs']}  "
                  f"median {r['median_s']:7.2f} s  min {r['min_s']:7.2f}  max {r['max_s']:7.2f}"
                  f"  stdout {r['stdout_bytes']:,} bytes", flush=True)
        after = os.getloadavg()
        print(f"load average after: {[round(x, 2) for x in after]}")
        if args.json:
            Path(args.json).write_text(json.dumps({"load": load, "load_after": after,
                                                   "rows": rows}, indent=1) + "\n",
                                       encoding="utf-8")
        return 0
    rows = []
    for size in args.sizes.split(","):
        m, n = (int(x) for x in size.split("x"))
        r = measure(m, n, args.instances, args.repeats)
        rows.append(r)
        tgt = "" if r["target_us"] is None else (
            f"target <= {r['target_us']:g} us: {'met' if r['meets_target'] else 'NOT met'}")
        print(f"evaluate {m:>3}x{n:<4} runs {r['runs']:>4}  median {r['median_us']:9.1f} us  "
              f"min {r['min_us']:8.1f}  max {r['max_us']:9.1f}  mid-mission "
              f"{r['mid_mission_median_us']:9.1f} us  {tgt}", flush=True)
    print(f"load average after: {[round(x, 2) for x in os.getloadavg()]}")
    if args.json:
        Path(args.json).write_text(json.dumps({"load": load, "rows": rows}, indent=1) + "\n",
                                   encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
