"""Ctrl-C that reaches the CLI wrapped in another exception still exits 130 with one line."""

from __future__ import annotations

import pytest


def test_interrupt_wrapped_in_another_exception_exits_130(monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    import analysis.cli as cli

    def interrupted_in_a_class_body(*args: object, **kwargs: object) -> None:
        # what Python 3.11 does with a KeyboardInterrupt raised in __set_name__
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise RuntimeError("Error calling __set_name__ on 'Field' instance") from exc

    monkeypatch.setattr(cli.cli, "main", interrupted_in_a_class_body)
    assert cli.main(["methods"]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "creds: interrupted" and "internal error" not in err


def test_other_errors_are_still_internal_errors(monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    import analysis.cli as cli

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("something else")

    monkeypatch.setattr(cli.cli, "main", broken)
    assert cli.main(["methods"]) == 1
    assert "internal error" in capsys.readouterr().err
