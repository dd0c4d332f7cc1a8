"""Speed changes no result: every golden case gives the answer recorded before the compiled kernels.

The cases and how the data files are (re)written: ``tests/golden_cases.py``.

* ``tests/data/golden.json.gz``: the answers of the compiled kernels when they
  landed; compared exactly (JSON keeps floats to the last bit).
* ``tests/data/golden-v0.json.gz``: the answers of the numpy code before
  the compiled kernels. Its physics used numpy's SIMD ``log1p`` (which differs from the C
  library's in the last bit on some arguments, and between CPUs);
  the physics is now one scalar rule with the C library's ``log1p``. Against
  it, every plan, iteration count and convergence flag is identical except in
  :data:`CHANGED_FROM_V0`, and every figure agrees to 1e-11 relative.

The ``mission-di/*`` cases (missions of the paper's PO study, long OMS
searches) were added when the search's steps were compiled: their answers in
``golden.json.gz`` were recorded by the numpy OMS step before that (commit
b04a178), and v0 does not hold them.
"""

from __future__ import annotations

import math

import pytest

from tests import golden_cases

#: Cases whose plan differs from the numpy code: all are the ``baseline`` cost on
#: pop-up instances, where a UAV waits for an ignition, so inserting a fire before
#: the wait leaves the completion time (the baseline's path cost) unchanged: a
#: marginal cost of 0 in exact arithmetic, +-1 ulp in floating point, and the
#: last bit of ``log1p`` decided the auction.
CHANGED_FROM_V0 = frozenset({"3x8/37/baseline", "5x10/13/baseline-state", "5x10/25/baseline",
                             "20x100/1/baseline-state"})


@pytest.fixture(scope="module")
def answers() -> dict:
    return {key: thunk() for key, thunk in golden_cases.cases()}


def test_golden_file_covers_the_issue_minimum() -> None:
    recorded = golden_cases.load()
    instances = {k.rsplit("/", 1)[0] for k in recorded if not k.startswith("mission/")}
    assert len(instances) >= 200
    assert any(k.endswith("-state") for k in recorded)
    assert any(k.endswith("-po") for k in recorded)
    assert sum(k.startswith("mission/") for k in recorded) == 12
    assert sum(k.startswith("mission-di/") for k in recorded) == golden_cases.N_MISSION_DI


def test_every_golden_case_is_unchanged(answers: dict) -> None:
    recorded = golden_cases.load()
    assert set(answers) == set(recorded), "the case list changed: rewrite the golden file"
    diffs = [f"{k}: got {answers[k]!r}, recorded {recorded[k]!r}"
             for k in answers if answers[k] != recorded[k]]
    assert not diffs, f"{len(diffs)} golden cases changed; first: " + "\n".join(diffs[:3])


def _close(a: object, b: object, key: str, where: str, out: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            out.append(f"{key}{where}: keys differ")
        for k in a:
            _close(a[k], b.get(k), key, f"{where}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{key}{where}: lengths differ")
        for k, (x, y) in enumerate(zip(a, b, strict=False)):
            _close(x, y, key, f"{where}[{k}]", out)
    elif isinstance(a, float) and isinstance(b, float):
        if not math.isclose(a, b, rel_tol=1e-11, abs_tol=1e-9):
            out.append(f"{key}{where}: {a!r} vs {b!r}")
    elif a != b:
        out.append(f"{key}{where}: {a!r} vs {b!r}")


def test_same_plans_as_the_numpy_code_before_the_kernels(answers: dict) -> None:
    v0 = golden_cases.load(golden_cases.DATA_V0)
    assert set(v0) == {k for k in answers if not k.startswith("mission-di/")}
    assert CHANGED_FROM_V0 <= set(answers)
    bad: list[str] = []
    for key, got in answers.items():
        if key not in v0:  # the D_i missions: recorded later, from the numpy OMS step
            continue
        if key in CHANGED_FROM_V0:
            assert got["routes"] != v0[key]["routes"] or got["iterations"] != \
                v0[key]["iterations"], f"{key} no longer differs: shrink CHANGED_FROM_V0"
            continue
        _close(got, v0[key], key, "", bad)
    assert not bad, f"{len(bad)} differences from the numpy code; first: " + "\n".join(bad[:5])
