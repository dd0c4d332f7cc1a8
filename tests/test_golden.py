"""Speed changes no result: every golden case gives the answer recorded before (issue 13).

The cases and how the data file is (re)written: ``tests/golden_cases.py``.
Floats are compared exactly (JSON keeps them to the last bit).
"""

from __future__ import annotations

import pytest

from tests import golden_cases


@pytest.fixture(scope="module")
def recorded() -> dict:
    return golden_cases.load()


def test_golden_file_covers_the_issue_minimum(recorded: dict) -> None:
    instances = {k.rsplit("/", 1)[0] for k in recorded if not k.startswith("mission/")}
    assert len(instances) >= 200
    assert any(k.endswith("-state") for k in recorded)
    assert any(k.endswith("-po") for k in recorded)
    assert sum(k.startswith("mission/") for k in recorded) == 12


def test_every_golden_case_is_unchanged(recorded: dict) -> None:
    diffs = []
    seen = set()
    for key, thunk in golden_cases.cases():
        seen.add(key)
        got = thunk()
        want = recorded.get(key)
        if got != want:
            diffs.append(f"{key}: got {got!r}, recorded {want!r}")
    assert seen == set(recorded), "the case list changed: rewrite the golden file on purpose"
    assert not diffs, f"{len(diffs)} golden cases changed; first: " + "\n".join(diffs[:3])
