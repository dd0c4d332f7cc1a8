"""Methods as plug-ins: a package of one's own registers a method through the
``creds_toolkit.methods`` entry-point group, and every command sees it.

This is the worked example of docs/design.md ("Adding a method"): the test
writes a tiny installed package (a module plus its ``*.dist-info`` with an
``entry_points.txt``) into a temporary folder on ``sys.path``, exactly what
``pip install`` of a package declaring

    [project.entry-points."creds_toolkit.methods"]
    firstuav = "firstuav_plugin:solve"

leaves in ``site-packages``.
"""

from __future__ import annotations

import json
import textwrap
from collections.abc import Iterator
from pathlib import Path

import pytest

from analysis import registry
from instances.library import load

from .cli_helpers import run_cli

PLUGIN = textwrap.dedent('''
    """A toy method: every fire to the first UAV, by earliest deadline."""
    import time

    from instances import Plan, make_result


    def solve(instance, *, objective="area", time_limit=None, seed=0, state=None,
              observed=None, **options):
        """every fire to the first UAV, by earliest deadline (plug-in example)"""
        if options:
            raise ValueError(f"firstuav does not take option(s) {', '.join(options)}")
        started = time.perf_counter()
        m = instance.n_uavs
        locked = list(state.locked) if state is not None else [None] * m
        done = set(state.done) if state is not None else set()
        routes = [[j] if j is not None else [] for j in locked]  # a locked task stays first
        order = sorted(range(instance.n_fires), key=lambda j: instance.deadlines[0, j])
        routes[0] += [j for j in order if j not in done and j not in locked
                      and (observed is None or observed[0][j])]
        plan = Plan(routes)
        return make_result(instance, plan, "firstuav", "feasible", started=started,
                           objective=objective)
''')


def install_plugin(root: Path, name: str = "firstuav", value: str = "firstuav_plugin:solve",
                   module: str = "firstuav_plugin", source: str = PLUGIN) -> None:
    """Write ``module`` and a ``*.dist-info`` declaring it under ``root`` (a site dir)."""
    (root / f"{module}.py").write_text(source)
    info = root / f"{module.replace('_', '-')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {module.replace('_', '-')}\n"
                                   "Version: 0.1\n")
    (info / "entry_points.txt").write_text(f"[creds_toolkit.methods]\n{name} = {value}\n")


@pytest.fixture()
def site(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A temporary site folder on ``sys.path``; the registry re-reads entry points."""
    root = tmp_path / "site"
    root.mkdir()
    monkeypatch.syspath_prepend(str(root))
    registry.refresh()
    yield root
    registry.refresh()


def test_builtins_come_from_the_entry_point_group() -> None:
    from importlib.metadata import entry_points

    declared = {ep.name for ep in entry_points(group=registry.GROUP)}
    assert {"edf", "creds", "baseline", "greedy", "routes", "cpsat", "milp", "enumerate"} <= declared
    assert registry.names("exact") == ["milp", "cpsat", "routes", "enumerate"]
    assert registry.kind("creds") == "heuristic"


def test_plugin_method_through_creds_solve(site: Path, capsys) -> None:
    install_plugin(site)
    registry.refresh()
    assert "firstuav" in registry.names("heuristic")
    assert registry.spec("firstuav").origin == "firstuav-plugin"
    code, out, err = run_cli(["solve", "lib:paper-example", "--method", "firstuav", "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    inst = load("paper-example")
    assert doc["method"] == "firstuav"
    assert doc["status"] == "feasible"
    assert doc["routes"][inst.uav_ids[0]] and not any(doc["routes"][u] for u in inst.uav_ids[1:])
    # the evaluator scored it, as every method
    res = registry.get("firstuav")(inst)
    assert doc["objective"]["mitigated"] == res.figures["mitigated"]
    code, out, _ = run_cli(["methods"], capsys)
    assert code == 0
    assert any(line.startswith("firstuav") and "plug-in example" in line for line in out.splitlines())


def test_plugin_method_in_compare_and_simulate(site: Path, capsys) -> None:
    install_plugin(site)
    registry.refresh()
    code, out, err = run_cli(["compare", "lib:paper-example", "--methods", "edf,firstuav",
                              "--json"], capsys)
    assert code == 0, err
    assert "firstuav" in out
    code, out, err = run_cli(["simulate", "lib:paper-example", "--planner", "firstuav",
                              "--observability", "full", "--json", "--no-trace"], capsys)
    assert code == 0, err
    assert json.loads(out)["planner"] == "firstuav"


def test_plugin_that_fails_to_load_is_listed_not_fatal(site: Path, capsys) -> None:
    install_plugin(site, name="broken", value="no_such_module_xyz:solve", module="broken_plugin",
                   source="")
    registry.refresh()
    assert "broken" in registry.names()
    assert not registry.available("broken")
    assert "failed to load" in (registry.problem("broken") or "")
    code, _out, err = run_cli(["solve", "lib:paper-example", "--method", "broken"], capsys)
    assert code == 2 and err.startswith("creds: error:") and len(err.strip().splitlines()) == 1


def test_plugin_cannot_replace_a_builtin(site: Path) -> None:
    install_plugin(site, name="creds", module="shadow_plugin", value="shadow_plugin:solve")
    registry.refresh()
    assert registry.spec("creds").origin == "built-in"
    assert "built-in" in (registry.problem("creds") or "")
    assert registry.available("creds")
    with pytest.raises(ValueError, match="built-in"):
        registry.register("routes", lambda inst, **kw: None)


def test_register_in_process(capsys) -> None:
    from instances import Plan, make_result

    def nothing(instance, *, objective="area", time_limit=None, seed=0, state=None,
                observed=None, **options):
        return make_result(instance, Plan.empty(instance.n_uavs), "nothing", "feasible",
                           objective=objective)

    registry.register("nothing", nothing, description="plans nothing")
    try:
        code, out, err = run_cli(["solve", "lib:paper-example", "-m", "nothing", "--json"], capsys)
        assert code == 0, err
        assert json.loads(out)["objective"]["mitigated"] == 0
        assert registry.get("nothing").__name__ == "nothing"
    finally:
        registry.unregister("nothing")
    assert "nothing" not in registry.names()


def test_plugin_method_in_a_benchmark_on_worker_processes(site: Path, tmp_path: Path,
                                                          capsys) -> None:
    install_plugin(site)
    registry.refresh()
    db = tmp_path / "plug.db"
    code, _out, err = run_cli(["benchmark", "lib:paper-example", "--methods", "firstuav,edf",
                               "--seeds", "0-1", "--jobs", "2", "--db", str(db), "--no-progress"],
                              capsys)
    assert code == 0, err
    from analysis.store import ResultsStore

    with ResultsStore(db) as st:
        rows = [r for r in st.rows() if r["method"] == "firstuav"]
    assert len(rows) == 2 and all(r["status"] == "feasible" for r in rows)
