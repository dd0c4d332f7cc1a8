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

Usage::

    .venv/bin/python benchmarks/startup.py [--runs 7] [--out FILE]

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
