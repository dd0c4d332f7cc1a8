"""The start-up path: small plans run the kernels' plain Python functions, numba never imported.

:mod:`creds.kernels` keeps every kernel's plain Python function and binds the
compiled ones only when a call is large enough (``n_uavs * n_fires`` of at
least :data:`creds.kernels.PYTHON_WORK`) or when asked (``kernels.mode``).
Both paths must give the same answers bit for bit: the recorded golden
planning cases on small instances (``tests/golden_cases.py``) are run here
through each path and compared exactly with ``tests/data/golden.json.gz``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from creds import kernels
from tests import golden_cases

ROOT = Path(__file__).resolve().parents[2]

#: Instance sizes of the golden file whose planning cases are run through both paths.
#: Every case of theirs is run: creds, baseline and greedy, the instance's variant in turn
#: (observation mask, mid-mission state, line or range graph, full bundles) and a random plan.
SMALL = ("2x5/", "3x8/", "5x10/")


def _small_cases() -> Iterator[tuple[str, Callable[[], dict[str, Any]]]]:
    for key, thunk in golden_cases.cases():
        if not key.startswith(SMALL):
            if key.startswith(("5x25/", "mission")):
                return  # the sizes come in increasing order
            continue
        yield key, thunk


@pytest.fixture(scope="module")
def recorded() -> dict[str, Any]:
    return golden_cases.load()


def _run_all(name: str) -> tuple[dict[str, Any], set[str]]:
    out: dict[str, Any] = {}
    seen: set[str] = set()
    with kernels.mode(name):
        for key, thunk in _small_cases():
            out[key] = thunk()
            seen.add(kernels.active())
    return out, seen


@pytest.mark.parametrize("path", ["python", "numba"])
def test_small_golden_cases_through_each_kernel_path(path: str, recorded: dict[str, Any]) -> None:
    got, bound = _run_all(path)
    assert bound == {path}
    assert len(got) >= 100
    assert any(k.endswith("-state") for k in got) and any(k.endswith("-po") for k in got)
    assert any(k.endswith(("-line", "-range")) for k in got)
    assert any(k.endswith("-full") for k in got)
    diffs = [f"{k}: got {got[k]!r}, recorded {recorded[k]!r}" for k in got if got[k] != recorded[k]]
    assert not diffs, f"{len(diffs)} cases differ on the {path} path; first: " + diffs[0]


def test_the_paths_agree_on_the_raw_kernel_outputs() -> None:
    """The state arrays and statistics of a CREDS plan, not only the plan: same bits."""
    from creds.costs import build_problem, get_cost
    from creds.planner import plan_creds
    from instances import generators

    inst = generators.paper(6, "heterogeneous", 3, n_uavs=2)
    runs = []
    for name in ("python", "numba"):
        with kernels.mode(name):
            run = plan_creds(inst, cost="dpmc")
            prob = build_problem(inst, get_cost("baseline"))
            S = kernels.new_state(prob.n_uavs, prob.n_fires, prob.kp.cand.shape[1])
            kernels.reset_schedules(prob.kp, S)
            steps = kernels.greedy(prob.kp, S)
        runs.append((run.plan.routes, run.info, steps,
                     [a.tobytes() for a in (S.C, S.eta, S.start, S.comp, S.scost, S.prefix)]))
    assert runs[0] == runs[1]


@settings(max_examples=300, deadline=None)
@given(r=st.floats(0.0, 400.0), q=st.floats(0.5, 60.0),
       s=st.sampled_from([0.0, 1e-4, 0.01, 0.075, 0.3, 2.0]), dt=st.floats(-50.0, 5e3))
def test_the_compiled_physics_is_the_plain_one_bit_for_bit(r: float, q: float, s: float,
                                                             dt: float) -> None:
    rc = q / (2.0 * math.pi * s) if s > 0 else math.inf
    coef = rc / s if s > 0 else 0.0
    for name, args in (("_quench", (r, rc, coef, q, s)), ("_radius", (r, s, 0.0, dt)),
                       ("_start", (dt, r)), ("_in_time", (dt, r))):
        a, b = kernels.compiled(name)(*args), kernels.plain(name)(*args)
        assert math.copysign(1.0, a) == math.copysign(1.0, b)
        assert a == b or (math.isinf(a) and math.isinf(b))


def test_mode_restores_and_refuses_unknown_names() -> None:
    before = kernels.active()
    with kernels.mode("python"):
        assert kernels.active() == "python"
        assert kernels.prepare(10_000) == "python"  # an explicit mode is kept
    assert kernels.active() == before
    with pytest.raises(ValueError, match="unknown kernel mode"):
        kernels.mode("fast")


def _fresh(code: str, **env: str) -> dict[str, Any]:
    """Run ``code`` in a fresh interpreter (the repository on its path); its JSON stdout."""
    full = dict(os.environ, **env)
    full.pop("CREDS_KERNELS", None)
    full.update(env)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, env=full, check=True, timeout=300)
    return json.loads(proc.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


_SOLVE = """
import contextlib, io, json, sys
from analysis.cli import main
with contextlib.redirect_stdout(io.StringIO()) as out:
    code = main(["solve", "lib:paper-example", "--json"])
