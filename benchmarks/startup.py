"""Start-up time of the ``creds`` command: whole processes, as a user's shell runs them.

Measures the wall-clock time of fresh processes of

* ``creds --help`` (target: at most 0.3 s), and
* ``creds solve lib:paper-example`` (default method ``creds``; target: at most 0.5 s),

each ``--runs`` times (default 9, at least 5), after one untimed run that warms
the file cache, and reports the median, the minimum and the maximum, with the
load average before and after each command's runs, and the processes' CPU time
(user + system: on a loaded machine the wall-clock time includes waiting for a
core, the CPU time hardly does); and, as references under the same load,
``python -c pass`` and ``python -c "import numpy"``.

The warm runs read and write Python's bytecode cache as a user's machine does
(``PYTHONDONTWRITEBYTECODE`` is unset for them if the caller set it).

With ``--cold`` (at least 3 runs, ``--cold-runs``), ``creds solve
lib:paper-example`` as the first command on a fresh machine: each run with an
empty numba cache (a fresh ``NUMBA_CACHE_DIR``: the machine code numba caches
next to the sources, ``__pycache__/*.nbi/*.nbc``, is not found, and the
developer's own cache is left alone) and the toolkit's own modules compiled
from source (their ``.pyc`` deleted, none written), as on a fresh clone whose
dependencies pip installed and byte-compiled (target: at most 3 s);
then the same with no bytecode at all (a fresh ``PYTHONPYCACHEPREFIX``: numpy
and click compiled from source too: more than a fresh install pays).
``--cold-numba`` also times one ``CREDS_KERNELS=numba`` solve with an empty
numba cache: what the first large plan on a machine pays (it compiles the
planner's kernels).

It also reads the ``runtime_s`` that a fresh ``creds solve --json`` reports for
a 5x25 paper instance (``lib:paper/paper-hetero-5x25-set0-run0``; target, issue
13: at most 3 ms): the planner's own time in a process that has just started;
numba's import and the loading of the compiled kernels happen before the
plan's clock starts (:func:`creds.kernels.prepare`) and are counted in the
whole-process figures instead.

It then times, in ``--runs`` fresh interpreters, the phases of such processes
one after the other: numpy, the kernels module (no numba), the planner module,
a plan of ``lib:paper-example`` with the plain Python kernels, then numba's
import and the compiled planner kernels loaded from the cache (what a large
plan adds).

The machine, the load averages and the number of runs are printed and written
with the figures to ``benchmarks/results/startup.json`` (or ``--out``), so a
quoted figure always says under what load it was taken.

Usage::

    .venv/bin/python benchmarks/startup.py [--runs 9] [--cold] [--cold-runs 3]
        [--cold-numba] [--out FILE]

The console script next to this interpreter (``creds`` in the same ``bin``
folder) is used if present, else ``python -m``-style ``-c`` start-up of
:func:`analysis.cli.main` (which also pays for ``python``'s own start).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

#: The commands measured, with the issue's targets (seconds, whole process, quiet 2-core machine).
CASES = (
    ("help", ["--help"], 0.3),
    ("solve paper-example", ["solve", "lib:paper-example"], 0.5),
)
#: The issue's target for the first ``creds solve lib:paper-example`` on a fresh machine (s).
COLD_TARGET_S = 3.0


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


#: CPU seconds (user + system) of each process :func:`time_once` ran, in order: on a loaded
#: machine the wall-clock time includes waiting for a core, the CPU time hardly does.
CPU_TIMES: list[float] = []


def _children_cpu() -> float:
    try:
        import resource
    except ImportError:  # pragma: no cover - not on POSIX
        return math.nan
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def time_once(cmd: list[str], env: dict[str, str] | None = None) -> float:
    """Wall-clock seconds of one process running ``cmd`` to completion (output discarded).

    Its CPU time goes to :data:`CPU_TIMES`.
    """
    c0 = _children_cpu()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          check=False, env=env)
    elapsed = time.perf_counter() - t0
    CPU_TIMES.append(_children_cpu() - c0)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    return elapsed


def timed_runs(runs: int, fn: Any) -> tuple[list[float], list[float]]:
    """``runs`` calls of ``fn()`` (each runs one process): wall-clock and CPU seconds."""
    walls, cpus = [], []
    for _ in range(runs):
        walls.append(fn())
        cpus.append(CPU_TIMES[-1])
    return walls, cpus


#: Phases of processes that plan, timed one after the other in a fresh interpreter: what
#: the whole-process figure of ``creds solve`` is made of, then what a large plan adds.
_PHASES = r"""
import json, sys, time
out = {}
t = time.perf_counter(); import numpy; out["numpy"] = time.perf_counter() - t
t = time.perf_counter(); import creds.kernels as k; out["creds.kernels and instances (no numba)"] = time.perf_counter() - t
t = time.perf_counter(); import creds.planner; out["creds.planner module"] = time.perf_counter() - t
from instances import read_instance
from instances.library import path
inst = read_instance(path("paper-example"))
t = time.perf_counter(); creds.planner.solve_creds(inst); out["plan paper-example, Python kernels"] = time.perf_counter() - t
assert "numba" not in sys.modules
t = time.perf_counter(); import numba; out["numba import"] = time.perf_counter() - t
t = time.perf_counter(); k.mode("numba"); out["compiled planner kernels (numba init + cache)"] = time.perf_counter() - t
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


