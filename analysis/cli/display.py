"""Human-readable output with rich."""

from __future__ import annotations

import functools
import math
from typing import Any

from rich.console import Console
from rich.table import Table

from instances import Evaluation, Instance, Result


def _f(x: float | None, digits: int = 1) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}f}"


def print_schedule(instance: Instance, ev: Evaluation, console: Console | None = None) -> None:
    """Print the routes, the per-fire schedule and the figures."""
    console = console or Console()
    for uid, route in ev.plan.to_ids(instance).items():
        console.print(f"  {uid}: {' -> '.join(route) if route else '(empty)'}")
    table = Table(title=None, show_edge=False)
    for col in ("fire", "uav", "start (s)", "end (s)", "area@start (m2)", "quench (s)", "state"):
        table.add_column(col, justify="right" if col != "fire" else "left")
    for row in ev.schedule(instance):
        state = "done" if row["done"] else ("MISSED" if row["missed"] else "ok")
        table.add_row(row["id"], row["uav"] or "-", _f(row["start"]), _f(row["completion"]),
                      _f(row["area_start"]), _f(row["quench_time"]), state)
    console.print(table)
    fig = ev.figures()
    console.print(
        f"mitigated {fig['mitigated']}/{instance.n_fires}  success {fig['success']}  "
        f"area {fig['area']:.1f} m2  sum_start {fig['sum_start']:.1f} s  "
        f"makespan {fig['makespan']:.1f} s  quench_time {fig['quench_time']:.1f} s  fer {fig['fer']:.3f}"
    )


def print_result(instance: Instance, result: Result, console: Console | None = None) -> None:
    """Print a solve result: header, schedule, bound."""
    console = console or Console()
    console.print(f"[bold]{instance.name}[/bold]  method {result.method}  status "
                  f"[bold]{result.status}[/bold]  runtime {result.runtime_s:.3f} s")
    print_schedule(instance, result.evaluation, console)
    if result.bound is not None:
        console.print(f"bound: {result.bound}")


@functools.lru_cache(maxsize=1)
def _font_chars() -> frozenset[int]:
    """Code points of the font matplotlib draws text with (its default sans-serif)."""
    import matplotlib.pyplot as plt
    from matplotlib import font_manager, ft2font

    path = font_manager.findfont(font_manager.FontProperties(family=plt.rcParams["font.family"]))
    return frozenset(ft2font.FT2Font(path).get_charmap())


def drawable(text: str) -> str:
    """``text`` with every character the plotting font lacks written as ``\\uXXXX``.

    Matplotlib draws a missing glyph as a box and warns once per glyph; ids in
    any script stay distinguishable this way, and no warning is printed.
    """
    chars = _font_chars()
    return "".join(c if ord(c) in chars or c.isspace() else
                   (f"\\u{ord(c):04x}" if ord(c) < 0x10000 else f"\\U{ord(c):08x}") for c in text)


def drawable_instance(instance: Instance) -> Instance:
    """A copy of ``instance`` whose name and ids :func:`drawable` leaves unchanged.

    Plans and mission results index UAVs and fires by position, so they draw
    on the copy exactly as on the original. The instance itself is returned
    when nothing needs replacing.
    """
    names = [instance.name, *instance.uav_ids, *instance.fire_ids]
    if all(drawable(n) == n for n in names):
        return instance
    doc: dict[str, Any] = instance.to_dict()
    doc["name"] = drawable(instance.name)
    for key in ("uavs", "fires"):
        for item in doc[key]:
            item["id"] = drawable(str(item["id"]))
    return Instance.from_dict(doc)
