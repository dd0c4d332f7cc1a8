"""Exact methods never return a plan worse than a registered heuristic's.

On ``lib:paper`` (the paper's settings, 5 UAVs x 15-25 fires), each exact
method is run through the registry with a short time limit, so that most
runs end without a proof; the plan returned must still be at least as good,
lexicographically (count, then area), as that of every registered heuristic
that ran as a start plan (on a loaded machine the last ones may be skipped
for want of time: the runner records that).
"""

from __future__ import annotations

import pytest

from analysis import registry
from instances.io import read_instance
from instances.library import ROOT

PAPER = sorted((ROOT / "paper").glob("*.json"))


def _key(res):
    return (-res.figures["mitigated"], res.figures["area"])


@pytest.mark.parametrize("method, every, limit", [("routes", 6, 1.5), ("cpsat", 20, 2.0),
                                                  ("milp", 20, 2.0)])
def test_exact_plan_not_worse_than_any_heuristic(method, every, limit):
    assert len(PAPER) == 60
    heuristics = registry.names("heuristic")
    assert {"creds", "greedy"} <= set(heuristics)
    for path in PAPER[::every]:
        inst = read_instance(path)
        res = registry.get(method)(inst, time_limit=limit)
        ran = res.info["runner"]["start_plans"]
        # the guarantee covers the heuristics that ran as start plans; one skipped for want
        # of time (they share four fifths of the limit, in order) is reported as such
        assert ran["greedy"].get("mitigated") is not None
        for h in heuristics:
            if "skipped" in ran.get(h, {}):
                continue
            ref = registry.get(h)(inst)
            assert _key(res) <= _key(ref), (path.name, method, h, _key(res), _key(ref))
