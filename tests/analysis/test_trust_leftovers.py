"""Duplicate content in a set named, --frames refused up front, --export never replaces a file
without --force."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

from analysis.cli import main
from instances.library import path as lib_path


def _one_line(err: str) -> bool:
    return err.count("\n") == 1 and "Traceback" not in err


def test_duplicate_content_in_a_folder_names_both_files(tmp_path: Path, capsys) -> None:
    d = tmp_path / "D"
    d.mkdir()
    src = lib_path("paper-example")
    shutil.copy(src, d / "a.json")
    doc = json.loads(Path(src).read_text(encoding="utf-8"))
    doc["name"] = "the-same-fires"  # another name, the same content (names are not content)
    (d / "b.json").write_text(json.dumps(doc), encoding="utf-8")
    code = main(["benchmark", str(d), "--methods", "edf", "--db", str(tmp_path / "x.db")])
    err = capsys.readouterr().err
    assert code == 2 and _one_line(err), err
    assert "same content" in err and "paper-example" in err and "the-same-fires" in err
    assert not (tmp_path / "x.db").exists()


def test_frames_beyond_the_cap_are_refused_before_the_mission(tmp_path: Path, capsys,
                                                               monkeypatch) -> None:
    import analysis.cli.simulate as sim

    def no_mission(*args: object, **kwargs: object) -> None:
        raise AssertionError("the mission ran before --frames was checked")

    monkeypatch.setattr(sim, "simulate", no_mission)
    t = time.perf_counter()
    code = main(["simulate", "lib:paper-example", "-p", "edf", "--animate",
                 str(tmp_path / "a.gif"), "--frames", "100000000"])
    err = capsys.readouterr().err
    assert code == 2 and _one_line(err) and "--frames" in err
    assert time.perf_counter() - t < 5.0 and not (tmp_path / "a.gif").exists()


def test_frames_cap_is_the_animation_modules() -> None:
    from analysis.cli.simulate import command
    from analysis.plots.animate_mission import MAX_FRAMES

    frames = next(p for p in command.params if p.name == "frames")
    assert frames.type.max == MAX_FRAMES  # type: ignore[attr-defined]


def test_export_never_replaces_a_file_without_force(tmp_path: Path, capsys) -> None:
    out = tmp_path / "r.csv"
    out.write_text("keep me\n", encoding="utf-8")
    base = ["benchmark", "lib:paper-example", "--methods", "edf", "--db", str(tmp_path / "b.db"),
            "--export", str(out)]
    code = main(base)
    err = capsys.readouterr().err
    assert code == 2 and _one_line(err) and "--export" in err
    assert out.read_text(encoding="utf-8") == "keep me\n"
    assert main([*base, "--force"]) == 0
    capsys.readouterr()
    header = out.read_text(encoding="utf-8").splitlines()[0].split(",")
    assert "method" in header and "instance_hash" in header  # the store's export
