"""The one gap definition: relative to the reference, the same in every place that prints one."""

from __future__ import annotations

import math
import time

import pytest

from instances import Plan, generators, objectives


def test_rel_gap_is_relative_to_the_reference() -> None:
    assert objectives.rel_gap(150.0, 100.0) == pytest.approx(0.5)  # not 50/150
    assert objectives.rel_gap(0.0, 0.0) == 0.0 and math.isinf(objectives.rel_gap(1.0, 0.0))
    g = objectives.gap({"mitigated": 3, "area": 150.0}, {"mitigated": 3, "area": 100.0})
    assert g == {"missed_extra": 0.0, "rel": pytest.approx(0.5)}


def test_exact_info_gap_rel_divides_by_the_bound() -> None:
    """``info["gap_rel"]`` of an exact result is (figure - bound) / bound, as in reports."""
    from exact.bounds import finish
    from exact.problem import prepare

    inst = generators.uniform(2, 4, seed=3, spread_rate=0.1)
    prep = prepare(inst, "area")
    plan = Plan(((0, 1), (2, 3)))
    probe = finish(prep, plan, "probe", started=time.perf_counter(), count_ub=inst.n_fires,
                   fig_lb=None, optimal_claim=False, timed_out=True)
    fig = probe.evaluation.area
    res = finish(prep, plan, "probe", started=time.perf_counter(), count_ub=inst.n_fires,
                 fig_lb=fig / 2.0, optimal_claim=False, timed_out=True)
    lb = res.bound["area"]
    assert lb == pytest.approx(max(fig / 2.0, lb))
    assert res.info["gap_rel"] == pytest.approx((fig - lb) / lb)
    assert res.info["gap_rel"] == pytest.approx(objectives.rel_gap(fig, lb))


def test_compare_gap_is_stable_against_a_reference_and_bound_gaps_are_labelled(
        tmp_path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """Two calls whose time-limited exact run proves different bounds: same gap to the optimum."""
    from analysis import reference
    from analysis.campaign import make_task, run_task
    from analysis.cli import compare as cmp
    from analysis.cli import main
    from instances import write_instance

    inst = generators.uniform(2, 4, seed=3, spread_rate=0.1)
    path = write_instance(inst, tmp_path / "i.json")
    edf = run_task(make_task(inst, "edf"))
    bound_share = iter([0.2, 0.6])  # the exact run's bound differs from call to call

    def fake_run_task(task):  # type: ignore[no-untyped-def]
        if task.method == "edf":
            return dict(edf, run_key=task.key)
        share = next(bound_share)
        return dict(edf, run_key=task.key, method=task.method, method_kind="exact",
                    status="time_limit", bound={"mitigated": edf["mitigated"], "area": share * edf["area"]},
                    bound_mitigated=edf["mitigated"], bound_value=share * edf["area"])

    monkeypatch.setattr(cmp, "run_task", fake_run_task)
    monkeypatch.setattr(cmp, "build_tasks", lambda insts, methods, seeds, **kw: [
        make_task(i, m, **{k: v for k, v in kw.items() if k != "observability"},
                  observability=kw["observability"][0]) for i, _ in insts for m in methods])
    assert main(["compare", str(path), "--methods", "edf,routes"]) == 0
    out = capsys.readouterr().out
    assert "to best-known (>=)" in out and "to bound (<=)" in out and "gap to optimum" not in out
    assert "+400.00%" in out  # edf against the bound at 20 % of its area, labelled as a bound gap
    opt = 0.9 * float(edf["area"])
    ref = reference.write(reference.ReferenceSet([reference.Reference(
        name=inst.name, hash=inst.content_hash, best_mitigated=int(edf["mitigated"]),
        best_value=opt, proven=True, best_method="oracle")]), tmp_path / "ref.csv")
    gaps = []
    bound_share = iter([0.2, 0.6])
    for _ in range(2):
        df = cmp.compare_rows([str(path)], ["edf", "routes"], references=reference.read(ref))
        gaps.append(df.set_index("method").loc["edf", ["ref", "gap_rel", "gap_opt_rel", "gap_bound_rel"]])
    for g in gaps:
        assert g["ref"] == "optimum" and g["gap_rel"] == pytest.approx(1 / 0.9 - 1)
        assert g["gap_opt_rel"] == g["gap_rel"] and math.isnan(g["gap_bound_rel"])
