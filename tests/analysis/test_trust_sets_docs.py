"""Help texts that tell the truth, and --frames refused above its cap."""

from __future__ import annotations

from pathlib import Path

from .cli_helpers import run_cli


def test_schema_help_recommends_a_current_validator(capsys) -> None:
    code, out, _ = run_cli(["schema", "--help"], capsys)
    assert code == 0
    assert "python -m jsonschema" not in out  # deprecated, and not in the base install
    assert "check-jsonschema --schemafile" in out


def test_paper_help_states_the_defaults_in_words(capsys) -> None:
    code, out, _ = run_cli(["paper", "--help"], capsys)
    assert code == 0
    flat = " ".join(out.split())
    assert "// 10" not in flat and "3 --runs" not in flat and "2 --runs" not in flat
    assert "3/10 of --runs" in flat and "2/10 of --runs" in flat
    assert "have a worker" in flat  # --scheduler says what it checks


def test_frames_above_the_cap_are_refused(tmp_path: Path, capsys) -> None:
    from analysis.plots.animate_mission import MAX_FRAMES

    gif = tmp_path / "run.gif"
    code, out, err = run_cli(["simulate", "lib:paper-example", "--planner", "edf", "--animate",
                              str(gif), "--frames", "100000000"], capsys)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("creds: error: ") and "--frames" in err
    # refused up front by the option's range (click writes the cap without separators)
    assert (f"{MAX_FRAMES:,}" in err or f"{MAX_FRAMES}" in err) and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
