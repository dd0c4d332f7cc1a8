"""The human table of `creds evaluate` is fast on a large instance."""

from __future__ import annotations

import io
import time

import pytest
from rich.console import Console

from analysis.cli import display
from instances import Plan, evaluate, generators, library


def _plan(inst, per: int = 4) -> Plan:  # type: ignore[no-untyped-def]
    return Plan(tuple(tuple(range(k * per, (k + 1) * per)) for k in range(inst.n_uavs)))


def _text(inst, ev) -> str:  # type: ignore[no-untyped-def]
    buf = io.StringIO()
    display.print_schedule(inst, ev, Console(file=buf, width=120))
    return buf.getvalue()


def test_large_table_is_the_same_table(monkeypatch: pytest.MonkeyPatch) -> None:
    """The direct formatting prints what the rich table prints, row for row."""
    inst = library.load("paper-example")
    ev = evaluate(inst, _plan(inst, 2))
    rich_text = _text(inst, ev)
    monkeypatch.setattr(display, "RICH_MAX_ROWS", 0)
    assert _text(inst, ev) == rich_text


def test_human_table_of_20000_fires_takes_seconds_not_minutes() -> None:
    inst = generators.uniform(5, 20_000, 3)
    ev = evaluate(inst, _plan(inst))
    t = time.perf_counter()
    text = _text(inst, ev)
    elapsed = time.perf_counter() - t
    lines = text.splitlines()
    # every fire has its row (nothing left out), the figures line ends the output
    assert sum(1 for ln in lines if ln.startswith(" f") and "│" in ln) == inst.n_fires
    assert " f20000 " in text and "mitigated" in lines[-1] + lines[-2]
    assert elapsed < 5.0, f"{elapsed:.1f} s for the table of 20,000 fires (rich: ~16 s quiet)"
