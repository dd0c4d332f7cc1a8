"""Planners: CREDS (REDS auction + DPMC/baseline costs + conflict-aware consensus),
a centralized greedy peer, simple heuristics, OMS search and the mission simulation.

Every planner is reachable by name through :mod:`analysis.registry` (the layer
that joins them with the exact solvers) and returns an :class:`instances.Result`
scored by the shared evaluator.
"""
