"""``milp``'s ``solver`` option: any installed MIP solver by name, a bad name refused in one line."""

from __future__ import annotations

import math

import pytest

from exact import enumeration, milp
from exact.milp_solvers import DEFAULT_SOLVER, check_solver, installed_mip_solvers
from instances import Status, evaluate, generators
from tests.analysis.cli_helpers import one_line_error, run_cli
from tests.exact.test_conformance import LATE


def test_highs_is_installed_and_the_default():
    assert DEFAULT_SOLVER == "HIGHS" and "HIGHS" in installed_mip_solvers()
    assert check_solver("highs") == "HIGHS"
    assert milp.MilpOptions.from_mapping({"solver": "HiGHS"}).solver == "HIGHS"


@pytest.mark.parametrize("name", ["NOPE", "CLARABEL", ""])
def test_a_bad_or_not_mip_solver_is_refused_naming_the_installed_ones(name):
    # CLARABEL is installed with cvxpy but cannot solve a MIP
    inst = generators.uniform(1, 3, 0)
    with pytest.raises(ValueError, match="installed: .*HIGHS") as err:
        milp.solve(inst, solver=name)
    assert "\n" not in str(err.value)


def test_the_cli_exits_2_on_a_bad_solver(capsys):
    code, _, err = run_cli(["solve", "lib:tiny/tiny-2x4-u0", "--method", "milp", "--option",
                            "solver=NOPE", "--time-limit", "120"], capsys)
    assert code == 2
    one_line_error(err, "NOPE", "HIGHS")


def test_highs_by_name_is_the_default_run():
    name, inst, mask = LATE[4]
    a = milp.solve(inst, observed=mask, time_limit=30)
    b = milp.solve(inst, observed=mask, time_limit=30, solver="highs")
    assert a.status == b.status == Status.OPTIMAL
    assert a.plan == b.plan and a.bound == b.bound, name


@pytest.mark.skipif("SCIPY" not in installed_mip_solvers(), reason="SciPy's milp not installed")
@pytest.mark.parametrize("objective", ["area", "sum_start"])
def test_another_solver_reaches_and_proves_the_optimum(objective):
    # SciPy's milp through cvxpy: a solver other than the HiGHS wrapper, with its own time
    # limit, zero gap and bound read from cvxpy's solver_stats
    for name, inst, mask in LATE[:6]:
        ref = enumeration.solve(inst, objective=objective, observed=mask)
        res = milp.solve(inst, objective=objective, observed=mask, time_limit=30, solver="scipy")
        assert evaluate(inst, res.plan).figures() == res.figures
        assert res.figures["mitigated"] == ref.figures["mitigated"], name
        opt = ref.figures[objective]
        assert math.isclose(res.figures[objective], opt, rel_tol=1e-6, abs_tol=1e-6), name
        assert res.bound[objective] <= opt * (1 + 1e-6) + 1e-6, name
        assert res.status == Status.OPTIMAL, (name, res.info)
