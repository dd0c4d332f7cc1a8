"""The optimal ceiling of the paper's study (``analysis.ceiling``), on a small run."""

from __future__ import annotations

import math

from analysis.campaign import run_campaign
from analysis.ceiling import ceiling_table, ceiling_tasks
from analysis.store import ResultsStore
from exact import enumeration
from instances import generators


def test_ceiling_table_from_a_small_study(tmp_path):
    tasks = ceiling_tasks(2, "routes", 30.0, fires=(6,), teams=("heterogeneous",),
                          spread_rate=0.09)
    assert len(tasks) == 2 * 3  # one exact run and two static plans per instance
    with ResultsStore(tmp_path / "c.db") as st:
        s = run_campaign(tasks, st, jobs=1)
        assert s.failed == 0
        df = st.dataframe()
    tab = ceiling_table(df)
    assert len(tab) == 1
    row = tab.iloc[0]
    assert row["instances"] == 2 and row["proven"] == 2
    # the ceiling is the enumeration oracle's success rate, and CREDS' gap is against it
    saved, gaps = 0, []
    for k in range(2):
        inst = generators.paper(6, "heterogeneous", run=k, spread_rate=0.09)
        ref = enumeration.solve(inst)
        saved += int(ref.figures["mitigated"] == inst.n_fires)
        c = df[(df["method"] == "creds") & (df["instance_hash"] == inst.content_hash)].iloc[0]
        if c["mitigated"] == ref.figures["mitigated"]:
            gaps.append((c["area"] - ref.figures["area"]) / ref.figures["area"])
    assert math.isclose(row["optimal success %"], 100.0 * saved / 2)
    assert row["creds gap n"] == len(gaps)
    if gaps:
        assert math.isclose(row["creds gap to optimum % (mean)"], 100.0 * sum(gaps) / len(gaps),
                            rel_tol=1e-6, abs_tol=1e-9)
    assert row["creds gap to optimum % (mean)"] >= -1e-9  # never below a proven optimum
