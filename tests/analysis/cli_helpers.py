"""Helpers of the command-line tests: run ``creds`` in-process and read its one-line errors."""

from __future__ import annotations

import pytest

from analysis.cli import main


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Run ``creds ARGS`` in this process; its exit status, stdout and stderr."""
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def one_error_line(err: str) -> bool:
    """Whether ``err`` is exactly one ``creds: error: ...`` line, with no traceback."""
    return err.count("\n") == 1 and err.startswith("creds: error: ") and "Traceback" not in err
