"""The ranking views of ``creds report``: their CSV and PNG files and their lines of ``report.md``.

Four views (docs/analysis.md, "Ranking views"), each computed by its own
module and drawn by its own plotting function:

* performance profiles, time and value (:mod:`analysis.ranking`,
  :func:`analysis.plots.plot_performance_profile.plot_performance_profile`);
* the primal integral of exact runs (:mod:`analysis.primal`,
  :func:`analysis.plots.plot_primal_integral.plot_primal_integral`);
* success and gap by instance axis (:mod:`analysis.axes`,
  :func:`analysis.plots.plot_by_axis.plot_by_axis`);
* paired tests between settings (:func:`analysis.ranking.paired_tests`; a
  table, no plot).

A view that cannot be computed (one setting only, no history, no axis) is
skipped with a line saying why; without plots only the CSV files are written.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from .axes import by_axis, instance_axes
from .primal import mean_curve, primal_runs, primal_summary
from .ranking import (
    SOLVED_RTOL,
    TIME_FLOOR_S,
    one_setting_per_method,
    paired_tests,
    profile_summary,
    run_measures,
    solves,
    time_profile,
    value_profile,
)

#: Columns of the CSV files that hold arrays (not written).
_ARRAYS = ("steps",)


def write_ranking(df: pd.DataFrame, out: Path, *, by: str = "setting", plots: bool = True,
                  docs: Mapping[str, Mapping[str, Any] | None] | None = None,
                  table: Callable[[pd.DataFrame], str] | None = None) -> tuple[list[str], dict[str, Path]]:
    """Write the ranking views of the runs ``df`` into ``out``.

    Parameters
    ----------
    df : DataFrame
        Stored runs with their gaps (:func:`analysis.report.load`) and the
        setting column ``by``.
    out : Path
        The report's folder.
    by : str
        The column naming a run's setting (the report's setting label).
    plots : bool
        Also draw the PNG files.
    docs : mapping, optional
        Content hash to the stored instance document (the axes).
    table : callable, optional
        Renders a frame as a Markdown table (the report's ``to_markdown``).

    Returns
    -------
    lines : list of str
        The section "Ranking" of ``report.md``.
    paths : dict
        File name to path of every file written.
    """
    md = table or (lambda t: t.to_string(index=False))
    paths: dict[str, Path] = {}
    pngs: list[str] = []

    def csv(frame: pd.DataFrame, name: str) -> str:
        p = out / name
        frame.drop(columns=[c for c in _ARRAYS if c in frame.columns]).to_csv(p, index=False)
        paths[name] = p
        return f"`{name}`"

    def png(draw: Callable[[Any], None], name: str, panels: int = 1, size: tuple[float, float] = (6.5, 4.2)) -> str:
        if not plots:
            return ""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, panels, figsize=(size[0] * panels, size[1]), squeeze=False)
        draw(list(axes[0]))
        p = out / name
        fig.savefig(p, dpi=110, bbox_inches="tight")
        plt.close(fig)
        paths[name] = p
        pngs.append(name)
        return f", `{name}`"

    lines = ["## Ranking", "",
             "Views the field ranks solvers by: the profiles, the primal integral and the paired "
             "tests read the static solves, the axes every run; one entry per run setting, never "
             "pooled. A run **solves** its instance when its plan reaches the best-known value: as many fires "
             "as the best plan known (of any stored run, proven optimum or reference file) and a "
             f"figure within {SOLVED_RTOL:g} (relative) of its figure; exact and heuristic runs alike. "
             "Each instance counts once; several seeds of a setting on it count 1/k each.", ""]
    static = solves(df)
    _, chosen = one_setting_per_method(static, by)
    if len(chosen) < static[by].nunique():
        lines += ["The profiles and the paired tests compare one setting per method, the one with the "
                  "most instances: " + ", ".join(f"`{chosen[m]}`" for m in sorted(chosen))
                  + f" ({static[by].nunique() - len(chosen)} other settings of static solves left out "
                  "there; the primal integral and the axes keep every setting).", ""]
    keep = set(chosen.values())
    sections: list[Callable[[], list[str]]] = [
        lambda: _profiles(df, by, keep, csv, png, md), lambda: _primal(df, by, csv, png, md),
        lambda: _axes(df, by, docs or {}, csv, png),
        lambda: _paired(static[static[by].isin(keep)], by, csv, md)]
    for section in sections:
        before = len(pngs)
        lines += section()
        if len(pngs) > before:  # the section's figures below its text
            lines += [f"![{n}]({n})" for n in pngs[before:]] + [""]
    return lines, paths


def _profiles(df: pd.DataFrame, by: str, keep: set[str], csv: Any, png: Any, md: Any) -> list[str]:
    from .plots.plot_performance_profile import plot_performance_profile

    lines = ["### Performance profiles", ""]
    runs = run_measures(df, by)  # the best-known values from every stored plan
    runs = runs[runs[by].isin(keep)]
    tp, vp = time_profile(runs, by), value_profile(runs, by)
    if tp.empty:
        return lines + ["- Skipped: fewer than two run settings of static solves share an instance "
                        "(a profile compares settings on the instances all of them ran).", ""]
    objs = sorted(tp["objective"].unique())
    n_inst = {o: int(tp.loc[tp["objective"] == o, "instances"].iloc[0]) for o in objs}
    total = runs.groupby("objective")["instance_hash"].nunique()
    lines.append("Over " + ", ".join(f"{n_inst[o]} of {int(total[o])} instances (objective {o})"
                                     for o in objs)
                 + ": those every compared setting ran on (Dolan & Moré 2002).")
    lines.append("")

    def draw(kind: str, prof: pd.DataFrame) -> Any:
        return lambda axes: [plot_performance_profile(prof, ax=a, kind=kind, by=by, objective=o)
                             for a, o in zip(axes, objs, strict=True)]

    lines.append(f"- {csv(tp, 'profile_time.csv')}{png(draw('time', tp), 'profile_time.png', len(objs))}: "
                 "time profile, the share of instances a setting solves within a factor tau of the "
                 "fastest solving run's time (log2 tau axis; unsolved: infinite ratio; times below "
                 f"{TIME_FLOOR_S:g} s count as {TIME_FLOOR_S:g} s).")
    lines.append(f"- {csv(vp, 'profile_value.csv')}{png(draw('value', vp), 'profile_value.png', len(objs))}: "
                 "value profile, the share of instances whose plan is within a relative gap g of the "
                 "best-known value ((figure - best) / best; fewer fires than the best: within no g).")
    lines.append(f"- {csv(runs, 'profile_runs.csv')}: per static solve, its runtime, gap to the "
                 "best-known value and whether it solves its instance.")
    lines += ["", md(profile_summary(tp, vp, by)), "",
              "`fastest %`: share solved fastest (tau = 1); `solved %`: share solved at all (tau "
              "large); `within 1 %`, `within 10 %`: the value profile at g = 0.01 and 0.1.", ""]
    return lines


def _primal(df: pd.DataFrame, by: str, csv: Any, png: Any, md: Any) -> list[str]:
    from .plots.plot_primal_integral import plot_primal_integral

    lines = ["### Primal integral", ""]
    runs, left = primal_runs(df, by)
    note = ([f"- Left out (exact runs without a stored incumbent history): "
             f"{', '.join(f'`{k}`' for k in left)}."]
            if left else [])
    if runs.empty:
        return lines + ["- Skipped: no exact static solve stored an incumbent history "
                        "(`info.runner.history`).", *note, ""]
    summ, curve = primal_summary(runs, by), mean_curve(runs, by)
    objs = sorted(curve["objective"].unique())

    def draw(axes: Any) -> None:
        for a, o in zip(axes, objs, strict=True):
            plot_primal_integral(curve, ax=a, by=by, summary=summ, objective=o)

    lines += [f"- {csv(summ, 'primal_integral.csv')}{png(draw, 'primal_integral.png', len(objs))}: "
              "per exact setting, the mean primal integral (Berthold 2013): the integral over the "
              "time limit (the runtime without one) of the primal gap p(t), 1 before the first "
              "incumbent, then |v - best| / max(|v|, |best|) of the incumbent (1 while it has fewer "
              "fires than the best-known plan); the plot is p(t) averaged over the runs.",
              f"- {csv(runs, 'primal_integral_runs.csv')}: per exact run, its horizon, first "
              "incumbent, final gap and primal integral (and divided by the horizon).", *note, "",
              md(summ), ""]
    return lines


def _axes(df: pd.DataFrame, by: str, docs: Mapping[str, Mapping[str, Any] | None], csv: Any,
          png: Any) -> list[str]:
    from .plots.plot_by_axis import plot_by_axis

    lines = ["### Success and gap by instance axis", ""]
    axes = instance_axes(df, docs)
    table = by_axis(df, axes, by)
    if table.empty:
        return lines + ["- Skipped: no instance axis is known.", ""]
    names = list(dict.fromkeys(table["axis"]))
    src = axes["axes_source"].value_counts()
    where = ", ".join(f"{int(src[k])} {w}" for k, w in (("meta", "from their `meta.axes`"),
                                                        ("derived", "derived from their data"),
                                                        ("sizes", "from their sizes alone, no stored document"))
                      if k in src.index)

    # the figure: one series per method (its setting with the most instances); the CSV: every setting
    _, chosen = one_setting_per_method(df, by)
    shown = table[table[by].isin(set(chosen.values()))]

    def draw(panels: Any) -> None:
        for k, (a, name) in enumerate(zip(panels, names, strict=True)):
            plot_by_axis(shown, name, ax=a, by=by, legend=k == len(names) - 1)

    lines += [f"Axes {', '.join(f'`{n}`' for n in names)} of {len(axes)} instances ({where}).", "",
              f"- {csv(table, 'by_axis.csv')}{png(draw, 'by_axis.png', len(names), (4.6, 4.0))}: per "
              "axis value and setting, every run: success rate with its Wilson 95 % interval "
              "(failed runs unsuccessful); over the runs with a proven optimum, the share mitigating "
              "as many fires as it and the mean relative gap where they do"
              + (" (the figure: one setting per method, the one with the most instances)"
                 if len(chosen) < table[by].nunique() else "") + ".", ""]
    return lines


def _paired(df: pd.DataFrame, by: str, csv: Any, md: Any) -> list[str]:
    lines = ["### Paired tests", ""]
    t = paired_tests(df, by)
    if t.empty:
        return lines + ["- Skipped: fewer than two run settings of static solves share an instance.", ""]
    show = t.copy()
    for c in [c for c in show.columns if c.startswith("p ")]:
        show[c] = show[c].map(lambda x: "-" if x != x else f"{x:.3g}")
    lines += [f"- {csv(t, 'paired_tests.csv')}: each pair of settings on the instances both ran: "
              "exact McNemar on success (`a only`, `b only`: instances only one succeeds on) and "
              "Wilcoxon signed-rank on the figure (area) over the instances where both mitigate as "
              "many fires (`median a-b`), p-values Holm-adjusted over the pairs of the table. With "
              "several seeds, a setting succeeds on an instance when it succeeds on every seed, and "
              "its figure is the mean.", "", md(show), ""]
    return lines
