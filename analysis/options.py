"""The options of every built-in method, declared in one place: name, type, range, default, help.

``creds solve|compare|benchmark --option KEY=VALUE`` checks the options given
against these declarations before any work starts (:func:`check`), and
``creds methods --options`` lists them (:func:`describe`). A method of a
plug-in, which declares nothing here, is still checked by being tried once
(:func:`analysis.cli.common.check_method_options`).

The defaults written here are those of the method modules (a test compares
them); they are the values a method uses when the option is not given. This
module imports nothing heavy: ``creds methods --options`` does not import the
solvers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

#: Option types.
TYPES = ("int", "float", "bool", "choice", "list", "pair", "str")


@dataclass(frozen=True)
class Option:
    """One declared method option.

    Parameters
    ----------
    name
        The key of ``--option KEY=VALUE``.
    type
        One of :data:`TYPES`: ``int`` (a JSON integer), ``float`` (a JSON
        number), ``bool`` (``true``/``false``), ``choice`` (one of
        ``choices``), ``list`` (a comma-separated string or a JSON list of
        ``choices``), ``pair`` (a JSON list of two numbers), ``str`` (any
        string: a name or a path the method checks itself).
    default
        The value the method uses when the option is not given (``None``: the
        method works it out, as ``help`` says).
    help
        One line.
    lo, hi
        The inclusive range of an ``int``/``float`` (or of each number of a ``pair``).
    lo_open
        Whether ``lo`` itself is excluded (a number that must be positive).
    choices
        The valid values of a ``choice`` or the items of a ``list``.
    nullable
        Whether ``null`` is accepted (meaning: the default).
    """

    name: str
    type: str
    default: Any
    help: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple[str, ...] = ()
    nullable: bool = False

    def range_text(self) -> str:
        """``"1..256"``, ``"(0, 0.01]"``, ``"one of a, b"``, ``"true/false"``, ...."""
        if self.type == "bool":
            return "true or false"
        if self.type == "str":
            return "a string"
        if self.type == "choice":
            return "one of " + ", ".join(self.choices)
        if self.type == "list":
            return "comma-separated, of " + ", ".join(self.choices)
        if self.type == "int":
            return f"an integer in {_g(self.lo)}..{_g(self.hi)}"
        left = "(" if self.lo_open else "["
        span = f"{left}{_g(self.lo)}, {_g(self.hi)}]"
        return f"two numbers in {span}" if self.type == "pair" else f"a number in {span}"

    def check(self, value: Any) -> None:
        """Raise ``ValueError`` (one line, naming the option and its range) if ``value`` is invalid."""
        if value is None and self.nullable:
            return
        if not self._valid(value):
            raise ValueError(f"{self.name} must be {self.range_text()}, got {_show(value)}")

    def _valid(self, value: Any) -> bool:
        if self.type == "bool":
            return isinstance(value, bool)
        if self.type == "str":
            return isinstance(value, str) and bool(value.strip())
        if self.type == "choice":
            return isinstance(value, str) and value in self.choices
        if self.type == "list":
            items = value.split(",") if isinstance(value, str) else value
            return (isinstance(items, list) and bool(items)
                    and all(isinstance(x, str) and x.strip() in self.choices for x in items))
        if self.type == "pair":
            return (isinstance(value, (list, tuple)) and len(value) == 2
                    and all(self._number_ok(x, integral=False) for x in value))
        return self._number_ok(value, integral=self.type == "int")

    def _number_ok(self, value: Any, *, integral: bool) -> bool:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        if integral and not isinstance(value, int):
            return False
        x = float(value)
        if not math.isfinite(x):
            return False
        if self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo)):
            return False
        return self.hi is None or x <= self.hi


def _g(x: float | None) -> str:
    if x is None:
        return "?"
    if float(x).is_integer() and abs(x) < 1e7:
        return str(int(x))
    return f"{x:g}"


def _show(value: Any) -> str:
    import json

    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


# ---------------------------------------------------------------- the declarations
#: Communication graphs by name (creds.comm's builders); ``complete`` is the default.
GRAPHS = ("complete", "line", "ring")
#: Path costs of creds.costs.COSTS.
COSTS = ("dpmc", "baseline", "area", "sum_start", "slack")
#: Move types of creds.exchange.MOVES.
MOVES = ("insert", "eject", "eject_chain", "pair_insert", "pair", "tails", "move", "swap", "cross",
         "chain", "relay", "cycle", "replace", "reorder")

#: A range well beyond any instance's diagonal (instances.instance.RANGES: sides <= 1e7 m).
_MAX_RANGE_M = 1e8
_BIG = 1_000_000_000

_GRAPH = Option("graph", "choice", "complete",
                "communication graph between the UAVs (by UAV index); not with comm_range",
                choices=GRAPHS)
_COMM_RANGE = Option("comm_range", "float", None,
                     "UAVs within this distance (m) communicate, instead of graph",
                     lo=0.0, hi=_MAX_RANGE_M, nullable=True)
_W1 = Option("w1", "int", 2, "converged after this many iterations with unchanged winners",
             lo=1, hi=10_000)
_MAX_ITER = Option("max_iter", "int", None,
                   "iteration cap before deadlock removal (default: max(3 m, 3 ceil(n / m)), "
                   "more on a graph that is not complete)", lo=1, hi=_BIG, nullable=True)
_MAX_BUNDLE = Option("max_bundle", "int", None, "longest bundle (route) of a UAV (default: none)",
                     lo=1, hi=_BIG, nullable=True)

_CREDS = (
    Option("cost", "choice", "dpmc", "path cost of the auction", choices=COSTS),
    _GRAPH,
    _COMM_RANGE,
    Option("rules", "choice", "auto", "consensus rules: paper (Algorithm 2), cbba, or auto "
           "(paper on a complete graph, cbba otherwise)", choices=("auto", "paper", "cbba")),
    _W1,
    Option("w2", "int", None, "deadlock-removal iterations after the cap (default: m)",
           lo=0, hi=_BIG, nullable=True),
    _MAX_ITER,
    Option("bundle", "choice", "single", "tasks a UAV adds per iteration: single or full",
           choices=("single", "full")),
    _MAX_BUNDLE,
)
_BASELINE = tuple(
    Option("cost", "choice", "baseline", "always baseline (use method creds for other costs)",
           choices=("baseline",)) if o.name == "cost" else o for o in _CREDS)

_NETWORK = (
    Option("network", "bool", True, "prune by the time-expanded network (area, sum_start)"),
    Option("network_resolution", "float", 0.1, "seconds per tick of the network",
           lo=0.0, hi=1e4, lo_open=True),
    Option("network_guess", "float", 0.002,
           "first guessed cutoff above the network's Lagrangian bound (relative)",
           lo=0.0, hi=10.0, lo_open=True),
)

DECLARED: dict[str, tuple[Option, ...]] = {
    "edf": (),
    "creds": _CREDS,
    "baseline": _BASELINE,
    "greedy": (Option("cost", "choice", "dpmc", "insertion cost", choices=COSTS),),
    "creds-exchange": (
        *_CREDS,
        Option("max_rounds", "int", 100, "exchange rounds (0: CREDS' plan)", lo=0, hi=_BIG),
        Option("moves", "list", "all but chain", "move types allowed", choices=MOVES),
        Option("pair_exact", "int", 12, "exact pair move on two routes of at most this many "
               "fires together (0: off)", lo=0, hi=16),
        Option("pair_partners", "int", 4, "idle neighbours a UAV tries the pair move with",
               lo=0, hi=_BIG),
        Option("starts", "int", 3, "CREDS starts the exchange runs from, the best plan kept "
               "(1: CREDS as configured only)", lo=1, hi=4),
    ),
    "cbba": (
        _GRAPH,
        _COMM_RANGE,
        Option("discount", "float", 0.9, "the reward's discount per minute", lo=0.0, hi=1.0,
               lo_open=True),
        _W1,
        Option("max_iter", "int", None, "iteration cap (default from m, n and the graph)",
               lo=1, hi=_BIG, nullable=True),
        _MAX_BUNDLE,
    ),
    "milp": (
        Option("max_rounds", "int", 50, "tangent-cut rounds per phase", lo=0, hi=100_000),
        Option("warm_start", "bool", False, "also start from the routes backend's plan "
               "(a quarter of the time limit)"),
        _NETWORK[0],
        _NETWORK[1],
        Option("network_max_arcs", "int", 150_000, "largest network kept (coarser beyond)",
               lo=1, hi=_BIG),
        _NETWORK[2],
        Option("network_flow_arcs", "int", 20_000, "up to this many pruned arcs the network's "
               "flow joins the figure phase's model", lo=0, hi=_BIG),
        Option("solver", "str", "HIGHS", "the MIP solver: HIGHS or another MIP solver cvxpy "
               "has installed (checked when the run starts)"),
        Option("cutoff", "bool", False, "certificate mode: the best start plan's value is the "
               "cutoff; prove that no better plan exists"),
        Option("start", "str", None, "a creds-solution/1 file whose plan joins the start plans "
               "(auto: none)",
               nullable=True),
    ),
    "cpsat": (
        Option("resolution", "float", 0.01, "seconds per tick of the model's times",
               lo=1e-4, hi=100.0),
        Option("tolerance", "float", 1e-3, "relative gap under which the plan is called optimal",
               lo=0.0, hi=0.01),
        Option("workers", "int", 2, "CP-SAT threads (1: run-to-run deterministic)", lo=1, hi=256),
        Option("max_rounds", "int", 30, "tangent-envelope rounds per phase", lo=0, hi=100_000),
        Option("warm_start", "bool", False, "the routes plan (a quarter of the time limit) as "
               "incumbent, hint and cutoff"),
        Option("linearization_level", "int", None, "CP-SAT's linearization_level (default: the "
               "solver's)", lo=0, hi=2, nullable=True),
        _NETWORK[0],
        _NETWORK[1],
        Option("network_max_arcs", "int", 150_000, "largest network used (coarser beyond)",
               lo=1, hi=_BIG),
        _NETWORK[2],
        Option("network_margins", "pair", [1.0, 0.03], "guessed cutoffs of the finer levels "
               "of a large network (relative)", lo=0.0, hi=10.0, lo_open=True),
        Option("network_memory", "bool", True, "network walks remember the fire they left "
               "(no immediate return): tighter bound"),
        Option("cutoff", "bool", False, "certify the best start plan: prove that no plan "
               "is better (optimal) or report the bound reached"),
    ),
    "routes": (
        Option("max_labels", "int", 1_500_000, "labels enumerated before column generation",
               lo=1, hi=_BIG),
        Option("force_cg", "bool", False, "skip the enumeration (same as mode=cg)"),
        Option("mode", "choice", "auto", "auto (enumerate up to 16 fires), enumerate or cg",
               choices=("auto", "enumerate", "cg")),
        Option("max_columns", "int", 400_000, "columns of branch-and-price", lo=1, hi=_BIG),
        Option("ng_size", "int", 8, "ng-route neighbourhood size", lo=1, hi=64),
        Option("count_only", "bool", False, "stop once the count is proven (branch-and-price: "
               "no figure phase)"),
        Option("beam", "int", 0, "labels per layer of a heuristic pricing run before the exact "
               "one (0: exact pricing only)", lo=0, hi=_BIG),
        Option("pricing", "choice", "auto", "exact pricing: compiled (label setting with "
               "subset dominance), vectorised (numpy, layer by layer) or auto (compiled in "
               "the count phase)", choices=("auto", "compiled", "vectorised")),
    ),
    "enumerate": (
        Option("max_fires", "int", 8, "free fires allowed (the run time grows factorially)",
               lo=0, hi=16),
    ),
}


def declared(method: str) -> tuple[Option, ...] | None:
    """The options of ``method``, or ``None`` if it declares none here (a plug-in)."""
    return DECLARED.get(method)


def check(method: str, options: Mapping[str, Any]) -> None:
    """Refuse an unknown option or a bad value of ``method`` (``ValueError``, one line).

    Does nothing for a method that declares no options here (:func:`declared`).
    """
    decl = declared(method)
    if decl is None:
        return
    known = {o.name: o for o in decl}
    bad = sorted(set(options) - set(known))
    if bad:
        names = ", ".join(known) or "none"
        raise ValueError(f"{method} does not take option(s) {', '.join(bad)}; known: {names}")
    for key, value in options.items():
        known[key].check(value)
    if options.get("graph") is not None and options.get("comm_range") is not None:
        raise ValueError("give either graph or comm_range, not both")


def describe(method: str) -> list[tuple[str, str, str, str]]:
    """Rows ``(name, range, default, help)`` of ``method``'s declared options."""
    rows = []
    for o in declared(method) or ():
        default = "auto" if o.default is None else _show(o.default).strip('"')
        rows.append((o.name, o.range_text(), default, o.help))
    return rows


__all__ = ["DECLARED", "GRAPHS", "TYPES", "Option", "check", "declared", "describe"]
