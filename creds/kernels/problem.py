"""The kernels' data: :class:`KProblem` (one planning call) and :class:`KState` (the team's plans).

Every planner kernel works on the arrays of a :class:`KProblem` (static data
of one planning call, times relative to the planning clock) and, for the
planner, a :class:`KState` (the team's bundles, paths, schedules and cached
marginal costs).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .registry import BoolArray, FloatArray, IntArray

# Functional NamedTuples: with real types, not the strings of postponed annotations, which
# typing would compile one by one at import (20 ms of every process).
KProblem = NamedTuple("KProblem", [  # noqa: UP014 (see above)
    ("dist", FloatArray), ("ign", FloatArray), ("r0", FloatArray), ("s", FloatArray),
    ("d0", FloatArray), ("dl", FloatArray), ("crit", FloatArray), ("coef", FloatArray),
    ("rc", FloatArray), ("v", FloatArray), ("q", FloatArray), ("origin_time", FloatArray),
    ("base", FloatArray), ("cand", IntArray), ("ncand", IntArray), ("kind", int),
])
KProblem.__doc__ = """Static arrays of one planning call (relative times), for the kernels.

Per fire: ``dist`` (n, n), ``ign``, ``r0``, ``s``. Per UAV and fire:
``d0`` (distance from the UAV's origin), ``dl`` (deadline minus
``FEAS_TOL``), ``crit`` (critical radius, physics), ``coef`` (``crit / s``,
0 where the fire does not spread), ``rc`` (the slack
radius of the DPMC term: ``crit``, or ``r0 + 1e6`` for a fire that does
not spread). Per UAV: ``v``, ``q``, ``origin_time``, ``base`` (the
locked task's terms, ``(m, 2)``). Candidates: ``cand`` ``(m, K)`` padded,
``ncand``. ``kind``: a code of :data:`creds.kernels.costs.KINDS`.
"""


KState = NamedTuple("KState", [  # noqa: UP014 (see above)
    ("bundle", IntArray), ("blen", IntArray), ("path", IntArray), ("plen", IntArray),
    ("inb", BoolArray), ("before", FloatArray), ("prefix", FloatArray), ("start", FloatArray),
    ("comp", FloatArray), ("scost", FloatArray), ("C", FloatArray), ("eta", IntArray),
    ("cvalid", BoolArray), ("blocked", BoolArray),
])
KState.__doc__ = """The team's planning state: one row per UAV.

``bundle``/``blen`` (order of addition), ``path``/``plen`` (order of
execution), ``inb`` (fire in the bundle), the current path's schedule
(``before`` (m, n + 1), ``prefix`` (m, 2, n + 1), ``start``/``comp``
relative, ``scost``), the cached marginal costs ``C``/``eta`` (m, K) and
whether they are current (``cvalid``), and ``blocked`` (the last bid
attempt found no valid task).
"""


def new_state(m: int, n: int, kmax: int) -> KState:
    """An empty :class:`KState` (no bundles; schedules to be filled by :func:`reset_schedules`)."""
    return KState(
        bundle=np.zeros((m, n), dtype=np.int64), blen=np.zeros(m, dtype=np.int64),
        path=np.zeros((m, n), dtype=np.int64), plen=np.zeros(m, dtype=np.int64),
        inb=np.zeros((m, n), dtype=np.bool_), before=np.zeros((m, n + 1)),
        prefix=np.zeros((m, 2, n + 1)), start=np.zeros((m, n)), comp=np.zeros((m, n)),
        scost=np.zeros(m), C=np.full((m, max(kmax, 1)), np.inf),
        eta=np.zeros((m, max(kmax, 1)), dtype=np.int64), cvalid=np.zeros(m, dtype=np.bool_),
        blocked=np.zeros(m, dtype=np.bool_),
    )


def as_kproblem(**arrays: Any) -> KProblem:
    """A :class:`KProblem` with every array contiguous, writable and of the kernel's dtype."""
    out: dict[str, Any] = {}
    for name in KProblem._fields:
        val = arrays[name]
        if name == "kind":
            out[name] = int(val)
            continue
        dt = np.int64 if name in ("cand", "ncand") else np.float64
        if (type(val) is np.ndarray and val.dtype == dt and val.flags.c_contiguous
                and val.flags.writeable):
            out[name] = val  # already the kernel's type (np.require's checks cost more)
        else:
            # writable, like the warm-up's arrays: a read-only array (an instance's frozen
            # data) is another type to numba and would compile a second specialization
            out[name] = np.require(val, dtype=dt, requirements=("C", "W"))
    return KProblem(**out)

