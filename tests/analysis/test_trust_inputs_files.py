"""``-o`` never overwrites an input, nor an existing file without ``--force``."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from analysis.cli import main
from instances import library
from tests.paths import EXAMPLE

from .cli_helpers import one_error_line


def test_solve_never_writes_over_its_instance(tmp_path: Path, capsys) -> None:
    # before: `creds solve inst.json -m edf -o inst.json` replaced the instance by the solution
    inst = tmp_path / "inst.json"
    shutil.copy(EXAMPLE, inst)
    before = inst.read_bytes()
    for extra in ([], ["--force"]):
        code = main(["solve", str(inst), "-m", "edf", "-o", str(inst), *extra])
        out, err = capsys.readouterr()
        assert code == 2 and out == "" and one_error_line(err), err
        assert "is the input" in err and str(inst) in err
        assert inst.read_bytes() == before
    # the same file by another name
    (tmp_path / "sub").mkdir()
    code = main(["solve", str(inst), "-m", "edf", "-o", str(tmp_path / "sub" / ".." / "inst.json")])
    assert code == 2 and inst.read_bytes() == before
    capsys.readouterr()


def test_solve_never_writes_over_a_library_instance(capsys) -> None:
    shipped = Path(library.path("paper-example"))
    before = shipped.read_bytes()
    code = main(["solve", "lib:paper-example", "-m", "edf", "-o", str(shipped), "--force"])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err) and "is the input lib:paper-example" in err
    assert shipped.read_bytes() == before


def test_solve_replaces_an_existing_file_only_with_force(tmp_path: Path, capsys) -> None:
    out_file = tmp_path / "sol.json"
    out_file.write_text("keep me")
    code = main(["solve", str(EXAMPLE), "-m", "edf", "-o", str(out_file)])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err) and "--force" in err and str(out_file) in err
    assert out_file.read_text() == "keep me"
    assert main(["solve", str(EXAMPLE), "-m", "edf", "-o", str(out_file), "--force"]) == 0
    assert json.loads(out_file.read_text())["format"] == "creds-solution/1"
    capsys.readouterr()


def test_simulate_plot_and_animation_replace_a_file_only_with_force(tmp_path: Path, capsys) -> None:
    png = tmp_path / "m.png"
    png.write_bytes(b"old")
    code = main(["simulate", str(EXAMPLE), "--planner", "edf", "--plot", str(png)])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err) and "--plot" in err and "--force" in err
    assert png.read_bytes() == b"old"
    gif = tmp_path / "m.gif"
    gif.write_bytes(b"old")
    code = main(["simulate", str(EXAMPLE), "--planner", "edf", "--animate", str(gif),
                 "--frames", "2"])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err) and "--animate" in err
    assert gif.read_bytes() == b"old"
    assert main(["simulate", str(EXAMPLE), "--planner", "edf", "--plot", str(png), "--force"]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    capsys.readouterr()
