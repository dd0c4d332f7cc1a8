"""Numeric fields of an instance bounded where the physics stays finite."""

from __future__ import annotations

import copy
import itertools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from analysis.cli import main
from instances import Instance, InstanceError, Plan, evaluate
from instances.instance import RANGES
from tests.paths import EXAMPLE as _EXAMPLE

from .cli_helpers import example_doc, one_error_line

EXAMPLE = str(_EXAMPLE)



def _set(doc: dict[str, Any], key: str, value: float) -> dict[str, Any]:
    doc = copy.deepcopy(doc)
    group, name = key.split(".")
    if group == "area":
        doc["area"][name] = value
    else:
        doc[group][0][name] = value
    return doc


def test_huge_quench_rate_is_refused_naming_the_field_and_range(tmp_path: Path, capsys) -> None:
    # before: quench_rate 1e308 was read, completion times were NaN and routes said "optimal"
    p = tmp_path / "huge.json"
    p.write_text(json.dumps(_set(example_doc(), "uavs.quench_rate", 1e308)))
    code = main(["solve", str(p), "-m", "edf"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert one_error_line(err)
    assert "uavs[0].quench_rate" in err and "[0.001, 1e+09] m^2/s" in err and "1e+308" in err


@pytest.mark.parametrize("key", sorted(RANGES))
def test_every_field_is_refused_just_outside_its_range(key: str) -> None:
    rng = RANGES[key]
    doc = example_doc()
    if key.startswith("area."):  # keep every position inside the area at its lower edge
        for item in (*doc["uavs"], *doc["fires"]):
            item["x"] = item["y"] = 0
    outside = [rng.hi * (1 + 1e-9)]
    if rng.lo > 0:
        outside.append(rng.lo * (1 - 1e-9))
    for value in outside:
        bad = _set(doc, key, value)
        with pytest.raises(InstanceError) as info:
            Instance.from_dict(bad, source="x.json")
        field = key.replace(".", "[0]." if not key.startswith("area.") else ".", 1)
        assert field in str(info.value) and rng.text() in str(info.value)
    for value in (rng.lo, rng.hi, *((0.0,) if rng.zero else ())):
        Instance.from_dict(_set(doc, key, value))


def _edge_instance(q: float, s: float, r0: float, v: float, t0: float, side: float,
                   n: int = 4) -> Instance:
    """``n`` fires along the diagonal of a square of side ``side``, two UAVs in opposite corners."""
    xy = np.linspace(0.0, side, n)
    return Instance(
        name="edge", width=side, height=side, uav_ids=("U1", "U2"),
        uav_xy=np.array([[0.0, 0.0], [side, side]]), speed=np.array([v, v]),
        quench_rate=np.array([q, q]), sensing_radius=np.array([0.0, RANGES["uavs.sensing_radius"].hi]),
        fire_ids=tuple(f"f{k}" for k in range(n)), fire_xy=np.stack([xy, xy], axis=1),
        radius=np.full(n, r0), spread_rate=np.array([s, 0.0, s, s][:n]),
        ignition_time=np.full(n, t0))


def _edges(key: str) -> tuple[float, ...]:
    rng = RANGES[key]
    return (rng.lo, rng.hi, 0.0) if rng.zero else (rng.lo, rng.hi)


@pytest.mark.parametrize(("q", "s"), list(itertools.product(_edges("uavs.quench_rate"),
                                                            _edges("fires.spread_rate"))))
def test_evaluator_figures_are_finite_at_the_edges_of_the_ranges(q: float, s: float) -> None:
    for r0, v, t0, side in itertools.product(_edges("fires.radius"), _edges("uavs.speed"),
                                             _edges("fires.ignition_time"), _edges("area.width")):
        inst = _edge_instance(q, s, r0, v, t0, side)
        assert np.all(~np.isnan(inst.deadlines))
        for routes in ([[0, 1, 2, 3], []], [[3, 1], [0, 2]], [[], [2, 1, 0, 3]]):
            ev = evaluate(inst, Plan(routes))
            for name, value in ev.figures().items():
                assert math.isfinite(float(value)), (name, value, q, s, r0, v, t0, side)
            for arr in (ev.fire_start, ev.fire_completion, ev.fire_area_start,
                        ev.fire_quench_time):
                done = ~np.isnan(ev.fire_start)
                assert np.all(np.isfinite(arr[done])), (q, s, r0, v, t0, side)


def test_instance_schema_carries_the_same_ranges() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    from instances import schemas

    v = jsonschema.Draft202012Validator(schemas.load("instance"))
    doc = example_doc()
    for item in (*doc["uavs"], *doc["fires"]):
        item["x"] = item["y"] = 0
    for key, rng in RANGES.items():
        good = [rng.lo, rng.hi, *((0,) if rng.zero else ())]
        bad = [rng.hi * (1 + 1e-9), *((rng.lo * (1 - 1e-9),) if rng.lo > 0 else ())]
        for value in good:
            assert not list(v.iter_errors(_set(doc, key, value))), (key, value)
        for value in bad:
            assert list(v.iter_errors(_set(doc, key, value))), (key, value)


@pytest.mark.parametrize(("key", "value", "words"), [
    ("fires.spread_rate", 0.0, "has no deadline (it does not spread)"),
    ("uavs.quench_rate", 1e9, "CP-SAT's integers cannot hold it"),
])
def test_cpsat_refuses_what_its_integers_cannot_hold(tmp_path: Path, capsys, key: str,
                                                     value: float, words: str) -> None:
    # before: an internal error (OverflowError: cannot convert float infinity to integer, or
    # ortools' Domain refusing a tick beyond 64 bits), exit 1, for an instance the reader accepts
    doc = _set(example_doc(), key, value)
    if key == "uavs.quench_rate":
        for f in doc["fires"]:
            f["spread_rate"] = 1e-6
    p = tmp_path / "i.json"
    p.write_text(json.dumps(doc))
    # no time limit: the backend always starts (with one, a first run's compile of the start
    # heuristics' kernels on a loaded machine can spend the budget before cpsat begins)
    code = main(["solve", str(p), "-m", "cpsat"])
    out, err = capsys.readouterr()
    assert code == 2 and one_error_line(err), err
    assert words in err and "use --method routes or milp" in err
    assert main(["solve", str(p), "-m", "routes", "--time-limit", "5", "--json"]) == 0
    capsys.readouterr()


@pytest.mark.parametrize("method", ["edf", "creds", "baseline", "greedy", "creds-exchange", "cbba"])
def test_heuristics_plan_with_finite_figures_at_the_edges_of_the_ranges(method: str) -> None:
    from analysis import registry

    fn = registry.get(method)
    for q, s, r0, v, t0, side in itertools.product(
            _edges("uavs.quench_rate"), _edges("fires.spread_rate"), _edges("fires.radius"),
            _edges("uavs.speed"), _edges("fires.ignition_time"), _edges("area.width")):
        res = fn(_edge_instance(q, s, r0, v, t0, side))
        for name, value in res.figures.items():
            assert math.isfinite(float(value)), (method, name, value, q, s, r0, v, t0, side)
