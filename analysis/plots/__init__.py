"""Plotting functions, one per module, each drawing on optional axes (``ax``; ``axes`` for a multi-panel figure)."""

from .plot_instance import plot_instance

__all__ = ["plot_instance"]