heavy = sorted(m for m in ("numba", "llvmlite", "scipy", "pandas", "matplotlib") if m in sys.modules)
print(json.dumps({"code": code, "heavy": heavy, "routes": json.loads(out.getvalue())["routes"]}))
"""


def test_creds_solve_of_the_paper_example_never_imports_numba() -> None:
    lazy = _fresh(_SOLVE)
    assert lazy["code"] == 0
    assert lazy["heavy"] == []
    forced = _fresh(_SOLVE, CREDS_KERNELS="numba")
    assert forced["code"] == 0 and "numba" in forced["heavy"]
    assert lazy["routes"] == forced["routes"]


def test_a_large_plan_loads_numba_before_the_clock_starts() -> None:
    got = _fresh("""
import json, sys
from creds import kernels
from analysis import registry
from instances import generators
inst = generators.paper(25, "heterogeneous", 0)
assert "numba" not in sys.modules
res = registry.get("creds")(inst)
print(json.dumps({"bound": kernels.active(), "numba": "numba" in sys.modules,
                  "runtime_s": res.runtime_s}))
""")
    assert got["bound"] == "numba" and got["numba"]
    assert got["runtime_s"] < 0.5  # numba's import and loading are not in the plan's time


def test_many_small_plans_load_numba_once_their_pairs_add_up() -> None:
    got = _fresh("""
import json
from creds import kernels
from creds.planner import plan_creds
from instances import generators
inst = generators.paper(6, "heterogeneous", 0, n_uavs=2)  # 12 pairs
bound = []
for _ in range(7):
    plan_creds(inst)
    bound.append(kernels.active())
print(json.dumps({"bound": bound, "limit": kernels.PYTHON_WORK}))
""")
    assert got["limit"] == 64
    assert got["bound"] == ["python"] * 5 + ["numba"] * 2  # 5 x 12 < 64 <= 6 x 12


@pytest.mark.parametrize("module", ["creds.mission", "creds.greedy", "creds.cbba"])
def test_missions_greedy_and_cbba_load_numba_at_import(module: str) -> None:
    """Their clocks start before build_problem: numba's loading must not be in runtime_s."""
    got = _fresh(f"""
import json
from creds import kernels
import {module}
from analysis import registry
from instances import generators
bound = kernels.active()
res = registry.get("greedy")(generators.paper(25, "heterogeneous", 0))
print(json.dumps({{"bound": bound, "runtime_s": res.runtime_s}}))
""")
    assert got["bound"] == "numba"
    assert got["runtime_s"] < 0.5


def test_bad_mode_in_the_environment_is_refused() -> None:
    proc = subprocess.run([sys.executable, "-c", "import creds.kernels"], capture_output=True,
                          text=True, cwd=ROOT, env=dict(os.environ, CREDS_KERNELS="fast"),
                          timeout=120)
    assert proc.returncode != 0 and "CREDS_KERNELS" in proc.stderr
