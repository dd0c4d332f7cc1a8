"""``milp``'s arc-flow model as a standard MILP file (MPS or LP) that other solvers read.

The file holds the model of :class:`exact.milp_model.Model` on the whole
problem (no state, every fire observed, no network pruning): the same
variables, rows and tangent cuts ``milp`` starts from, the deadlines as the
start windows ``e y <= T <= (D - eps) y`` (``eps`` =
:data:`~exact.problem.DEADLINE_EPS`), the convex quench time and area under
tangent lines. Its columns carry names built from the UAV and fire ids
(:func:`column_names`), so that a solver's values can be mapped back
(:mod:`exact.milp_import`):

==========================  ==========================================================
``assign_U_F``              binary: UAV ``U`` mitigates fire ``F`` (``y``)
``first_U_F``               binary: ``F`` is the first fire of ``U``'s route
``next_U_F_G``              binary: ``U`` goes from ``F`` to ``G``
``last_U_F``                binary: ``F`` is the last fire of ``U``'s route
``start_U_F``               start of mitigation (s), 0 when not assigned (``T``)
``quench_U_F``              quench time (s), under tangents, 0 when not assigned (``Q``)
``area_F``                  area at the start (m^2), under tangents (``A``)
``makespan``                the last completion (s) (``z``)
==========================  ==========================================================

An id is written as it is when it holds only letters and digits; any other
character becomes ``.`` and its UTF-8 bytes in hexadecimal (``U-1`` ->
``U.2d1``), so that names stay valid in both formats and distinct.

**One objective.** ``milp`` solves the lexicographic objective (most fires,
then the least figure) in two phases. A file has one objective, so it holds
the weighted form

    minimise  figure + W * (K - fires mitigated)

with ``W`` the least power of ten above the largest figure any solution of
the model can have (:func:`weight`): one fire more always outweighs any
change of the figure, so the optimum is the lexicographic one of the model.
``K`` (the constant ``W * K`` is the objective's offset) is the count of the
model's optimum when the cut loop below solved it, which no solution of the
file exceeds, else the number of fires some UAV can start before the
deadline: the optimum's value is then its figure itself, and a solver's
relative gap is relative to the figure, not to ``W``.

**Tight files.** Tangents under-estimate the quench time and the area, so
the model is a relaxation: its optimum is a bound, and its routes could be
worse than it says. :func:`build` therefore runs ``milp``'s cut loop on the
file's own model (HiGHS, zero gap): solve, re-time the routes exactly, add
tangents at the true and the model start times (and a no-good on a route
prefix that truly misses its last fire), until the routes' true value is the
model's. The model being a relaxation, its optimum is then the lexicographic
optimum (of the problem with deadlines shortened by ``eps``), and the file
written is that last model. If the loop stops first (rounds, time limit),
the file is still valid and its optimum a bound; the header says which.
"""

from __future__ import annotations

import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from instances import Instance, Plan, evaluate, objectives
from instances.objectives import OBJECTIVES

from .bounds import REL_TOL
from .milp_model import Model
from .problem import DEADLINE_EPS, Budget, Prepared, prepare
from .solvers import quiet, solver_log, solver_output

#: The file formats :func:`write` knows, by file suffix.
FORMATS = ("mps", "lp")
#: Cut rounds :func:`build` runs by default (``milp``'s ``max_rounds``).
ROUNDS = 50


class NotExportable(ValueError):
    """An instance whose arc-flow model has no finite coefficients (a fire without deadline)."""


def _part(text: str) -> str:
    """An id as a name part: letters and digits kept, any other character as ``.`` + hex bytes."""
    return "".join(c if c.isascii() and c.isalnum()
                   else "".join(f".{b:02x}" for b in c.encode("utf-8")) for c in text)


