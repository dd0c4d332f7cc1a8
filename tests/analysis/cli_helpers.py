"""Helpers of the command-line tests: run ``creds`` (in-process or as a process), read its one-line errors."""

from __future__ import annotations

import json
import sys
from typing import Any

import pytest

from analysis.cli import main
from tests.paths import EXAMPLE

#: ``creds`` as a process of this interpreter (no console script needed).
CREDS = [sys.executable, "-c", "import sys; from analysis.cli import main; sys.exit(main())"]


def example_doc() -> dict[str, Any]:
    """A fresh copy of the shipped example's document (tests edit it)."""
    return dict(json.loads(EXAMPLE.read_text()))


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Run ``creds ARGS`` in this process; its exit status, stdout and stderr."""
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def one_error_line(err: str) -> bool:
    """Whether ``err`` is exactly one ``creds: error: ...`` line, with no traceback."""
    return err.count("\n") == 1 and err.startswith("creds: error: ") and "Traceback" not in err


def one_line_error(err: str, *words: str) -> None:
    """Assert that ``err`` is one ``creds: error: ...`` line, without a traceback, naming ``words``."""
    assert err.count("\n") == 1 and err.startswith("creds: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