#: The toolkit's own packages: their bytecode is absent on a fresh clone (``pip install -e``
#: byte-compiles the dependencies it installs, not the source tree).
PACKAGES = ("analysis", "creds", "exact", "instances")


def remove_toolkit_bytecode() -> int:
    """Delete the toolkit's ``__pycache__/*.pyc`` (numba's ``.nbi``/``.nbc`` stay); how many."""
    count = 0
    for pkg in PACKAGES:
        for pyc in (ROOT / pkg).rglob("__pycache__/*.pyc"):
            pyc.unlink()
            count += 1
    return count


def cold_run(base: list[str], *, bytecode: bool = True, kernels: str | None = None) -> float:
    """Seconds of ``creds solve lib:paper-example`` as the first command on a fresh machine.

    An empty numba cache (a fresh ``NUMBA_CACHE_DIR``), no bytecode of the toolkit's own
    modules (deleted, and none written: they are compiled from source, as on a fresh
    clone), the dependencies' bytecode as pip installed it. ``bytecode=False``: no
    bytecode at all (a fresh ``PYTHONPYCACHEPREFIX``: numpy, click... compiled from
    source too, more than a fresh install pays); ``kernels``: ``CREDS_KERNELS``.
    """
    import tempfile

    remove_toolkit_bytecode()
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=os.path.join(tmp, "numba"),
                   PYTHONDONTWRITEBYTECODE="1")
        env.pop("CREDS_KERNELS", None)
        if kernels:
            env["CREDS_KERNELS"] = kernels
        if not bytecode:
            env["PYTHONPYCACHEPREFIX"] = os.path.join(tmp, "pyc")
        return time_once([*base, "solve", "lib:paper-example"], env=env)


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages, where the platform has them."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def _summary(times: list[float], cpus: list[float] | None = None) -> dict[str, Any]:
    out = {"runs": len(times), "median_s": round(statistics.median(times), 4),
           "min_s": round(min(times), 4), "max_s": round(max(times), 4),
           "times_s": [round(t, 4) for t in times]}
    if cpus:
        out["cpu_median_s"] = round(statistics.median(cpus), 4)
        out["cpu_s"] = [round(t, 4) for t in cpus]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=9, help="fresh processes per command (>= 5)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "startup.json"),
                    help="JSON result file")
    ap.add_argument("--cold", action="store_true",
                    help="also time creds solve with an empty numba cache (a fresh machine)")
    ap.add_argument("--cold-runs", type=int, default=3, help="runs of each cold case (>= 3)")
    ap.add_argument("--cold-numba", action="store_true",
                    help="also one CREDS_KERNELS=numba solve with an empty cache (compiles)")
    args = ap.parse_args(argv)
    if args.runs < 5:
        ap.error("--runs must be at least 5")
    if args.cold_runs < 3:
        ap.error("--cold-runs must be at least 3")
    base = creds_command()
    os.environ.pop("CREDS_KERNELS", None)  # the default (auto) mode is what is measured
    # warm runs as on a user's machine: Python writes and reads its bytecode cache (a
    # calling environment with PYTHONDONTWRITEBYTECODE, as some sandboxes set, would make
    # every process compile the toolkit's modules from source: the cold case below)
    caller_no_bytecode = os.environ.pop("PYTHONDONTWRITEBYTECODE", None) is not None
    load_before = load_average()
    machine = {"machine": platform.machine(), "processor": platform.processor() or None,
               "cpus": os.cpu_count(), "system": platform.system(),
               "python": platform.python_version()}
    print(f"machine: {machine['machine']} {machine['processor'] or ''} cpus={machine['cpus']} "
          f"{machine['system']} python={machine['python']}")
    print(f"load average before: {load_before}; runs per command: {args.runs}"
          + ("; PYTHONDONTWRITEBYTECODE unset for the warm runs" if caller_no_bytecode else ""))
    rows: list[dict[str, Any]] = []
    for label, extra, target in CASES:
        cmd = [*base, *extra]
        time_once(cmd)  # warm the file cache; not counted
        load = load_average()
        times, cpus = timed_runs(args.runs, lambda c=cmd: time_once(c))
        med = statistics.median(times)
        row = {"command": "creds " + " ".join(extra), **_summary(times, cpus), "target_s": target,
               "meets_target": med <= target, "load_before": load, "load_after": load_average()}
        rows.append(row)
        print(f"{label:<22} median {med:6.3f} s  min {min(times):6.3f}  max {max(times):6.3f}  "
              f"target <= {target} s: {'met' if med <= target else 'NOT met'}  "
              f"(load {load} -> {row['load_after']}; CPU median {row['cpu_median_s']:.3f} s)",
              flush=True)
    # references under the same load: the interpreter alone, and numpy's import (which any
    # plan needs); a quoted figure can be read as a multiple of these
    for label, code in (("python -c pass", "pass"), ("python -c 'import numpy'", "import numpy")):
        cmd = [sys.executable, "-c", code]
        time_once(cmd)
        times, cpus = timed_runs(args.runs, lambda c=cmd: time_once(c))
        rows.append({"command": label, **_summary(times, cpus), "reference": True})
        print(f"{label:<26} median {statistics.median(times):6.3f} s  (reference; CPU median "
              f"{statistics.median(cpus):.3f} s)", flush=True)
    cmd = [*base, "solve", RUNTIME_INSTANCE, "--json"]
    time_once(cmd)
    rts = []
    for _ in range(args.runs):
        proc = subprocess.run(cmd, capture_output=True, text=True, check=True)
        rts.append(float(json.loads(proc.stdout)["runtime_s"]))
    med = statistics.median(rts)
    rows.append({"command": "creds " + " ".join(cmd[len(base):]), "runs": args.runs,
                 "runtime_s_median": med, "runtime_s_max": max(rts),
                 "target_s": RUNTIME_TARGET_S, "meets_target": med <= RUNTIME_TARGET_S,
                 "load_after": load_average()})
    print(f"{'runtime_s 5x25 (fresh)':<22} median {1e3 * med:6.2f} ms  max {1e3 * max(rts):6.2f}"
          f"  target <= {1e3 * RUNTIME_TARGET_S:g} ms: "
          f"{'met' if med <= RUNTIME_TARGET_S else 'NOT met'}", flush=True)
    ph = phases(args.runs)
    for k, v in ph.items():
        print(f"  phase {k:<46} median {1e3 * v:7.1f} ms", flush=True)
    rows.append({"phases_median_s": ph, "runs": args.runs})
    if args.cold:
        for label, kw in (("empty numba cache, toolkit compiled from source", {}),
                          ("empty numba cache, no bytecode at all", {"bytecode": False})):
            load = load_average()
            times, cpus = timed_runs(args.cold_runs, lambda k=kw: cold_run(base, **k))
            med = statistics.median(times)
            rows.append({"command": f"creds solve lib:paper-example ({label})",
                         **_summary(times, cpus),
                         "target_s": COLD_TARGET_S, "meets_target": med <= COLD_TARGET_S,
                         "load_before": load, "load_after": load_average()})
            print(f"first run, {label}: median {med:6.3f} s  min {min(times):6.3f}  "
                  f"max {max(times):6.3f}  target <= {COLD_TARGET_S} s: "
                  f"{'met' if med <= COLD_TARGET_S else 'NOT met'}  (load {load} -> "
                  f"{rows[-1]['load_after']}; CPU median {rows[-1]['cpu_median_s']:.3f} s)",
                  flush=True)
    if args.cold_numba:
        load = load_average()
        t = cold_run(base, kernels="numba")
        rows.append({"command": "CREDS_KERNELS=numba creds solve lib:paper-example "
                                "(empty numba cache: compiles the planner's kernels)",
                     "runs": 1, "seconds": round(t, 2), "load_before": load,
                     "load_after": load_average()})
        print(f"compiled kernels, empty numba cache: {t:6.1f} s (load {load})", flush=True)
    load_after = load_average()
    print(f"load average after: {load_after}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    doc = {"script": "benchmarks/startup.py", "when": _dt.datetime.now(_dt.timezone.utc)
           .isoformat(timespec="seconds"), "machine": machine, "load_before": load_before,
           "load_after": load_after, "launcher": Path(base[0]).name,
           "caller_had_PYTHONDONTWRITEBYTECODE": caller_no_bytecode, "rows": rows}
    out.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out.relative_to(ROOT) if out.is_relative_to(ROOT) else out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
