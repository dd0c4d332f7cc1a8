"""Method options declared in one place, checked up front and listed; tolerance options bounded."""

from __future__ import annotations

import inspect
import json
import re
from pathlib import Path

import pytest

from analysis import options as declared
from analysis import registry
from analysis.cli import main
from analysis.cli.common import probe_instance
from tests.paths import EXAMPLE as _EXAMPLE

from .cli_helpers import one_error_line

EXAMPLE = str(_EXAMPLE)



def _known_by_the_method(method: str) -> list[str]:
    """The option names the method itself accepts (from its own refusal of an unknown one)."""
    fn = registry.backend(method)
    with pytest.raises(ValueError) as info:
        fn(probe_instance(), time_limit=1.0, seed=0, no_such_option=1)
    msg = str(info.value)
    if "takes no options" in msg:
        return []
    listed = re.search(r"(?:known|valid): (.*)$", msg)
    assert listed, msg
    return [x.strip() for x in listed.group(1).split(",") if x.strip() != "none"]


@pytest.mark.parametrize("method", [s.name for s in registry.BUILTINS])
def test_every_option_of_every_builtin_method_is_declared(method: str) -> None:
    decl = declared.declared(method)
    assert decl is not None, method
    assert sorted(o.name for o in decl) == sorted(_known_by_the_method(method))
    for o in decl:
        assert o.type in declared.TYPES and o.help and "\n" not in o.help
        if o.default is not None and o.type not in ("list",):
            o.check(o.default)  # the declared default is a valid value


def test_declared_defaults_and_choices_are_the_modules() -> None:
    from creds import cbba, comm, costs, exchange, planner
    from exact import branch_price, cpsat, enumeration, milp, routes

    by = {m: {o.name: o for o in declared.declared(m) or ()} for m in declared.DECLARED}
    assert by["creds"]["cost"].choices == tuple(costs.COSTS)
    assert by["creds"]["graph"].choices == comm.GRAPH_NAMES
    assert by["creds-exchange"]["moves"].choices == exchange.MOVES
    sig = inspect.signature(planner.plan_creds).parameters
    for key in ("cost", "rules", "w1", "w2", "max_iter", "bundle", "max_bundle", "comm_range"):
        assert by["creds"][key].default == sig[key].default, key
    sig = inspect.signature(cbba.plan_cbba).parameters
    for key in ("discount", "w1", "max_iter", "max_bundle", "comm_range"):
        assert by["cbba"][key].default == sig[key].default, key
    assert by["creds-exchange"]["max_rounds"].default == exchange.MAX_ROUNDS
    assert by["creds-exchange"]["pair_exact"].default == exchange.PAIR_EXACT
    assert by["creds-exchange"]["pair_partners"].default == exchange.PAIR_PARTNERS
    assert by["cpsat"]["resolution"].default == cpsat.RESOLUTION
    assert by["cpsat"]["network_resolution"].default == cpsat.NETWORK_RESOLUTION
    assert by["cpsat"]["network_max_arcs"].default == cpsat.NETWORK_MAX_ARCS
    assert by["cpsat"]["network_guess"].default == cpsat.NETWORK_GUESS
    assert tuple(by["cpsat"]["network_margins"].default) == cpsat.NETWORK_MARGINS
    assert by["cpsat"]["linearization_level"].default == cpsat.LINEARIZATION
    assert by["milp"]["network_resolution"].default == milp.NETWORK_RESOLUTION
    assert by["milp"]["network_max_arcs"].default == milp.NETWORK_MAX_ARCS
    assert by["milp"]["network_guess"].default == milp.NETWORK_GUESS
    assert by["routes"]["max_labels"].default == routes.MAX_LABELS
    assert by["routes"]["max_columns"].default == branch_price.MAX_COLUMNS
    assert by["enumerate"]["max_fires"].default == enumeration.MAX_FIRES


@pytest.mark.parametrize(("method", "item", "words"), [
    ("creds", "graph=star", "one of complete, line, ring"),
    ("cbba", "graph=3", "one of complete, line, ring"),
    ("cpsat", "workers=-3", "1..256"),
    ("cpsat", "tolerance=nan", "[0, 0.01]"),
    ("cpsat", "tolerance=1e9", "[0, 0.01]"),
    ("cpsat", "network_margins=[0.1]", "two numbers"),
    ("routes", "max_labels=-1", "integer in 1.."),
    ("milp", "max_rounds=-1", "integer in 0.."),
    ("milp", "max_rounds=2.5", "integer in 0.."),
    ("enumerate", "max_fires=true", "integer in 0..16"),
    ("creds-exchange", "moves=insert,teleport", "comma-separated"),
    ("greedy", "cost=cheapest", "one of dpmc"),
    ("creds", "foo=1", "does not take option(s) foo"),
])
def test_bad_option_values_are_refused_up_front(capsys, method: str, item: str, words: str) -> None:
    # before: accepted unchecked (cpsat tolerance=1e9 said "optimal" at 3x the bound), or an
    # internal error (graph=line)
    code = main(["solve", EXAMPLE, "-m", method, "--option", item])
    out, err = capsys.readouterr()
    assert code == 2 and out == "", err
    assert one_error_line(err), err
    assert f"--option {item}: " in err and words in err


def test_benchmark_refuses_a_bad_option_before_any_run(tmp_path: Path, capsys) -> None:
    # before: `benchmark` stored a failed run per instance and seed for graph=line
    db = tmp_path / "b.db"
    code = main(["benchmark", EXAMPLE, "--methods", "creds", "--option", "creds.graph=star",
                 "--db", str(db)])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err) and "graph=star" in err
    assert not db.exists()


@pytest.mark.parametrize("method", ["creds", "cbba", "creds-exchange"])
def test_graph_by_name_plans(capsys, method: str) -> None:
    # before: --option graph=line crashed with an internal error in every run
    code = main(["solve", EXAMPLE, "-m", method, "--option", "graph=line", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(out)
    assert doc["objective"]["mitigated"] >= 1
    info = doc["info"]["exchange"] if method == "creds-exchange" else doc["info"]
    assert info["graph"] == "line"


def test_graph_complete_plans_exactly_as_the_default(capsys) -> None:
    assert main(["solve", EXAMPLE, "-m", "creds", "--json"]) == 0
    default = json.loads(capsys.readouterr().out)
    assert main(["solve", EXAMPLE, "-m", "creds", "--option", "graph=complete", "--json"]) == 0
    named = json.loads(capsys.readouterr().out)
    assert named["routes"] == default["routes"] and named["objective"] == default["objective"]


def test_methods_lists_the_options(capsys) -> None:
    assert main(["methods", "--options"]) == 0
    out = capsys.readouterr().out
    for method, decl in declared.DECLARED.items():
        assert method in out
        for o in decl:
            assert re.search(rf"^    {re.escape(o.name)} .*default ", out, re.M), o.name
    assert "tolerance" in out and "[0, 0.01]" in out
