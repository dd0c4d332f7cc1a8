"""The paper page's writer: every section of :data:`~analysis.paper.sections.SECTIONS` in turn, then the notes."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from analysis.report import load
from analysis.store import ResultsStore

from .section import Page
from .sections import SECTIONS


def write_outputs(db: str | os.PathLike[str], out: str | os.PathLike[str], *,
                  name: str = "paper.md", command: str = "", run_info: dict[str, Any] | None = None,
                  notes: str | os.PathLike[str] | None = None, verify: int = 20) -> dict[str, Path]:
    """Tables (CSV + Markdown), figures and the Markdown page of the study in ``out``.

    ``verify`` random stored missions are rerun from the store and compared
    (a reproducibility check quoted on the page); ``notes`` is Markdown
    appended to the page. Returns every file written, by name.
    """
    df = load(db)
    outp = Path(out)
    outp.mkdir(parents=True, exist_ok=True)
    with ResultsStore(db, create=False) as st:
        meta = st.meta()
    page = Page(df, outp, db=db, meta=meta, command=command, run_info=run_info, verify=verify)
    lines: list[str] = []
    for section in SECTIONS:
        lines += section.write(page)
    if notes:
        lines += [Path(notes).read_text(encoding="utf-8").rstrip(), ""]
    path = outp / name
    path.write_text("\n".join(lines), encoding="utf-8")
    page.paths[name] = path
    return page.paths
