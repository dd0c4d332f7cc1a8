"""The study's four main tables beside the paper's, by name: success, indices, convergence, scalability."""

from __future__ import annotations

from collections.abc import Callable

import pandas as pd

from .sections.convergence import convergence_table
from .sections.indices import indices_table
from .sections.scalability import scalability_table
from .sections.success import success_table

#: Each main table's name (``paper_<name>.csv``) and the function computing it from the stored runs.
TABLES: dict[str, Callable[[pd.DataFrame], pd.DataFrame]] = {
    "success": success_table, "indices": indices_table, "convergence": convergence_table,
    "scalability": scalability_table}


def tables(df: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Our tables beside the paper's: ``success``, ``indices``, ``convergence``, ``scalability``."""
    return {name: table(df) for name, table in TABLES.items()}
