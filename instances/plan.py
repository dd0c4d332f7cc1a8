"""Plans: one ordered route of fire indices per UAV."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .errors import SolutionError

if TYPE_CHECKING:
    from .instance import Instance


@dataclass(frozen=True)
class Plan:
    """Routes of fire indices, ``routes[i]`` for UAV ``i``.

    A fire is in at most one route. Use :meth:`from_ids` / :meth:`to_ids` to
    convert from and to the id-keyed routes of ``creds-solution/1``.
    """

    routes: tuple[tuple[int, ...], ...]

    def __init__(self, routes: Iterable[Iterable[int]]):
        object.__setattr__(self, "routes", tuple(tuple(int(j) for j in r) for r in routes))

    @classmethod
    def empty(cls, n_uavs: int) -> Plan:
        """The plan with every route empty (always valid)."""
        return cls([()] * n_uavs)

    @property
    def n_uavs(self) -> int:
        """Number of routes."""
        return len(self.routes)

    def assigned(self) -> list[int]:
        """All fire indices in any route."""
        return [j for r in self.routes for j in r]

    def owner(self, n_fires: int) -> list[int]:
        """UAV index per fire, ``-1`` for unrouted fires."""
        out = [-1] * n_fires
        for i, r in enumerate(self.routes):
            for j in r:
                out[j] = i
        return out

    def validate(self, instance: Instance) -> None:
        """Raise :class:`SolutionError` unless this plan fits ``instance``."""
        if len(self.routes) != instance.n_uavs:
            raise SolutionError(
                f"plan has {len(self.routes)} routes for {instance.n_uavs} UAVs", field="routes"
            )
        seen: dict[int, int] = {}
        n = instance.n_fires
        for i, r in enumerate(self.routes):
            for j in r:
                if not 0 <= j < n:
                    raise SolutionError(f"fire index {j} out of range", field=f"routes[{i}]")
                if j in seen:
                    raise SolutionError(
                        f"fire {instance.fire_ids[j]!r} appears twice (routes of "
                        f"{instance.uav_ids[seen[j]]!r} and {instance.uav_ids[i]!r})",
                        field="routes",
                    )
                seen[j] = i

    @classmethod
    def from_ids(cls, instance: Instance, routes: Mapping[str, Sequence[str]]) -> Plan:
        """Build a plan from ``{uav_id: [fire_id, ...]}``; UAVs left out get empty routes."""
        if not isinstance(routes, Mapping):
            raise SolutionError("must be an object mapping UAV ids to lists of fire ids", field="routes")
        out: list[list[int]] = [[] for _ in range(instance.n_uavs)]
        for uid, seq in routes.items():
            try:
                i = instance.uav_index(uid)
            except KeyError:
                raise SolutionError(f"unknown UAV {uid!r}", field="routes") from None
            if not isinstance(seq, (list, tuple)):
                raise SolutionError("must be a list of fire ids", field=f"routes.{uid}")
            for fid in seq:
                try:
                    out[i].append(instance.fire_index(fid))
                except (KeyError, TypeError):
                    raise SolutionError(f"unknown fire {fid!r}", field=f"routes.{uid}") from None
        plan = cls(out)
        plan.validate(instance)
        return plan

    def to_ids(self, instance: Instance) -> dict[str, list[str]]:
        """``{uav_id: [fire_id, ...]}`` for every UAV."""
        return {
            instance.uav_ids[i]: [instance.fire_ids[j] for j in r] for i, r in enumerate(self.routes)
        }
