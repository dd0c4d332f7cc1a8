"""Error messages that name the option or the file."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pytest

from analysis.cli import main
from tests.paths import EXAMPLE as _EXAMPLE

from .cli_helpers import CREDS, one_error_line

EXAMPLE = str(_EXAMPLE)



def test_a_library_set_is_named_as_a_set_with_the_hint(capsys) -> None:
    # before: "no library instance 'tiny'; shipped: paper-example" (the sets hidden)
    code = main(["solve", "lib:tiny", "-m", "edf"])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err)
    assert "lib:tiny is a set of" in err and "lib:tiny/NAME" in err and "lib:tiny/tiny-" in err
    hinted = err.split("e.g. ")[1].split(")")[0]
    assert main(["solve", hinted, "-m", "edf", "--json"]) == 0
    capsys.readouterr()
    code = main(["solve", "lib:nope", "-m", "edf"])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err) and "sets (lib:SET/NAME): " in err and "tiny" in err


@pytest.mark.parametrize("args", [
    ["solve", EXAMPLE, "-m", "edf", "--seed", "-1"],
    ["simulate", EXAMPLE, "--planner", "edf", "--seed", "-1"],
    ["convergence", "--runs", "1", "--fires", "15", "--set-seed", "-1"],
    ["solve", EXAMPLE, "-m", "edf", "--seed", str(2**31)],
])
def test_negative_seeds_are_refused_everywhere_naming_the_option(capsys, args) -> None:
    # before: `solve` accepted -1, `simulate` said "expected non-negative integer" (no option)
    code = main(args)
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err)
    assert ("'--seed'" in err or "'--set-seed'" in err) and "0<=x<=2147483647" in err


def test_an_unwritable_output_names_the_path_given(capsys) -> None:
    # before: "[Errno 2] No such file or directory: '/proc/.x.14092.dc5b298d.tmp.json'"
    if not Path("/proc/self").exists():
        pytest.skip("needs /proc")
    code = main(["solve", EXAMPLE, "-m", "edf", "-o", "/proc/x.json"])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err)
    assert "/proc/x.json: cannot write there" in err and ".tmp" not in err


def test_atomic_write_failure_names_the_path_given() -> None:
    from instances.io import atomic_write_text

    if not Path("/proc/self").exists():
        pytest.skip("needs /proc")
    with pytest.raises(OSError) as info:
        atomic_write_text("/proc/x.json", "{}")
    assert info.value.filename == "/proc/x.json" and ".tmp" not in str(info.value)


def test_convergence_refuses_a_study_too_large_for_memory_up_front(capsys) -> None:
    # before: MemoryError (149 GiB) after generating the instances
    t0 = time.perf_counter()
    code = main(["convergence", "--runs", "1", "--fires", "100000"])
    _, err = capsys.readouterr()
    assert code == 2 and one_error_line(err)
    assert "--fires 100000" in err and "GiB" in err and "the limit is 4 GiB" in err
    assert time.perf_counter() - t0 < 5
    assert main(["convergence", "--runs", "1", "--fires", "5", "--costs", "dpmc", "--teams",
                 "homogeneous", "--json"]) == 0
    capsys.readouterr()


def test_bare_creds_prints_the_normal_help() -> None:
    # before: "creds: error: Usage: creds [OPTIONS] COMMAND [ARGS]... Plan and ..." on one line
    proc = subprocess.run(CREDS, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert lines[0].startswith("Usage: ") and "creds: error" not in proc.stderr
    assert "Commands:" in lines and any(line.strip().startswith("solve ") for line in lines)
    helped = subprocess.run([*CREDS, "--help"], capture_output=True, text=True, timeout=60)
    assert helped.returncode == 0 and helped.stdout.strip() == proc.stderr.strip()
