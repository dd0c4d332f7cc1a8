"""Every command with ``--seed`` refuses a negative seed the same way, naming the option."""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis.cli import main


@pytest.mark.parametrize("args", [
    ["solve", "lib:paper-example", "-m", "edf"],
    ["simulate", "lib:paper-example", "-p", "edf"],
    ["compare", "lib:paper-example", "--methods", "edf"],
    ["generate", "--kind", "uniform", "-o", "never-written.json"],
])
def test_negative_seed_is_refused_naming_the_option(args: list[str], capsys) -> None:
    code = main([*args, "--seed", "-1"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "--seed" in err and "Traceback" not in err
    assert not Path("never-written.json").exists()