def column_names(model: Model) -> list[str]:
    """The name of every column of ``model``: its binaries, then its continuous columns."""
    prep = model.prep
    inst = prep.instance
    uav = [_part(u) for u in inst.uav_ids]
    fire = [_part(inst.fire_ids[g]) for g in prep.free]
    names = [""] * (model.nb + model.nc)
    for (i, j), k in model.y.items():
        names[k] = f"assign_{uav[i]}_{fire[j]}"
    for (i, a, b), k in model.arcs.items():
        if a < 0:
            names[k] = f"first_{uav[i]}_{fire[b]}"
        elif b < 0:
            names[k] = f"last_{uav[i]}_{fire[a]}"
        else:
            names[k] = f"next_{uav[i]}_{fire[a]}_{fire[b]}"
    nb = model.nb
    for (i, j), k in model.T.items():
        names[nb + k] = f"start_{uav[i]}_{fire[j]}"
    for (i, j), k in model.Q.items():
        names[nb + k] = f"quench_{uav[i]}_{fire[j]}"
    for j, k in model.A.items():
        names[nb + k] = f"area_{fire[j]}"
    names[nb + model.z] = "makespan"
    for e in range(model.zn, model.nc):  # network flows (none in an exported model)
        names[nb + e] = f"flow_{e - model.zn}"
    return names


def check_exportable(prep: Prepared) -> None:
    """Refuse a problem whose model would hold infinite coefficients, in one line.

    A fire that does not spread has no deadline, so the start windows and the
    big-M of the sequencing rows are unbounded; ``milp``'s model cannot be
    written with them.
    """
    inst = prep.instance
    for i, j in zip(*np.nonzero(prep.allowed), strict=True):
        if not math.isfinite(float(prep.deadline[i, j])):
            raise NotExportable(
                f"fire {inst.fire_ids[prep.free[j]]!r} does not spread, so it has no deadline: "
                "milp's arc-flow model needs finite start windows and cannot be written")


def model_for(instance: Instance, objective: str = objectives.CANONICAL) -> Model:
    """``milp``'s model of the whole problem (every fire, UAVs at their starts), as exported."""
    obj = objectives.get(objective)
    if obj.name not in OBJECTIVES:
        raise objectives.unsupported("milp's exported model", obj)
    prep = prepare(instance, obj.name)
    check_exportable(prep)
    return Model(prep)


def covered(model: Model) -> int:
    """The fires some UAV can start before the deadline (those the model may route)."""
    return len({j for _, j in model.pairs})


def weight(model: Model) -> float:
    """``W``: the least power of ten above the largest figure of any solution of ``model``.

    Every start is at most its window's end ``l`` and every quench time at most
    ``g(l)``; the area at the start is at most that at ``l`` (tangents lie
    below it), so the figure of any solution is at most the sum (or, for the
    makespan, the maximum) of these per fire.
    """
    prep, pairs = model.prep, model.pairs
    per_fire: dict[int, float] = {}
    for i, j in pairs:
        t = model.tmax[(i, j)]
        if prep.objective == "area":
            v = float(prep.area(j, t))
        elif prep.objective == "sum_start":
            v = t
        else:
            v = t + model.qmax[(i, j)]
        per_fire[j] = max(per_fire.get(j, 0.0), v)
    top = (max(per_fire.values(), default=0.0) if prep.objective == "makespan"
           else sum(per_fire.values()))
    return float(10.0 ** math.ceil(math.log10(top + 1.0)))


@dataclass
class Export:
    """An exported model and what its cut loop established.

    Attributes
    ----------
    model
        The arc-flow model (its cuts included).
    weight
        ``W`` of the weighted objective (:func:`weight`).
    solves
        HiGHS solves the cut loop ran.
    tight
        Whether the loop ended with routes whose true value is the model's
        optimum: the file's optimum is then the lexicographic optimum.
    stopped
        Why the loop ended (``"converged"``, ``"not run"``, ``"rounds"``,
        ``"time limit"``, ``"stalled"`` or HiGHS's status).
    plan
        The plan of the last solve (the optimum when ``tight``), or ``None``.
    seconds
        The time the loop took.
    names
        The column names (:func:`column_names`).
    most
        ``K``: the most fires a solution of the model mitigates, as far as known
        (the count of the last solve's optimum, else :func:`covered`).
    """

    model: Model
    weight: float
    solves: int = 0
    tight: bool = False
    stopped: str = "not run"
    plan: Plan | None = None
    seconds: float = 0.0
    names: list[str] = field(default_factory=list)
    most: int = 0

    @property
    def objective(self) -> str:
        """The figure minimised after the count."""
        return self.model.prep.objective


