"""The shipped JSON Schemas of creds-instance/1 and creds-solution/1 against real documents."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

jsonschema = pytest.importorskip("jsonschema")

from analysis.cli import main  # noqa: E402
from instances import InputError, Instance, library, schemas  # noqa: E402
from tests.paths import EXAMPLE  # noqa: E402

LIB = Path(library.__file__).resolve().parent


def validator(name: str):
    schema = schemas.load(name)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def test_schemas_are_valid_and_printed(capsys) -> None:
    for name in schemas.FILES:
        validator(name)
        assert main(["schema", name]) == 0
        assert capsys.readouterr().out == schemas.text(name)


def test_every_shipped_instance_validates() -> None:
    v = validator("instance")
    files = sorted(LIB.rglob("*.json")) + [EXAMPLE]
    assert len(files) > 50
    for f in files:
        errors = list(v.iter_errors(json.loads(f.read_text())))
        assert not errors, f"{f.name}: {errors[0].message}"


@pytest.mark.parametrize("change", [
    lambda d: d.pop("uavs"),
    lambda d: d.update(uavs=[]),
    lambda d: d["uavs"][0].update(speed=0),
    lambda d: d["uavs"][0].update(speed="fast"),
    lambda d: d["fires"][0].update(radius=-1.0),
    lambda d: d["fires"][0].update(spread_rate=-0.1),
    lambda d: d["fires"][0].update(ignition_time=-5),
    lambda d: d["fires"][0].update(colour="red"),
    lambda d: d["fires"][0].update(id=""),
    lambda d: d.update(format="creds-instance/2"),
    lambda d: d["area"].pop("width"),
])
def test_schema_and_reader_refuse_the_same_bad_instances(change) -> None:
    doc = json.loads((EXAMPLE).read_text())
    bad = copy.deepcopy(doc)
    change(bad)
    assert list(validator("instance").iter_errors(bad))
    with pytest.raises(InputError):
        Instance.from_dict(bad)


@pytest.mark.parametrize("args", [
    ["-m", "edf"],
    ["-m", "creds", "--schedule"],
    ["-m", "routes", "--time-limit", "5", "--schedule"],
    ["-m", "enumerate", "--objective", "makespan"],
])
def test_creds_solve_json_validates(capsys, args: list[str]) -> None:
    assert main(["solve", "lib:paper-example", "--json", *args]) == 0
    doc = json.loads(capsys.readouterr().out)
    errors = list(validator("solution").iter_errors(doc))
    assert not errors, errors[0].message
    bad = dict(doc, status="weird")
    assert list(validator("solution").iter_errors(bad))
