"""``exact.milp_export`` and ``exact.milp_import``: milp's model in a file, and a solver's values back."""

from __future__ import annotations

from pathlib import Path

import pytest

from exact import enumeration
from exact.milp_export import NotExportable, build, column_names, model_for, write
from exact.milp_import import ValuesError, plan_from_values, read_values
from instances import Instance, evaluate, objectives, read_instance
from instances.library import ROOT as LIBRARY

TINY = LIBRARY / "tiny"


def _solve_file(path: Path) -> tuple[dict[str, float], float]:
    """HiGHS on the file alone (zero gap): the values by column name, and the objective."""
    import highspy

    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("mip_rel_gap", 0.0)
    assert h.readModel(str(path)) == highspy.HighsStatus.kOk
    h.run()
    assert h.getModelStatus() == highspy.HighsModelStatus.kOptimal
    names = h.getLp().col_names_
    return dict(zip(names, h.getSolution().col_value, strict=True)), h.getInfo().objective_function_value


def _odd_ids() -> Instance:
    """tiny-2x4-c1 with ids that are not plain names: separators, spaces, quotes, accents."""
    inst = read_instance(TINY / "tiny-2x4-c1.json")
    return inst.replace(uav_ids=("U-1", "U_1 b"), fire_ids=("f.1", "f_1", 'f"3', "fé"))


def test_names_are_distinct_plain_and_name_the_ids() -> None:
    model = model_for(_odd_ids())
    names = column_names(model)
    assert len(set(names)) == len(names) == model.nb + model.nc
    assert all(n and all(c.isascii() and (c.isalnum() or c in "_.") for c in n) for n in names)
    assert "assign_U.2d1_f.2e1" in names and "next_U.5f1.20b_f.5f1_f.c3.a9" in names
    assert "first_U.2d1_f.223" in names and "area_f.c3.a9" in names and "makespan" in names


@pytest.mark.parametrize("suffix", [".mps", ".lp"])
def test_odd_ids_survive_both_formats(suffix: str, tmp_path: Path) -> None:
    inst = _odd_ids()
    path = tmp_path / f"m{suffix}"
    write(build(inst), path)
    values, _ = _solve_file(path)
    plan = plan_from_values(inst, values)
    ref = enumeration.solve(inst)
    ev = evaluate(inst, plan)
    assert ev.mitigated == ref.figures["mitigated"]
    assert ev.area == pytest.approx(ref.figures["area"], rel=1e-6)


@pytest.mark.parametrize("objective", ["sum_start", "makespan"])
def test_other_figures_reach_the_enumeration_optimum(objective: str, tmp_path: Path) -> None:
    inst = read_instance(TINY / "tiny-2x5-c3.json")  # not every fire can be saved: 4 of 5
    export = build(inst, objective)
    assert export.tight and export.objective == objective
    path = tmp_path / "m.mps"
    write(export, path)
    values, value = _solve_file(path)
    ev = evaluate(inst, plan_from_values(inst, values))
    ref = enumeration.solve(inst, objective=objective)
    assert ev.mitigated == ref.figures["mitigated"] < inst.n_fires
    assert ev.figures()[objective] == pytest.approx(ref.figures[objective], rel=1e-6)
    # the offset W K makes the objective the figure at the optimum, even with fires missed
    assert value == pytest.approx(ref.figures[objective], rel=1e-6)
    assert export.weight > ref.figures[objective]


def test_a_loop_stopped_early_is_not_called_tight() -> None:
    inst = read_instance(TINY / "tiny-2x4-u4.json")  # needs more than one solve
    first = build(inst, rounds=1)
    assert not first.tight and first.stopped == "rounds" and first.solves == 1
    full = build(inst)
    assert full.tight and full.stopped == "converged" and full.solves > 1
    none = build(inst, rounds=0)
    assert not none.tight and none.stopped == "not run" and none.plan is None


def test_a_fire_without_deadline_cannot_be_exported() -> None:
    inst = read_instance(TINY / "tiny-2x4-c1.json")
    still = inst.replace(spread_rate=[0.0, *inst.spread_rate[1:]])
    with pytest.raises(NotExportable, match="'f1' does not spread"):
        build(still)


def test_an_objective_the_model_does_not_hold_is_refused() -> None:
    toy = objectives.register(objectives.Objective(
        "toy_export_completion", "s", "summed completions",
        lambda start, area, completion: completion))
    try:
        with pytest.raises(ValueError, match="cannot model the objective"):
            model_for(read_instance(TINY / "tiny-2x4-c1.json"), toy.name)
    finally:
        objectives.unregister(toy.name)


def test_highs_sparse_and_raw_solution_files_read_alike(tmp_path: Path) -> None:
    import highspy

    inst = read_instance(TINY / "tiny-2x4-c3.json")
    path = tmp_path / "m.mps"
    write(build(inst), path)
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.readModel(str(path))
    h.run()
    h.writeSolution(str(tmp_path / "raw.txt"), 0)
    h.writeSolution(str(tmp_path / "sparse.txt"), 4)
    raw, fmt = read_values(tmp_path / "raw.txt")
    sparse, fmt2 = read_values(tmp_path / "sparse.txt")
    assert fmt == fmt2 == "highs"
    assert {k: v for k, v in raw.items() if v != 0} == sparse
    assert plan_from_values(inst, raw) == plan_from_values(inst, sparse)


def test_values_that_break_the_routes_are_refused() -> None:
    inst = read_instance(TINY / "tiny-2x4-c1.json")
    # assigned, but no arc enters the fire: the flow rows say so
    with pytest.raises(ValuesError, match="violate row"):
        plan_from_values(inst, {"assign_U1_f1": 1.0, "start_U1_f1": 100.0})
    # a route, but its start is left at 0, before the UAV can arrive
    with pytest.raises(ValuesError, match="violate"):
        plan_from_values(inst, {"assign_U1_f1": 1.0, "first_U1_f1": 1.0, "last_U1_f1": 1.0})
    # the same route with its start: accepted
    prep = model_for(inst).prep
    start = float(prep.earliest[0, 0])
    quench = float(prep.quench(0, 0, start))
    plan = plan_from_values(inst, {"assign_U1_f1": 1.0, "first_U1_f1": 1.0, "last_U1_f1": 1.0,
                                   "start_U1_f1": start, "quench_U1_f1": quench,
                                   "area_f1": float(prep.area(0, start)),
                                   "makespan": start + quench})
    assert plan.routes == ((0,), ())
    with pytest.raises(ValuesError, match="given twice"):
        read_values_text("x 1\nx 0\n")


def read_values_text(text: str) -> dict[str, float]:
    """:func:`read_values` of a ``.sol`` text."""
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".sol", delete=False) as fh:
        fh.write(text)
    try:
        return read_values(fh.name)[0]
    finally:
        Path(fh.name).unlink()
