"""analysis.stats: the exact McNemar test, against hand-computed values and scipy."""

from __future__ import annotations

import math

import pytest

from analysis.stats import discordant, mcnemar_exact, mcnemar_paired


def test_hand_computed_values():
    # b = 1, c = 7: n = 8, P(X <= 1) = (1 + 8) / 256, two-sided 18 / 256
    r = mcnemar_exact(1, 7)
    assert r.p_value == pytest.approx(18 / 256, rel=1e-15)
    assert (r.b, r.c, r.n) == (1, 7, 8)
    # b = 0, c = 5: 2 / 32
    assert mcnemar_exact(0, 5).p_value == pytest.approx(0.0625, rel=1e-15)
    # b = c = 3: 2 * 42 / 64 > 1 -> 1
    assert mcnemar_exact(3, 3).p_value == 1.0
    # no discordant pair: no evidence either way
    assert mcnemar_exact(0, 0).p_value == 1.0
    # symmetric in b and c
    assert mcnemar_exact(2, 9).p_value == mcnemar_exact(9, 2).p_value


def test_against_scipy_binomtest():
    stats = pytest.importorskip("scipy.stats")
    for b in range(0, 15):
        for c in range(0, 15):
            if b + c == 0:
                continue
            ref = stats.binomtest(b, b + c, 0.5, alternative="two-sided").pvalue
            assert math.isclose(mcnemar_exact(b, c).p_value, ref, rel_tol=1e-9, abs_tol=1e-12)


def test_paired_outcomes_and_validation():
    first = [True, True, False, False, True, False]
    second = [True, False, True, True, True, True]
    assert discordant(first, second) == (1, 3)
    assert mcnemar_paired(first, second) == mcnemar_exact(1, 3)
    with pytest.raises(ValueError, match="equal lengths"):
        discordant([True], [True, False])
    with pytest.raises(ValueError, match="non-negative"):
        mcnemar_exact(-1, 2)
    with pytest.raises(ValueError, match="non-negative"):
        mcnemar_exact(1.5, 2)  # type: ignore[arg-type]


def test_paired_table_of_the_study_pairs_missions_by_instance_and_seed():
    import pandas as pd

    from analysis.paper import paired_table

    rows = []
    # 6 missions: exchange succeeds on 4, creds on 2 of them (both on 2); one unpaired mission
    outcomes = [(True, True), (True, True), (True, False), (True, False), (False, False),
                (False, False)]
    for k, (ex, cr) in enumerate(outcomes):
        for m, ok in (("creds-exchange", ex), ("creds", cr)):
            rows.append({"instance_group": "heterogeneous-PO-25", "instance_hash": f"h{k}",
                         "seed": k, "method": m, "success": ok})
    rows.append({"instance_group": "heterogeneous-PO-25", "instance_hash": "h9", "seed": 9,
                 "method": "creds", "success": False})
    t = paired_table(pd.DataFrame(rows), "creds-exchange", "creds")
    assert len(t) == 1
    r = t.iloc[0]
    assert (r["pairs"], r["b"], r["c"]) == (6, 2, 0)
    assert r["p (exact McNemar)"] == mcnemar_exact(2, 0).p_value == 0.5
    assert r["creds-exchange success %"] == pytest.approx(400 / 6)
    assert r["creds success %"] == pytest.approx(200 / 6)
    assert paired_table(pd.DataFrame(rows[:1]), "creds-exchange", "creds").empty


def test_ceiling_table_reports_creds_exchange_beside_the_ceiling(tmp_path):
    import pandas as pd

    from analysis.campaign import run_campaign
    from analysis.ceiling import ceiling_table, ceiling_tasks
    from analysis.store import ResultsStore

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
