"""Mid-mission state, shared by the evaluator, the planners and the simulation."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .errors import SolutionError

if TYPE_CHECKING:
    from .instance import Instance


@dataclass(frozen=True, eq=False)
class MissionState:
    """Where the team stands at clock ``time``.

    Parameters
    ----------
    time
        Current clock (s).
    positions
        ``(m, 2)`` positions from which each UAV's next leg starts (m).
    ready_times
        ``(m,)`` absolute time at which each UAV is free at ``positions``
        (``>= time``; later than ``time`` for a UAV still quenching).
    done
        Fire indices already quenched or being quenched: excluded from plans
        and from the figures.
    locked
        Per UAV, the fire index its route must start with (the task it is
        already flying to), or ``None``.
    """

    time: float
    positions: npt.NDArray[np.float64]
    ready_times: npt.NDArray[np.float64]
    done: frozenset[int] = frozenset()
    locked: tuple[int | None, ...] = ()

    def __post_init__(self) -> None:
        pos = np.array(self.positions, dtype=float).reshape(-1, 2)
        ready = np.array(self.ready_times, dtype=float).reshape(-1)
        pos.setflags(write=False)
        ready.setflags(write=False)
        object.__setattr__(self, "positions", pos)
        object.__setattr__(self, "ready_times", ready)
        object.__setattr__(self, "time", float(self.time))
        object.__setattr__(self, "done", frozenset(int(j) for j in self.done))
        locked = tuple(None if j is None else int(j) for j in self.locked)
        if not locked:
            locked = (None,) * len(pos)
        object.__setattr__(self, "locked", locked)
        if len(ready) != len(pos) or len(locked) != len(pos):
            raise ValueError("positions, ready_times and locked must have one entry per UAV")

    @classmethod
    def initial(cls, instance: Instance) -> MissionState:
        """The state at time 0: every UAV at its start, nothing done."""
        return cls(0.0, instance.uav_xy, np.zeros(instance.n_uavs))

    @classmethod
    def at(
        cls,
        instance: Instance,
        time: float,
        positions: npt.ArrayLike | None = None,
        ready_times: npt.ArrayLike | None = None,
        done: Iterable[int] = (),
        locked: Sequence[int | None] | None = None,
    ) -> MissionState:
        """Convenience constructor with defaults from ``instance``."""
        m = instance.n_uavs
        pos = instance.uav_xy if positions is None else positions
        ready = np.full(m, float(time)) if ready_times is None else ready_times
        return cls(float(time), np.asarray(pos), np.asarray(ready), frozenset(done),
                   tuple(locked) if locked is not None else (None,) * m)

    def validate(self, instance: Instance) -> None:
        """Raise :class:`SolutionError` unless this state fits ``instance``."""
        m = instance.n_uavs
        if self.positions.shape != (m, 2):
            raise SolutionError(f"state has {len(self.positions)} UAVs, instance {m}", field="state")
        if not np.isfinite(self.positions).all() or not np.isfinite(self.ready_times).all():
            raise SolutionError("positions and ready times must be finite", field="state")
        for j in self.done:
            if not 0 <= j < instance.n_fires:
                raise SolutionError(f"done fire index {j} out of range", field="state.done")
        for i, lock in enumerate(self.locked):
            if lock is not None and (not 0 <= lock < instance.n_fires or lock in self.done):
                raise SolutionError(f"locked fire {lock} of UAV {i} invalid", field="state.locked")
