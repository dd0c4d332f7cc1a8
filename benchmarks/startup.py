"""Start-up time of the ``creds`` command: whole processes, as a user's shell runs them.

Measures the wall-clock time of fresh processes of

* ``creds --help`` (target: at most 0.3 s), and
* ``creds solve lib:paper-example`` (default method ``creds``; target: at most 0.8 s),

each ``--runs`` times (default 7, at least 5), and reports the median, the
minimum and the maximum. It also reads the ``runtime_s`` that a fresh
``creds solve --json`` reports for a 5x25 paper instance
(``lib:paper/paper-hetero-5x25-set0-run0``; target, issue 13: at most 3 ms):
the planner's own time in a process that has just started, with whatever
warm-up its compiled kernels need (loading them from the on-disk cache, at
import) counted in the whole-process figure above instead. One untimed run of each warms the file cache first.
The machine, its load average before and after and the number of runs are
printed and written with the figures to ``benchmarks/results/startup.json``
(or ``--out``), so a quoted figure always says under what load it was taken.

It then times, in ``--runs`` fresh interpreters, the phases of such a
process one after the other (numpy, numba's import, ``scipy.linalg``, which
numba's initialisation imports, the kernels module, the first kernels loaded
from the cache, the next ones) and, with ``--cold``, one ``creds solve`` with
an empty numba cache (what the first command on a new machine pays).

Usage::

    .venv/bin/python benchmarks/startup.py [--runs 7] [--cold] [--out FILE]

The console script next to this interpreter (``creds`` in the same ``bin``
folder) is used if present, else ``python -m``-style ``-c`` start-up of
:func:`analysis.cli.main` (which also pays for ``python``'s own start).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The commands measured, with the issue's targets (seconds, whole process, quiet 2-core machine).
CASES = (
    ("help", ["--help"], 0.3),
    ("solve paper-example", ["solve", "lib:paper-example"], 0.8),
)


#: A 5x25 instance of the shipped paper library and the issue's target for its runtime_s.
RUNTIME_INSTANCE = "lib:paper/paper-hetero-5x25-set0-run0"
RUNTIME_TARGET_S = 0.003


def creds_command() -> list[str]:
    """The ``creds`` console script beside this interpreter, else ``python -c`` on the CLI."""
    script = Path(sys.executable).with_name("creds")
    if script.exists():
        return [str(script)]
    found = shutil.which("creds")
    if found:
        return [found]
    return [sys.executable, "-c", "import sys; from analysis.cli import main; sys.exit(main())"]


def time_once(cmd: list[str]) -> float:
    """Wall-clock seconds of one process running ``cmd`` to completion (output discarded)."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          check=False)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    return elapsed


#: Phases of a process that plans with the compiled kernels, timed one after the other in a
#: fresh interpreter: what the whole-process figure of ``creds solve`` is made of.
_PHASES = r"""
import json, sys, time
out = {}
t = time.perf_counter(); import numpy; out["numpy"] = time.perf_counter() - t
t = time.perf_counter(); import numba; out["numba import"] = time.perf_counter() - t
t = time.perf_counter(); import scipy.linalg; out["scipy.linalg (numba imports it)"] = time.perf_counter() - t
t = time.perf_counter(); import creds.kernels as k; out["creds.kernels module"] = time.perf_counter() - t
t = time.perf_counter(); k.warm_up("planner"); out["first kernels: numba init + planner group"] = time.perf_counter() - t
t = time.perf_counter(); k.warm_up("mission"); out["next kernels: mission group"] = time.perf_counter() - t
json.dump(out, sys.stdout)
"""


def phases(runs: int) -> dict[str, float]:
    """Median seconds of each of :data:`_PHASES` over ``runs`` fresh interpreters."""
    got: dict[str, list[float]] = {}
    for _ in range(runs):
        proc = subprocess.run([sys.executable, "-c", _PHASES], capture_output=True, text=True,
                              check=True, cwd=ROOT)
        for k, v in json.loads(proc.stdout).items():
            got.setdefault(k, []).append(v)
    return {k: statistics.median(v) for k, v in got.items()}


