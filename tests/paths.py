"""Paths the tests share: the small data files and the shipped example instance."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
#: The paper's example, read from the shipped library (not a copy under tests/data).
EXAMPLE = ROOT / "instances" / "library" / "paper-example.json"