def _costs(model: Model, w: float) -> npt.NDArray[np.float64]:
    """Objective coefficients: ``-W`` per assignment, 1 on the figure's columns."""
    prep, nb = model.prep, model.nb
    c = np.zeros(nb + model.nc)
    c[:len(model.pairs)] = -w
    if prep.objective == "area":
        for k in model.A.values():
            c[nb + k] = 1.0
    elif prep.objective == "sum_start":
        for k in model.T.values():
            c[nb + k] = 1.0
    else:
        c[nb + model.z] = 1.0
    return c


def highs_model(export: Export) -> Any:
    """The model as a ``highspy.HighsLp``: named columns and rows, the weighted objective."""
    import highspy

    model = export.model
    nb, nc = model.nb, model.nc
    Ab, Ac, hi = model.static.matrices(nb, nc)
    Cb, Cc, chi = model.cut_rows().matrices(nb, nc)
    A = sp.vstack([sp.hstack([Ab, Ac]), sp.hstack([Cb, Cc])], format="csc")
    A.sort_indices()
    n, rows = nb + nc, A.shape[0]
    lp = highspy.HighsLp()
    lp.model_name_ = re.sub(r"[^A-Za-z0-9_.-]", "_", model.prep.instance.name) or "creds"
    lp.num_col_, lp.num_row_ = n, rows
    lp.col_cost_ = _costs(model, export.weight)
    lp.offset_ = export.weight * export.most
    lp.col_lower_ = np.zeros(n)
    upper = np.full(n, highspy.kHighsInf)
    upper[:nb] = 1.0
    lp.col_upper_ = upper
    lp.row_lower_ = np.full(rows, -highspy.kHighsInf)
    lp.row_upper_ = np.concatenate([hi, chi])
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr
    lp.a_matrix_.index_ = A.indices
    lp.a_matrix_.value_ = A.data
    lp.integrality_ = ([highspy.HighsVarType.kInteger] * nb
                       + [highspy.HighsVarType.kContinuous] * nc)
    lp.col_names_ = export.names or column_names(model)
    lp.row_names_ = ([f"row{k}" for k in range(Ab.shape[0])]
                     + [f"cut{k}" for k in range(Cb.shape[0])])
    return lp


def _highs(time_limit: float | None) -> Any:
    """A HiGHS instance set up as ``milp`` runs it (zero gap, tight tolerances, one thread)."""
    import highspy

    with quiet():  # highspy prints its banner on descriptor 1 when created
        h = highspy.Highs()
    opts: dict[str, Any] = {"output_flag": solver_log(), "mip_rel_gap": 0.0,
                            "mip_abs_gap": 1e-9, "threads": 1, "random_seed": 0,
                            "mip_feasibility_tolerance": 1e-9,
                            "primal_feasibility_tolerance": 1e-9}
    if time_limit is not None:
        opts["time_limit"] = max(0.05, float(time_limit))
    for key, val in opts.items():
        h.setOptionValue(key, val)
    return h


def _model_figure(model: Model, x: npt.NDArray[np.float64]) -> float:
    """The figure the model gives its solution ``x`` (all columns)."""
    nb, obj = model.nb, model.prep.objective
    if obj == "area":
        return float(sum(x[nb + k] for k in model.A.values()))
    if obj == "sum_start":
        return float(sum(x[nb + k] for k in model.T.values()))
    return float(x[nb + model.z])


