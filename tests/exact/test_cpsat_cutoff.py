"""``cpsat``'s cutoff mode: the best start plan certified optimal, or not claimed so."""

from __future__ import annotations

import json

import pytest

from exact import cpsat, enumeration
from instances import Plan, Status, evaluate, library

TINY = sorted(p.stem for p in (library.ROOT / "tiny").glob("*.json"))


def _load(name):
    return library.load(f"tiny/{name}")


@pytest.mark.parametrize("name", TINY[::3])
def test_cutoff_mode_certifies_the_enumeration_optimum(name):
    inst = _load(name)
    ref = enumeration.solve(inst)
    res = cpsat.solve(inst, time_limit=20, start_plans=[ref.plan], cutoff=True)
    assert res.status == Status.OPTIMAL, res.info
    assert res.figures["mitigated"] == ref.figures["mitigated"]
    assert res.figures["area"] <= ref.figures["area"] + 1e-9  # never worse than the start
    assert res.bound["mitigated"] == ref.figures["mitigated"]
    assert ref.figures["area"] - res.bound["area"] <= 1e-3 * ref.figures["area"] + 1e-9
    assert res.bound["area"] <= ref.figures["area"] + 1e-9


def _worse_start(inst, ref):
    """A plan of the optimum's count at least 1 % worse: its routes with one fire moved."""
    opt = [list(r) for r in ref.plan.routes]
    best = None
    for i, r in enumerate(opt):
        for q in range(len(r)):
            for i2 in range(len(opt)):
                for q2 in range(len(opt[i2]) + 1):
                    alt = [list(x) for x in opt]
                    j = alt[i].pop(q)
                    alt[i2].insert(min(q2, len(alt[i2])), j)
                    ev = evaluate(inst, Plan([tuple(x) for x in alt]))
                    if (ev.mitigated == ref.figures["mitigated"]
                            and ev.area > 1.01 * ref.figures["area"]
                            and (best is None or ev.area < best[1])):
                        best = (Plan([tuple(x) for x in alt]), ev.area)
    return best


def test_cutoff_mode_never_certifies_a_worse_start():
    checked = 0
    for name in TINY:
        inst = _load(name)
        ref = enumeration.solve(inst)
        worse = _worse_start(inst, ref)
        if worse is None:
            continue
        plan, area = worse
        for opts in ({}, {"network": False}):
            res = cpsat.solve(inst, time_limit=20, start_plans=[plan], cutoff=True, **opts)
            # either it finds the better plans (and proves the optimum) or it claims nothing
            if res.status == Status.OPTIMAL:
                assert res.figures["area"] < area - 1e-9
                assert abs(res.figures["area"] - ref.figures["area"]) <= 1e-3 * ref.figures["area"]
            assert res.bound["area"] <= ref.figures["area"] + 1e-9
        checked += 1
        if checked == 4:
            break
    assert checked == 4


def test_cutoff_mode_at_no_time_reports_its_bound_not_a_claim():
    inst = _load(TINY[-1])
    ref = enumeration.solve(inst)
    worse = _worse_start(inst, ref)
    assert worse is not None
    res = cpsat.solve(inst, time_limit=0.05, start_plans=[worse[0]], cutoff=True)
    assert res.status in (Status.TIME_LIMIT, Status.FEASIBLE)
    assert res.figures["area"] <= worse[1] + 1e-9


def test_cutoff_option_reaches_the_backend_from_the_command_line(capsys):
    from analysis.cli import main

    code = main(["solve", f"lib:tiny/{TINY[0]}", "--method", "cpsat", "--time-limit", "20",
                 "--option", "cutoff=true", "--json"])
    assert code in (0, None)
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "optimal"
