"""Exact solvers of the static problem (docs/design.md), behind the registry's ``solve`` signature.

Backends
--------
``enumeration`` (registry ``enumerate``)
    Brute force over assignments and orders, at most 8 free fires: the oracle.
``routes``
    Per-UAV label-setting enumeration of every feasible fire set with its best
    order, then a set-packing MILP; a column-generation bound when the
    enumeration is too large.
``milp``
    Arc-flow MILP (cvxpy + HiGHS) with tangent cuts on the convex quench time.
``cpsat``
    OR-Tools CP-SAT, one circuit per UAV, integer time, tangent envelopes.

Every backend is a formulation behind one skeleton (:mod:`exact.backend`:
options dataclass, prepared problem, first incumbent from the start plans,
count phase, figure phase, result), handles the lexicographic objective
(count first, then the figure) in two phases (:mod:`exact.driver` for the
shared count rounds and network-guided cutoffs) and returns an
:class:`instances.Result` built by the shared evaluator, with a proven bound
(:mod:`exact.bounds`). Every ``solve`` takes ``start_plans``,
``on_incumbent`` and ``on_bound`` (:mod:`exact.progress`).
"""
