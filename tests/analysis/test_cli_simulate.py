"""``creds simulate``: JSON metrics at top level, plot and animation files, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PIL import Image

from .cli_helpers import run_cli


def test_json_has_metrics_at_top_level_and_the_trace(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(["simulate", "lib:paper-example", "--planner", "edf",
                         "--observability", "partial", "--seed", "3", "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    for key in ("success", "completion_time", "quench_time", "fer", "n_replans", "iterations",
                "converged", "distance", "search_time", "failed_fire", "failed_time"):
        assert key in doc
    assert doc["planner"] == "edf" and doc["observability"] == "partial" and doc["seed"] == 3
    tr = doc["trace"]
    assert len(tr["times"]) == len(tr["positions"]) == len(tr["modes"]) == len(tr["radii"])
    assert set(m for row in tr["modes"] for m in row) <= {"idle", "search", "travel", "quench"}
    code2, out2, _ = run_cli(["simulate", "lib:paper-example", "--planner", "edf",
                           "--observability", "partial", "--seed", "3", "--json", "--no-trace"], capsys)
    doc2 = json.loads(out2)
    assert "trace" not in doc2
    doc.pop("trace")
    doc.pop("runtime_s")
    doc2.pop("runtime_s")
    for r in doc["replans"] + doc2["replans"]:
        r.pop("runtime_s")
    assert doc == doc2  # deterministic per seed


def test_plot_and_animation_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png, gif = tmp_path / "map.png", tmp_path / "run.gif"
    code, out, _ = run_cli(["simulate", "lib:paper-example", "--planner", "edf", "--observability",
                         "full", "--plot", str(png), "--animate", str(gif), "--frames", "4"], capsys)
    assert code == 0 and "paper-example" in out
    assert Image.open(png).size[0] > 100
    im = Image.open(gif)
    assert im.format == "GIF" and im.n_frames == 4


@pytest.mark.parametrize("args", [
    ["simulate", "lib:paper-example", "--observability", "sometimes"],
    ["simulate", "lib:paper-example", "--planner", "nope"],
    ["simulate", "lib:nope"],
    ["simulate", "/no/such/file.json"],
    ["simulate", "lib:paper-example", "--animate", "run.mp4"],
    ["simulate", "lib:paper-example", "--dt", "0"],
])
def test_bad_input_exits_2_without_traceback(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run_cli(args, capsys)
    assert code == 2
    assert "Traceback" not in err
    assert err.strip()