def cold_compile(base: list[str]) -> float:
    """Seconds of ``creds solve lib:paper-example`` with an empty numba cache (a new machine)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        t0 = time.perf_counter()
        subprocess.run([*base, "solve", "lib:paper-example"], stdout=subprocess.DEVNULL,
                       check=True, env=env)
        return time.perf_counter() - t0


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages, where the platform has them."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=7, help="fresh processes per command (>= 5)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "startup.json"),
                    help="JSON result file")
    ap.add_argument("--cold", action="store_true",
                    help="also time one creds solve with an empty kernel cache (compiles)")
    args = ap.parse_args(argv)
    if args.runs < 5:
        ap.error("--runs must be at least 5")
    base = creds_command()
    load_before = load_average()
    machine = {"machine": platform.machine(), "processor": platform.processor() or None,
               "cpus": os.cpu_count(), "system": platform.system(),
               "python": platform.python_version()}
    print(f"machine: {machine['machine']} {machine['processor'] or ''} cpus={machine['cpus']} "
          f"{machine['system']} python={machine['python']}")
    print(f"load average before: {load_before}; runs per command: {args.runs}")
    rows = []
    for label, extra, target in CASES:
        cmd = [*base, *extra]
        time_once(cmd)  # warm the file cache; not counted
        times = [time_once(cmd) for _ in range(args.runs)]
        med = statistics.median(times)
        row = {"command": "creds " + " ".join(extra), "runs": args.runs,
               "median_s": round(med, 4), "min_s": round(min(times), 4),
               "max_s": round(max(times), 4), "times_s": [round(t, 4) for t in times],
               "target_s": target, "meets_target": med <= target}
        rows.append(row)
        print(f"{label:<22} median {med:6.3f} s  min {min(times):6.3f}  max {max(times):6.3f}  "
              f"target <= {target} s: {'met' if med <= target else 'NOT met'}", flush=True)
    cmd = [*base, "solve", RUNTIME_INSTANCE, "--json"]
    time_once(cmd)
    rts = []
    for _ in range(args.runs):
        proc = subprocess.run(cmd, capture_output=True, text=True, check=True)
        rts.append(float(json.loads(proc.stdout)["runtime_s"]))
    med = statistics.median(rts)
    rows.append({"command": "creds " + " ".join(cmd[len(base):]), "runs": args.runs,
                 "runtime_s_median": med, "runtime_s_max": max(rts),
                 "target_s": RUNTIME_TARGET_S, "meets_target": med <= RUNTIME_TARGET_S})
    print(f"{'runtime_s 5x25 (fresh)':<22} median {1e3 * med:6.2f} ms  max {1e3 * max(rts):6.2f}"
          f"  target <= {1e3 * RUNTIME_TARGET_S:g} ms: "
          f"{'met' if med <= RUNTIME_TARGET_S else 'NOT met'}", flush=True)
    ph = phases(args.runs)
    for k, v in ph.items():
        print(f"  phase {k:<42} median {1e3 * v:7.1f} ms", flush=True)
    rows.append({"phases_median_s": ph, "runs": args.runs})
    if args.cold:
        cold = cold_compile(base)
        rows.append({"command": "creds solve lib:paper-example (empty numba cache)",
                     "runs": 1, "seconds": round(cold, 2)})
        print(f"{'solve, empty cache':<22} {cold:6.1f} s (compiles the kernels it needs)")
    load_after = load_average()
    print(f"load average after: {load_after}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    doc = {"script": "benchmarks/startup.py", "when": _dt.datetime.now(_dt.timezone.utc)
           .isoformat(timespec="seconds"), "machine": machine, "load_before": load_before,
           "load_after": load_after, "launcher": Path(base[0]).name, "rows": rows}
    out.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out.relative_to(ROOT) if out.is_relative_to(ROOT) else out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
