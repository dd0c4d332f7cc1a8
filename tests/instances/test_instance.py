"""Instance data model: validation, immutability, JSON round trips, loader fuzzing."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from instances import Instance, InstanceError, read_instance, write_instance
from instances.generators import uniform
from tests.paths import EXAMPLE


def base_doc() -> dict[str, Any]:
    return json.loads((EXAMPLE).read_text())


def test_loads_paper_example() -> None:
    inst = read_instance(EXAMPLE)
    assert inst.n_uavs == 2 and inst.n_fires == 6
    assert inst.fire_ids == ("f1", "f2", "f3", "f4", "f5", "f6")
    assert inst.radius.tolist() == [5, 50, 15, 15, 10, 5]
    assert inst.deadlines.shape == (2, 6)


def test_arrays_are_read_only_and_replace_revalidates() -> None:
    inst = read_instance(EXAMPLE)
    with pytest.raises(ValueError):
        inst.speed[0] = 5.0
    with pytest.raises(AttributeError):
        inst.name = "x"  # type: ignore[misc]
    faster = inst.replace(speed=np.array([30.0, 16.0]))
    assert faster.speed[0] == 30.0 and inst.speed[0] == 26.0
    with pytest.raises(InstanceError, match=r"uavs\[1\]\.speed"):
        inst.replace(speed=np.array([30.0, 0.0]))


def test_json_round_trip_is_exact(tmp_path: Path) -> None:
    inst = uniform(3, 7, seed=11, spread_rate=(0.01, 0.2))
    p = write_instance(inst, tmp_path / "a.json")
    back = read_instance(p)
    assert back == inst
    for name in ("uav_xy", "speed", "quench_rate", "fire_xy", "radius", "spread_rate", "ignition_time"):
        assert np.array_equal(getattr(back, name), getattr(inst, name))
    p2 = write_instance(back, tmp_path / "b.json")
    assert p.read_bytes() == p2.read_bytes()
    assert back.content_hash == inst.content_hash
    assert inst.replace(name="other").content_hash == inst.content_hash


def test_ignition_time_defaults_to_zero() -> None:
    doc = base_doc()
    for f in doc["fires"]:
        f.pop("ignition_time")
    inst = Instance.from_dict(doc)
    assert np.all(inst.ignition_time == 0)


def test_zero_spread_rate_is_legal() -> None:
    doc = base_doc()
    doc["fires"][0]["spread_rate"] = 0
    inst = Instance.from_dict(doc)
    assert math.isinf(inst.deadlines[0, 0])


def _mutate(doc: dict[str, Any], path: list[Any], value: Any) -> dict[str, Any]:
    d = copy.deepcopy(doc)
    node: Any = d
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


_DELETE = object()

BAD_CASES = [
    (["format"], "creds-instance/9", "format"),
    (["format"], _DELETE, "format"),
    (["area"], _DELETE, "area"),
    (["area", "width"], -1, "area.width"),
    (["uavs"], [], "uavs"),
    (["uavs"], "many", "uavs"),
    (["uavs", 0, "speed"], 0, "uavs[0].speed"),
    (["uavs", 1, "speed"], -3, "uavs[1].speed"),
    (["uavs", 0, "quench_rate"], 0.0, "uavs[0].quench_rate"),
    (["uavs", 0, "quench_rate"], "fast", "uavs[0].quench_rate"),
    (["uavs", 0, "x"], None, "uavs[0].x"),
    (["uavs", 0, "x"], True, "uavs[0].x"),
    (["uavs", 0, "sensing_radius"], _DELETE, "uavs[0].sensing_radius"),
    (["uavs", 1, "id"], "U1", "uavs[1].id"),
    (["uavs", 1, "id"], 7, "uavs[1].id"),
    (["fires", 2, "radius"], -1, "fires[2].radius"),
    (["fires", 2, "radius"], float("nan"), "fires[2].radius"),
    (["fires", 2, "spread_rate"], float("inf"), "fires[2].spread_rate"),
    (["fires", 2, "spread_rate"], -0.1, "fires[2].spread_rate"),
    (["fires", 3, "id"], "f1", "fires[3].id"),
    (["fires", 3, "y"], [1, 2], "fires[3].y"),
    (["fires", 0, "ignition_time"], -5, "fires[0].ignition_time"),
    (["fires", 0], 5, "fires[0]"),
    (["fires", 0, "ignition"], 500, "fires[0].ignition"),
    (["uavs", 0, "speeed"], 20, "uavs[0].speeed"),
    (["area", "depth"], 5, "area.depth"),
    (["version"], 2, "version"),
    (["fires", 1, "x"], 5000, "fires[1].x"),
    (["uavs", 0, "y"], -3000, "uavs[0].y"),
]


@pytest.mark.parametrize(("path", "value", "field"), BAD_CASES)
def test_invalid_field_is_named(path: list[Any], value: Any, field: str) -> None:
    doc = _mutate(base_doc(), path, value)
    with pytest.raises(InstanceError) as info:
        Instance.from_dict(doc, source="bad.json")
    msg = str(info.value)
    assert msg.startswith("bad.json: ")
    assert field in msg
    assert "\n" not in msg


def test_numbers_in_messages_are_plain(tmp_path: Path) -> None:
    doc = _mutate(base_doc(), ["uavs", 0, "speed"], -1)
    with pytest.raises(InstanceError) as info:
        Instance.from_dict(doc, source="bad.json")
    assert str(info.value) == "bad.json: uavs[0].speed: must be positive, got -1.0"


def test_duplicate_json_keys_are_rejected(tmp_path: Path) -> None:
    text = (EXAMPLE).read_text().replace('"radius": 5,', '"radius": 5, "radius": 50,', 1)
    p = tmp_path / "dup.json"
    p.write_text(text)
    with pytest.raises(InstanceError, match="duplicate key 'radius'"):
        read_instance(p)


def test_malformed_json_and_missing_file(tmp_path: Path) -> None:
    p = tmp_path / "x.json"
    p.write_text('{"format": "creds-instance/1", "uavs": [')
    with pytest.raises(InstanceError, match=r"x\.json: malformed JSON at line 1"):
        read_instance(p)
    with pytest.raises(InstanceError, match="no such file"):
        read_instance(tmp_path / "missing.json")
    p.write_text("[1, 2]")
    with pytest.raises(InstanceError, match="top level must be a JSON object"):
        read_instance(p)


# ---------------------------------------------------------------- fuzzing
_values = st.one_of(
    st.none(), st.booleans(), st.integers(-10**30, 10**30), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5), st.lists(st.integers(), max_size=2), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for k, v in enumerate(doc):
            out += _paths(v, (*prefix, k))
    return out


_BASE = base_doc()
_ALL_PATHS = _paths(_BASE)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_documents_only_raise_validation_errors(data: st.DataObject) -> None:
    doc = copy.deepcopy(_BASE)
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(_ALL_PATHS))
        action = data.draw(st.sampled_from(["set", "delete", "dup"]))
        try:
            node: Any = doc
            for key in path[:-1]:
                node = node[key]
            if action == "delete":
                del node[path[-1]]
            elif action == "dup" and isinstance(node, list):
                node.append(copy.deepcopy(node[path[-1]]))
            else:
                node[path[-1]] = data.draw(_values)
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed this path
    try:
        inst = Instance.from_dict(doc, source="fuzz.json")
    except InstanceError as err:
        assert "\n" not in str(err) and str(err).startswith("fuzz.json")
    else:  # a mutation that happens to stay valid must give a valid instance
        assert inst.n_uavs >= 1
        assert np.all(inst.speed > 0) and np.all(inst.quench_rate > 0)
        assert np.all(np.isfinite(inst.fire_xy)) and np.all(inst.radius >= 0)


@settings(max_examples=150, deadline=None)
@given(text=st.text(max_size=60))
def test_arbitrary_text_never_crashes_the_loader(tmp_path_factory: pytest.TempPathFactory, text: str) -> None:
    p = tmp_path_factory.mktemp("fz") / "t.json"
    p.write_text(text)
    with pytest.raises(InstanceError):
        read_instance(p)
