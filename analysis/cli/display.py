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


#: Largest schedule drawn as a rich table; a larger one is formatted column by column
#: (:func:`_print_plain`), since rich lays a table out at about 0.8 ms a row (80 s for
#: 100,000 fires). Same columns and rows, nothing left out.
RICH_MAX_ROWS = 1000


def print_schedule(instance: Instance, ev: Evaluation, console: Console | None = None) -> None:
    """Print the routes, the per-fire schedule and the figures.

    Up to :data:`RICH_MAX_ROWS` fires the schedule is a rich table; beyond, the
    same table is formatted directly (every fire, one line each), in well
    under a second for 100,000 fires.
    """
    console = console or Console()
    if instance.n_fires > RICH_MAX_ROWS:
        _print_plain(instance, ev, console)
        _print_figures(instance, ev, console)
        return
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
    _print_figures(instance, ev, console)


_COLUMNS = ("fire", "uav", "start (s)", "end (s)", "area@start (m2)", "quench (s)", "state")


def _fmt_column(values: Any) -> list[str]:
    """``values`` (floats) with one decimal; ``-`` where not finite."""
    import numpy as np

    arr = np.asarray(values, dtype=float)
    ok = np.isfinite(arr)
    out = ["-"] * len(arr)
    for k, x in zip(np.flatnonzero(ok).tolist(), arr[ok].tolist(), strict=True):
        out[k] = f"{x:.1f}"
    return out


def _print_plain(instance: Instance, ev: Evaluation, console: Console) -> None:
    """Routes and schedule as plain aligned text, column by column (large instances)."""
    import numpy as np

    out = console.file
    for uid, route in ev.plan.to_ids(instance).items():
        out.write(f"  {uid}: {' -> '.join(route) if route else '(empty)'}\n")
    uav_of = np.asarray(ev.fire_uav, dtype=int)
    uids = list(instance.uav_ids)
    state = np.where(np.asarray(ev.fire_done, dtype=bool), "done",
                     np.where(np.asarray(ev.fire_missed, dtype=bool), "MISSED", "ok")).tolist()
    cols = [list(instance.fire_ids), [uids[i] if i >= 0 else "-" for i in uav_of.tolist()],
            _fmt_column(ev.fire_start), _fmt_column(ev.fire_completion),
            _fmt_column(ev.fire_area_start), _fmt_column(ev.fire_quench_time), state]
    widths = [max(len(h), max((len(v) for v in c), default=0)) for h, c in zip(_COLUMNS, cols,
                                                                              strict=True)]
    head = " ┃ ".join(h.ljust(w) if k == 0 else h.rjust(w)
                      for k, (h, w) in enumerate(zip(_COLUMNS, widths, strict=True)))
    lines = [f" {head} ", "╇".join("━" * (w + 2) for w in widths)]
    just = [str.ljust] + [str.rjust] * (len(cols) - 1)
    padded = [[j(v, w) for v in c] for c, w, j in zip(cols, widths, just, strict=True)]
    lines += [" " + " │ ".join(row) + " " for row in zip(*padded, strict=True)]
    out.write("\n".join(lines) + "\n")
    out.flush()


def _print_figures(instance: Instance, ev: Evaluation, console: Console) -> None:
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
