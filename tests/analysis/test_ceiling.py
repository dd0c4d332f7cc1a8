"""The optimal ceiling of the paper's study (``analysis.ceiling``), on a small run."""

from __future__ import annotations

import math

import pandas as pd
import pytest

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


def test_ceiling_table_reports_creds_exchange_beside_the_ceiling(tmp_path):
    tasks = ceiling_tasks(2, "routes", 30.0, fires=(6,), teams=("heterogeneous",),
                          spread_rate=0.09, static_methods=("creds", "baseline", "creds-exchange"))
    assert len(tasks) == 2 * 4
    with ResultsStore(tmp_path / "c.db") as st:
        assert run_campaign(tasks, st, jobs=1).failed == 0
        df = st.dataframe()
    missions = pd.DataFrame({"team": ["heterogeneous"] * 2, "obs": ["FO", "FO"],
                             "n_fires": [6, 6], "method": ["creds-exchange"] * 2,
                             "success": [1.0, 0.0]})
    row = ceiling_table(df, missions).iloc[0]
    assert row["creds-exchange gap n"] + row["creds-exchange worse count"] <= 2
    assert row["creds-exchange gap to optimum % (mean)"] >= -1e-9 or row["creds-exchange gap n"] == 0
    assert row["creds-exchange FO mission success %"] == 50.0
    assert row["creds-exchange FO below ceiling (pp)"] == pytest.approx(
        row["optimal success %"] - 50.0)
    # never worse than CREDS on the same static instance
    s = df[df["instance_group"] == "heterogeneous-static-6"]
    for h, g in s.groupby("instance_hash"):
        ex = g[g["method"] == "creds-exchange"].iloc[0]
        cr = g[g["method"] == "creds"].iloc[0]
        assert (-ex["mitigated"], ex["area"]) <= (-cr["mitigated"], cr["area"] + 1e-9), h
