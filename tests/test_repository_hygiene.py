"""The repository cites only itself: no machine-local paths, no design contract outside it."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SKIP_DIRS = {".git", ".venv", "__pycache__", ".mypy_cache", ".ruff_cache", ".pytest_cache",
             ".hypothesis", "build", "dist"}
# spelled in pieces so that this file does not match itself
FORBIDDEN = ("/wo" + "rk/", "DES" + "IGN.md")


def _files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
                             cwd=ROOT, capture_output=True, check=True, timeout=30).stdout
        return [ROOT / p for p in out.decode().split("\0") if p and (ROOT / p).is_file()]
    except (OSError, subprocess.SubprocessError):
        found = []
        for dirpath, dirnames, filenames in os.walk(ROOT):
            dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS and not d.endswith(".egg-info")]
            found += [Path(dirpath) / f for f in filenames]
        return found


def test_no_machine_paths_or_outside_design_contract() -> None:
    hits = []
    files = _files()
    assert len(files) > 50
    for path in files:
        if set(path.relative_to(ROOT).parts) & SKIP_DIRS:
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue  # binary (images, stores)
        for needle in FORBIDDEN:
            for no, line in enumerate(text.splitlines(), 1):
                if needle in line:
                    hits.append(f"{path.relative_to(ROOT)}:{no}: {needle}")
    assert not hits, "cite docs/design.md and 'the paper's LaTeX source' instead:\n" + "\n".join(hits)


def test_documents_cite_no_temporary_paths() -> None:
    """A recorded command names files a reader can create, not a machine's scratch folders."""
    needle = "/t" + "mp/"
    hits = [f"{p.relative_to(ROOT)}:{no}" for p in _files() if p.suffix == ".md"
            for no, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if needle in line]
    assert not hits, "\n".join(hits)


def test_design_document_is_in_the_repository() -> None:
    text = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    for heading in ("Layering", "Physics", "Plan semantics", "Statuses", "Bounds", "Gaps",
                    "File formats", "Methods"):
        assert heading in text


#: package -> the packages it may import (docs/design.md, "Layering")
ALLOWED = {
    "instances": set(),
    "creds": {"instances"},
    "exact": {"instances"},
    "analysis": {"instances", "creds", "exact"},
}


def test_layering() -> None:
    """Imports, and "module:function" strings (lazy imports), go only downwards."""
    import ast
    import re

    target = re.compile(r"^(instances|creds|exact|analysis)[.:]\w")
    bad = []
    for pkg, allowed in ALLOWED.items():
        for path in sorted((ROOT / pkg).rglob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                if isinstance(node, ast.Constant) and isinstance(node.value, str):
                    m = target.match(node.value)
                    top = m.group(1) if m else None
                    if top and top != pkg and top not in allowed:
                        bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: {pkg} names "
                                   f"{node.value[:40]!r}")
                    continue
                if isinstance(node, ast.Import):
                    mods = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    mods = [node.module]
                else:
                    continue
                for mod in mods:
                    top = mod.split(".")[0]
                    if top in ALLOWED and top != pkg and top not in allowed:
                        bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: {pkg} imports {mod}")
    assert not bad, "\n".join(bad)


def test_readme_python_example_runs(capsys) -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(block, "README.md", "exec"), {})  # noqa: S102 - the README's own example
    out = capsys.readouterr().out
    assert out.startswith("optimal 6 ")
