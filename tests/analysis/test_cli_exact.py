"""``creds solve --method <exact backend> --json`` prints an honest status and bound."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from analysis.cli.solve import command


@pytest.mark.parametrize("method", ["routes", "milp", "cpsat", "enumerate"])
def test_solve_json_status_and_bound(method):
    res = CliRunner().invoke(command, ["lib:paper-example", "--method", method,
                                       "--time-limit", "30", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)  # exactly one JSON object: no solver banner on stdout
    assert doc["status"] == "optimal"
    assert doc["bound"]["mitigated"] == doc["objective"]["mitigated"] == 6
    assert doc["bound"]["area"] <= doc["objective"]["area"] * (1 + 1e-9)
    assert doc["bound"]["count_proven"] is True


def test_routes_and_enumerate_agree_on_the_paper_example():
    out = {}
    for method in ("routes", "enumerate"):
        res = CliRunner().invoke(command, ["lib:paper-example", "--method", method, "--json"])
        out[method] = json.loads(res.output)["objective"]["area"]
    assert abs(out["routes"] - out["enumerate"]) <= 1e-6 * out["enumerate"]
