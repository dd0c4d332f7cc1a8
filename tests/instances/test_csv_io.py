"""``instances.csv_io``: creds-instance/1 <-> CSV tables exactly, routes.csv, and bad tables refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from instances import InstanceError, SolutionError, read_instance
from instances.csv_io import (
    FIRES_FILE,
    INSTANCE_FILE,
    UAVS_FILE,
    read_instance_csv,
    read_routes_csv,
    write_instance_csv,
    write_routes_csv,
)
from instances.library import ROOT as LIBRARY

SHIPPED = sorted(LIBRARY.rglob("*.json"))


def test_every_shipped_instance_round_trips_to_the_same_bytes(tmp_path: Path) -> None:
    assert len(SHIPPED) > 100
    for k, path in enumerate(SHIPPED):
        inst = read_instance(path)
        folder = tmp_path / str(k)
        write_instance_csv(inst, folder)
        back = read_instance_csv(folder)
        assert back.to_json() == inst.to_json(), path
        assert back.content_hash == inst.content_hash


def test_awkward_ids_floats_and_meta_round_trip(tmp_path: Path) -> None:
    inst = read_instance(LIBRARY / "tiny" / "tiny-2x4-c1.json")
    odd = inst.replace(
        name='a "name", with commas\nand a newline',
        uav_ids=(" U1 ", "U,2"), fire_ids=('f"1', "f\n2", "3", "fé"),
        ignition_time=[0.0, 0.1 + 0.2, 1e-7, 123456.789],
        meta={"z": [1, 2.5, None], "a": {"nested": "ok, \"quoted\""}})
    write_instance_csv(odd, tmp_path)
    back = read_instance_csv(tmp_path)
    assert back.to_json() == odd.to_json()
    assert back.ignition_time[1] == 0.1 + 0.2


def test_missing_ignition_time_is_zero_as_in_json(tmp_path: Path) -> None:
    inst = read_instance(LIBRARY / "paper-example.json")
    write_instance_csv(inst, tmp_path)
    fires = tmp_path / FIRES_FILE
    lines = fires.read_text().splitlines()
    fires.write_text("\n".join(line.rsplit(",", 1)[0] for line in lines) + "\n")
    assert read_instance_csv(tmp_path).to_json() == inst.to_json()


@pytest.mark.parametrize("file,edit,words", [
    (UAVS_FILE, lambda t: t.replace("U1,200", "U1,abc"), ["uavs.csv", "line 2, column x", "abc"]),
    (FIRES_FILE, lambda t: t.replace("spread_rate", "spread"), ["fires.csv", "unknown column"]),
    (FIRES_FILE, lambda t: t.replace("f1,100,400,5,", "f1,100,400,"), ["fires.csv", "line 2", "5 cells"]),
    (UAVS_FILE, lambda t: t.replace(",sensing_radius", "").replace(",300", ""),
     ["uavs.csv", "missing column 'sensing_radius'"]),
    (INSTANCE_FILE, lambda t: t.replace("creds-instance/1", "creds-instance/9"),
     ["instance.csv", "unknown format"]),
    (INSTANCE_FILE, lambda t: t.rstrip("\n") + "x\n", ["instance.csv", "meta is not JSON"]),
    (FIRES_FILE, lambda t: t.replace("f1,100,400,5", "f1,100,400,-5"),
     ["fires[0].radius", "non-negative"]),
    (FIRES_FILE, lambda t: t.replace("f1,100,400,5", "f1,100,400,nan"), ["fires[0].radius"]),
    (UAVS_FILE, lambda t: t.replace("U2,", "U1,"), ["duplicate id"]),
    (FIRES_FILE, lambda t: "", ["fires.csv", "empty"]),
])
def test_bad_tables_are_refused_in_one_line(tmp_path: Path, file: str, edit, words) -> None:  # type: ignore[no-untyped-def]
    write_instance_csv(read_instance(LIBRARY / "paper-example.json"), tmp_path)
    p = tmp_path / file
    p.write_text(edit(p.read_text()))
    with pytest.raises(InstanceError) as err:
        read_instance_csv(tmp_path)
    msg = str(err.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_a_missing_file_or_folder_is_named(tmp_path: Path) -> None:
    with pytest.raises(InstanceError, match="no such folder"):
        read_instance_csv(tmp_path / "nope")
    write_instance_csv(read_instance(LIBRARY / "paper-example.json"), tmp_path)
    (tmp_path / UAVS_FILE).unlink()
    with pytest.raises(InstanceError, match="uavs.csv: no such file"):
        read_instance_csv(tmp_path)


def test_routes_round_trip_and_bad_routes(tmp_path: Path) -> None:
    routes = {"U1": ["f3", "f1"], "U,2": ['f"2'], "U3": []}
    path = write_routes_csv(routes, tmp_path)
    assert path.read_text().splitlines()[:3] == ["uav,position,fire", "U1,1,f3", "U1,2,f1"]
    assert read_routes_csv(path) == {"U1": ["f3", "f1"], "U,2": ['f"2']}
    with pytest.raises(SolutionError, match="appears twice"):
        write_routes_csv({"U1": ["f1"], "U2": ["f1"]}, tmp_path)
    path.write_text("uav,position,fire\nU1,2,f3\n")
    with pytest.raises(SolutionError, match="must be 1 to 1"):
        read_routes_csv(path)
    path.write_text("uav,position,fire\nU1,first,f3\n")
    with pytest.raises(SolutionError, match="line 2, column position"):
        read_routes_csv(path)