def build(instance: Instance, objective: str = objectives.CANONICAL, *, rounds: int = ROUNDS,
          time_limit: float | None = None) -> Export:
    """Build the model of ``instance`` and tighten it by the cut loop (module docstring).

    Parameters
    ----------
    instance
        The instance (no state: every fire, every UAV at its start).
    objective
        ``area``, ``sum_start`` or ``makespan``, after the count.
    rounds
        At most this many HiGHS solves; 0 writes ``milp``'s first model unsolved.
    time_limit
        Seconds for the whole loop (``None``: no limit).

    Returns
    -------
    Export
        The model with its cuts; ``tight`` says whether its optimum is the
        lexicographic optimum.

    Raises
    ------
    ValueError
        An objective the model cannot hold, or an instance it cannot be
        written for (:class:`NotExportable`).
    """
    import highspy

    started = time.perf_counter()
    budget = Budget(time_limit, started)
    model = model_for(instance, objective)
    prep = model.prep
    export = Export(model, weight(model), names=column_names(model), most=covered(model))
    while export.solves < rounds:
        if budget.expired(0.05):
            export.stopped = "time limit"
            break
        h = _highs(None if time_limit is None else budget.remaining())
        h.passModel(highs_model(export))
        with solver_output():
            h.run()
        export.solves += 1
        status = h.getModelStatus()
        if status != highspy.HighsModelStatus.kOptimal or int(h.getInfo().primal_solution_status) != 2:
            export.stopped = ("time limit" if status == highspy.HighsModelStatus.kTimeLimit
                              else h.modelStatusToString(status))
            break
        x = np.asarray(h.getSolution().col_value, dtype=float)
        routes = model.extract(x[:model.nb])
        plan = prep.to_plan(routes)
        export.plan = plan
        ev = evaluate(instance, plan)
        count = int(round(float(np.sum(x[:len(model.pairs)]))))
        export.most = count  # the model's most fires: cuts added later only lower it
        figure, true = _model_figure(model, x), prep.figure_of(ev)
        if int(ev.mitigated) == count and abs(true - figure) <= max(1e-9, REL_TOL * abs(true)):
            export.tight, export.stopped = True, "converged"
            break
        if not model.refine(routes, x[model.nb:]):
            export.stopped = "stalled"
            break
    else:
        if rounds > 0:
            export.stopped = "rounds"
    export.seconds = time.perf_counter() - started
    return export


def header(export: Export) -> list[str]:
    """The comment lines that open the file: what it is, what it optimises, whether it is tight."""
    model, inst = export.model, export.model.prep.instance
    fig = export.objective
    if export.tight:
        state = (f"tight: milp's cut loop converged after {export.solves} solve(s); the optimum "
                 "of this file is the lexicographic optimum")
    elif export.stopped == "not run":
        state = ("not tightened (no cut round run): tangents under-estimate the quench time and "
                 "the area, so the optimum of this file is a lower bound")
    else:
        state = (f"not tight: the cut loop stopped ({export.stopped}) after {export.solves} "
                 "solve(s); the optimum of this file is a lower bound")
    return [
        f"creds-toolkit: milp's arc-flow model of instance {inst.name!r}",
        f"instance content hash {inst.content_hash}",
        f"minimise {fig} + W * (K - fires mitigated), W = {export.weight:g} (more than any "
        f"{fig} of a solution): the most fires first, then the least {fig}",
        f"K = {export.most}: no solution of this model mitigates more fires ({covered(model)} "
        f"can be reached in time by some UAV); starts at least {DEADLINE_EPS:g} s before "
        "each deadline",
        state,
        "variables: assign_U_F, first_U_F, next_U_F_G, last_U_F (binary), start_U_F, "
        "quench_U_F, area_F, makespan",
        "read a solver's values back with: creds import-solution INSTANCE VALUES -o SOLUTION.json",
    ]


def write(export: Export, path: str | os.PathLike[str]) -> Path:
    """Write the model to ``path`` (``.mps`` or ``.lp``), complete or not at all.

    HiGHS writes the file (free MPS, or CPLEX LP); :func:`header` is put in
    front of it as comment lines (``*`` in MPS, ``\\`` in LP).
    """
    from instances import atomic_path

    p = Path(path)
    fmt = p.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(f"{p}: expected a .mps or .lp file name")
    mark = "*" if fmt == "mps" else "\\"
    h = _highs(None)
    with atomic_path(p) as tmp:
        h.passModel(highs_model(export))
        with solver_output():
            status = h.writeModel(str(tmp))
        import highspy

        if status != highspy.HighsStatus.kOk or not tmp.exists():
            raise OSError(f"{p}: HiGHS could not write the model")
        body = tmp.read_text(encoding="utf-8")
        lines = [f"{mark} {line}" for line in header(export)]
        tmp.write_text("\n".join(lines) + "\n" + body, encoding="utf-8")
    return p
