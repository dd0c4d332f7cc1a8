"""REDS: each UAV's bundle and path by greedy marginal-cost insertion (Algorithm 1).

UAV ``i`` keeps its bundle ``b_i`` (tasks in the order they were added), its
path ``mu_i`` (the order of execution), and reads its own row of the winning
bids ``y_i`` and winners ``z_i`` (:class:`creds.consensus.Beliefs`). In a
bundle phase it computes the marginal cost ``C_ij`` of every task it may bid
on (observed, not in its bundle), keeps the *valid* ones (``C_ij`` beats the
known winning bid ``y_ij``; ties by UAV index), adds the best valid task
(ties: the lowest fire index) to the end of its bundle and at its best
position in the path, and records its bid. After consensus, a UAV that lost a
task releases it and every task it added later, resetting their bids.

Marginal costs depend only on the UAV's own path, so they are cached and
recomputed only when the path changes; a UAV whose last attempt failed is
skipped until its path or its beliefs row changes.

The steps are compiled kernels (:mod:`creds.kernels`), re-exported here under
their names: :func:`add_one`, :func:`bundle_phase`, :func:`release`,
:func:`release_all`. They work on a :class:`creds.kernels.KState`, the
team's bundles, paths and schedules, one row per UAV.
"""

from __future__ import annotations

from .kernels import KState, add_one, bundle_phase, new_state, release, release_all

__all__ = ["KState", "add_one", "bundle_phase", "new_state", "release", "release_all"]
