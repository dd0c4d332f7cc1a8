"""The immutable problem data: mission area, UAVs and fires."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from . import physics
from .errors import InstanceError

INSTANCE_FORMAT = "creds-instance/1"

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class FieldRange:
    """The range of one numeric field of an instance, where the physics stays finite.

    A value must lie in ``[lo, hi]``, or be exactly 0 where ``zero`` is set
    (a fire that never grows, a point fire, a UAV that senses nothing).

    Parameters
    ----------
    lo, hi
        The bounds of the range (inclusive).
    unit
        The unit, for the message.
    zero
        Whether 0 is also accepted (below ``lo``).
    """

    lo: float
    hi: float
    unit: str
    zero: bool = False

    def text(self) -> str:
        """``"[0.001, 1e+09] m^2/s"``."""
        return f"[{self.lo:g}, {self.hi:g}] {self.unit}"

    def phrase(self) -> str:
        """``"in [0.001, 1e+09] m^2/s"``, or ``"0 or in [...]"`` where 0 is accepted too."""
        return f"0 or in {self.text()}" if self.zero and self.lo > 0 else f"in {self.text()}"

    def holds(self, value: float) -> bool:
        """Whether ``value`` is in the range."""
        return (self.lo <= value <= self.hi) or (self.zero and value == 0.0)


#: The range of every numeric field (also in ``schemas/creds-instance-1.schema.json``). Chosen so every
#: derived quantity stays finite in float64 (max ~1.8e308), with room for any physical
#: instance: with ``q <= 1e9`` and a spreading fire's ``s >= 1e-6`` the critical radius
#: ``q / (2 pi s)`` is at most 1.6e14 m and ``r_c / s`` at most 1.6e20 s, so a deadline is at
#: most ``1e9 + 1.6e20`` s; a quench time is at most ``37 r_c / s`` (``-ln(1 - rho) - rho``
#: is at most 36.7 for a float ``rho < 1``) ~ 5.9e21 s, or ``pi r0^2 / q <= 3.2e15`` s for a fire
#: that does not spread; a flight at most ``1.5e7 m / 1e-3 m/s`` ~ 1.5e10 s; so a completion
#: time after ``n`` fires stays below ``n * 6e21`` s, a radius at a start below ``r_c``
#: (or ``r0``), an area below 8e28 m^2 per fire, and the expansion ratio (area over the
#: initial area, a positive radius being at least 1e-6 m) below ``n * 3e40``: all finite for
#: any ``n`` that fits in memory. The upper ends are also far beyond any physical fire or UAV
#: (10,000 km areas, 10 km/s, 1 km/s spread, 31 years).
RANGES: dict[str, FieldRange] = {
    "area.width": FieldRange(1e-3, 1e7, "m"),
    "area.height": FieldRange(1e-3, 1e7, "m"),
    "uavs.speed": FieldRange(1e-3, 1e4, "m/s"),
    "uavs.quench_rate": FieldRange(1e-3, 1e9, "m^2/s"),
    "uavs.sensing_radius": FieldRange(0.0, 1e7, "m"),
    "fires.radius": FieldRange(1e-6, 1e6, "m", zero=True),
    "fires.spread_rate": FieldRange(1e-6, 1e3, "m/s", zero=True),
    "fires.ignition_time": FieldRange(0.0, 1e9, "s"),
}

_UAV_FIELDS = ("x", "y", "speed", "quench_rate", "sensing_radius")
_FIRE_FIELDS = ("x", "y", "radius", "spread_rate")
_TOP_KEYS = {"format", "name", "area", "uavs", "fires", "meta"}
_AREA_KEYS = {"width", "height"}
_UAV_KEYS = {"id", *_UAV_FIELDS}
_FIRE_KEYS = {"id", *_FIRE_FIELDS, "ignition_time"}


def _frozen(a: Any, shape_last: int | None = None) -> FloatArray:
    arr = np.array(a, dtype=float)
    if shape_last is not None and arr.size == 0:
        arr = arr.reshape(0, shape_last)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Instance:
    """One planning problem (``creds-instance/1``).

    UAV and fire data are read-only numpy arrays in the order of the ids.
    Build variants with :meth:`replace`; derived matrices (distances,
    deadlines) are computed once and cached.

    Parameters
    ----------
    name
        Instance name.
    width, height
        Mission area, metres; the area is ``[0, width] x [0, height]``.
    uav_ids
        UAV identifiers, unique.
    uav_xy
        ``(m, 2)`` start positions (m).
    speed
        ``(m,)`` speeds (m/s), positive.
    quench_rate
        ``(m,)`` area quench rates (m^2/s), positive.
    sensing_radius
        ``(m,)`` sensing radii (m), non-negative.
    fire_ids
        Fire identifiers, unique.
    fire_xy
        ``(n, 2)`` fire centres (m).
    radius
        ``(n,)`` initial radii at ignition (m), non-negative.
    spread_rate
        ``(n,)`` radial spread rates (m/s), non-negative.
    ignition_time
        ``(n,)`` ignition times (s), non-negative; > 0 for pop-up fires.
    meta
        Free-form provenance (generator, seed, parameters); written to JSON.
    """

    name: str
    width: float
    height: float
    uav_ids: tuple[str, ...]
    uav_xy: FloatArray
    speed: FloatArray
    quench_rate: FloatArray
    sensing_radius: FloatArray
    fire_ids: tuple[str, ...]
    fire_xy: FloatArray
    radius: FloatArray
    spread_rate: FloatArray
    ignition_time: FloatArray
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "uav_ids", tuple(str(u) for u in self.uav_ids))
        set_(self, "fire_ids", tuple(str(f) for f in self.fire_ids))
        set_(self, "width", float(self.width))
        set_(self, "height", float(self.height))
        set_(self, "uav_xy", _frozen(self.uav_xy, 2))
        set_(self, "fire_xy", _frozen(self.fire_xy, 2))
        for name in ("speed", "quench_rate", "sensing_radius"):
            set_(self, name, _frozen(getattr(self, name)))
        for name in ("radius", "spread_rate", "ignition_time"):
            set_(self, name, _frozen(getattr(self, name)))
        set_(self, "meta", dict(self.meta))
        self._validate()

    # ------------------------------------------------------------------ checks
    def _validate(self) -> None:
        m, n = len(self.uav_ids), len(self.fire_ids)
        if m == 0:
            raise InstanceError("at least one UAV is required", field="uavs")
        for label, value in (("area.width", self.width), ("area.height", self.height)):
            if not math.isfinite(value) or value <= 0:
                raise InstanceError(f"must be a finite positive number, got {value!r}", field=label)
            _check_range(RANGES[label], value, label)
        shapes = {
            "uav_xy": (self.uav_xy, (m, 2)),
            "speed": (self.speed, (m,)),
            "quench_rate": (self.quench_rate, (m,)),
            "sensing_radius": (self.sensing_radius, (m,)),
            "fire_xy": (self.fire_xy, (n, 2)),
            "radius": (self.radius, (n,)),
            "spread_rate": (self.spread_rate, (n,)),
            "ignition_time": (self.ignition_time, (n,)),
        }
        for label, (arr, shape) in shapes.items():
            if arr.shape != shape:
                raise InstanceError(f"shape {arr.shape} does not match {shape}", field=label)
        _check_ids(self.uav_ids, "uavs")
        _check_ids(self.fire_ids, "fires")
        checks = (
            ("uavs", "x", self.uav_xy[:, 0], None),
            ("uavs", "y", self.uav_xy[:, 1], None),
            ("uavs", "speed", self.speed, "positive"),
            ("uavs", "quench_rate", self.quench_rate, "positive"),
            ("uavs", "sensing_radius", self.sensing_radius, "nonnegative"),
            ("fires", "x", self.fire_xy[:, 0], None),
            ("fires", "y", self.fire_xy[:, 1], None),
            ("fires", "radius", self.radius, "nonnegative"),
            ("fires", "spread_rate", self.spread_rate, "nonnegative"),
            ("fires", "ignition_time", self.ignition_time, "nonnegative"),
        )
        for group, key, arr, rule in checks:
            for k, v in enumerate(arr):
                where = f"{group}[{k}].{key}"
                v = float(v)
                if not math.isfinite(v):
                    raise InstanceError(f"must be finite, got {v!r}", field=where)
                if rule == "positive" and v <= 0:
                    raise InstanceError(f"must be positive, got {v!r}", field=where)
                if rule == "nonnegative" and v < 0:
                    raise InstanceError(f"must be non-negative, got {v!r}", field=where)
                if rule is not None:
                    _check_range(RANGES[f"{group}.{key}"], v, where)
        for group, xy in (("uavs", self.uav_xy), ("fires", self.fire_xy)):
            for k, (x, y) in enumerate(xy):
                for key, val, hi in (("x", float(x), self.width), ("y", float(y), self.height)):
                    if not 0.0 <= val <= hi:
                        raise InstanceError(
                            f"{val!r} is outside the mission area [0, {hi:g}]",
                            field=f"{group}[{k}].{key}",
                        )

    # ------------------------------------------------------------------ sizes
    @property
    def n_uavs(self) -> int:
        """Number of UAVs ``m``."""
        return len(self.uav_ids)

    @property
    def n_fires(self) -> int:
        """Number of fires ``n``."""
        return len(self.fire_ids)

    def uav_index(self, uav_id: str) -> int:
        """Index of the UAV with id ``uav_id`` (``KeyError`` if unknown)."""
        return self._uav_pos[uav_id]

    def fire_index(self, fire_id: str) -> int:
        """Index of the fire with id ``fire_id`` (``KeyError`` if unknown)."""
        return self._fire_pos[fire_id]

    @cached_property
    def _uav_pos(self) -> dict[str, int]:
        return {u: k for k, u in enumerate(self.uav_ids)}

    @cached_property
    def _fire_pos(self) -> dict[str, int]:
        return {f: k for k, f in enumerate(self.fire_ids)}

    # --------------------------------------------------------- derived matrices
    @cached_property
    def uav_fire_distance(self) -> FloatArray:
        """``(m, n)`` distances from UAV starts to fire centres (m)."""
        d = np.linalg.norm(self.uav_xy[:, None, :] - self.fire_xy[None, :, :], axis=-1)
        d.setflags(write=False)
        return d

    @cached_property
    def fire_fire_distance(self) -> FloatArray:
        """``(n, n)`` distances between fire centres (m)."""
        d = np.linalg.norm(self.fire_xy[:, None, :] - self.fire_xy[None, :, :], axis=-1)
        d.setflags(write=False)
        return d

    @cached_property
    def critical_radius(self) -> FloatArray:
        """``(m, n)`` critical radii ``r_c_ij`` (m)."""
        r = physics.critical_radius(self.quench_rate[:, None], self.spread_rate[None, :])
        r.setflags(write=False)
        return r

    @cached_property
    def deadlines(self) -> FloatArray:
        """``(m, n)`` absolute deadlines ``tau_d_ij`` (s); start must be strictly earlier."""
        d = physics.deadline(
            self.radius[None, :],
            self.spread_rate[None, :],
            self.ignition_time[None, :],
            self.quench_rate[:, None],
        )
        d = np.broadcast_to(d, (self.n_uavs, self.n_fires)).copy()
        d.setflags(write=False)
        return d

    @cached_property
    def scalars(self) -> dict[str, Any]:
        """The per-fire and per-UAV data as Python lists (cached), for scalar hot loops.

        Keys: ``fx``, ``fy``, ``r0``, ``s``, ``t0`` (per fire), ``speed``,
        ``quench_rate``, ``uav_xy`` (per UAV), ``deadlines``, ``critical_radius``
        and ``quench_coef`` (``r_c / s``) (``m`` lists of ``n``).
        """
        return {
            "fx": self.fire_xy[:, 0].tolist(), "fy": self.fire_xy[:, 1].tolist(),
            "r0": self.radius.tolist(), "s": self.spread_rate.tolist(),
            "t0": self.ignition_time.tolist(), "speed": self.speed.tolist(),
            "quench_rate": self.quench_rate.tolist(), "deadlines": self.deadlines.tolist(),
            "critical_radius": self.critical_radius.tolist(), "uav_xy": self.uav_xy.tolist(),
            "quench_coef": self._quench_coef.tolist(),
        }

    @property
    def _quench_coef(self) -> FloatArray:
        """``(m, n)`` ``r_c / s`` (0 where a fire does not spread): see ``physics.quench_time_coef``."""
        s = self.spread_rate[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(s > 0, self.critical_radius / np.where(s > 0, s, 1.0), 0.0)

    @property
    def initial_area(self) -> FloatArray:
        """``(n,)`` areas at ignition (m^2)."""
        return np.pi * self.radius**2

    def radius_at(self, t: float | npt.ArrayLike) -> FloatArray:
        """Radii of all fires, unquenched, at absolute time ``t``."""
        return physics.radius_at(self.radius, self.spread_rate, self.ignition_time, t)

    # ------------------------------------------------------------------ variants
    def replace(self, **changes: Any) -> Instance:
        """Return a validated copy with the given fields replaced."""
        return dataclasses.replace(self, **changes)

    def subset(self, fires: Sequence[int] | None = None, uavs: Sequence[int] | None = None) -> Instance:
        """Return the instance restricted to the given fire and UAV indices."""
        f = np.arange(self.n_fires) if fires is None else np.asarray(fires, dtype=int)
        u = np.arange(self.n_uavs) if uavs is None else np.asarray(uavs, dtype=int)
        return self.replace(
            uav_ids=tuple(self.uav_ids[k] for k in u),
            uav_xy=self.uav_xy[u],
            speed=self.speed[u],
            quench_rate=self.quench_rate[u],
            sensing_radius=self.sensing_radius[u],
            fire_ids=tuple(self.fire_ids[k] for k in f),
            fire_xy=self.fire_xy[f],
            radius=self.radius[f],
            spread_rate=self.spread_rate[f],
            ignition_time=self.ignition_time[f],
        )

    # ------------------------------------------------------------------ JSON
    def to_dict(self) -> dict[str, Any]:
        """The ``creds-instance/1`` document of this instance."""
        doc: dict[str, Any] = {
            "format": INSTANCE_FORMAT,
            "name": self.name,
            "area": {"width": _num(self.width), "height": _num(self.height)},
            "uavs": [
                {
                    "id": uid,
                    "x": _num(self.uav_xy[k, 0]),
                    "y": _num(self.uav_xy[k, 1]),
                    "speed": _num(self.speed[k]),
                    "quench_rate": _num(self.quench_rate[k]),
                    "sensing_radius": _num(self.sensing_radius[k]),
                }
                for k, uid in enumerate(self.uav_ids)
            ],
            "fires": [
                {
                    "id": fid,
                    "x": _num(self.fire_xy[k, 0]),
                    "y": _num(self.fire_xy[k, 1]),
                    "radius": _num(self.radius[k]),
                    "spread_rate": _num(self.spread_rate[k]),
                    "ignition_time": _num(self.ignition_time[k]),
                }
                for k, fid in enumerate(self.fire_ids)
            ],
        }
        if self.meta:
            doc["meta"] = _jsonable(self.meta)
        return doc

    def to_json(self) -> str:
        """Canonical JSON text (stable key order, shortest round-trip floats)."""
        return json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n"

    @cached_property
    def content_hash(self) -> str:
        """SHA-256 of the canonical problem data (name and meta excluded)."""
        doc = self.to_dict()
        doc.pop("name", None)
        doc.pop("meta", None)
        text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @classmethod
    def from_dict(cls, doc: Any, *, source: str | None = None) -> Instance:
        """Build and validate an instance from a ``creds-instance/1`` document.

        Raises
        ------
        InstanceError
            With the source and the offending field, on any invalid input.
        """
        try:
            return cls._from_dict(doc)
        except InstanceError as err:
            raise (err.with_source(source) if source else err) from None

    @classmethod
    def _from_dict(cls, doc: Any) -> Instance:
        if not isinstance(doc, dict):
            raise InstanceError("top level must be a JSON object")
        fmt = doc.get("format")
        if fmt is None:
            raise InstanceError("missing", field="format")
        if fmt != INSTANCE_FORMAT:
            raise InstanceError(
                f"unknown format {fmt!r} (this toolkit reads {INSTANCE_FORMAT!r})", field="format"
            )
        _no_unknown(doc, _TOP_KEYS, None)
        name = doc.get("name", "unnamed")
        if not isinstance(name, str):
            raise InstanceError("must be a string", field="name")
        area = _get(doc, "area", dict, "area")
        _no_unknown(area, _AREA_KEYS, "area")
        width = _number(area, "width", "area.width")
        height = _number(area, "height", "area.height")
        uavs = _get(doc, "uavs", list, "uavs")
        fires = _get(doc, "fires", list, "fires")
        uav_ids, uav_rows = [], []
        for k, u in enumerate(uavs):
            where = f"uavs[{k}]"
            if not isinstance(u, dict):
                raise InstanceError("must be an object", field=where)
            _no_unknown(u, _UAV_KEYS, where)
            uav_ids.append(_ident(u, where))
            uav_rows.append([_number(u, key, f"{where}.{key}") for key in _UAV_FIELDS])
        fire_ids, fire_rows = [], []
        for k, f in enumerate(fires):
            where = f"fires[{k}]"
            if not isinstance(f, dict):
                raise InstanceError("must be an object", field=where)
            _no_unknown(f, _FIRE_KEYS, where)
            fire_ids.append(_ident(f, where))
            row = [_number(f, key, f"{where}.{key}") for key in _FIRE_FIELDS]
            t0 = _number(f, "ignition_time", f"{where}.ignition_time") if "ignition_time" in f else 0.0
            fire_rows.append(row + [t0])
        meta = doc.get("meta", {})
        if not isinstance(meta, dict):
            raise InstanceError("must be an object", field="meta")
        U = np.array(uav_rows, dtype=float).reshape(-1, 5)
        F = np.array(fire_rows, dtype=float).reshape(-1, 5)
        return cls(
            name=name,
            width=width,
            height=height,
            uav_ids=tuple(uav_ids),
            uav_xy=U[:, 0:2],
            speed=U[:, 2],
            quench_rate=U[:, 3],
            sensing_radius=U[:, 4],
            fire_ids=tuple(fire_ids),
            fire_xy=F[:, 0:2],
            radius=F[:, 2],
            spread_rate=F[:, 3],
            ignition_time=F[:, 4],
            meta=meta,
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Instance):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(self.content_hash)

    def __repr__(self) -> str:
        return f"Instance(name={self.name!r}, uavs={self.n_uavs}, fires={self.n_fires})"


def _check_range(rng: FieldRange, value: float, where: str) -> None:
    if not rng.holds(value):
        raise InstanceError(f"must be {rng.phrase()} (where the physics stays finite), "
                            f"got {value!r}", field=where)


def _no_unknown(obj: dict[str, Any], known: set[str], where: str | None) -> None:
    """Reject keys this format version does not define (a typo would be ignored silently)."""
    for key in obj:
        if key not in known:
            raise InstanceError(
                f"unknown key {key!r} (creds-instance/1 defines: {', '.join(sorted(known))})",
                field=f"{where}.{key}" if where else str(key),
            )


def _check_ids(ids: tuple[str, ...], group: str) -> None:
    seen: dict[str, int] = {}
    for k, i in enumerate(ids):
        if i == "":
            raise InstanceError("must be a non-empty string", field=f"{group}[{k}].id")
        if i in seen:
            raise InstanceError(
                f"duplicate id {i!r} (also {group}[{seen[i]}])", field=f"{group}[{k}].id"
            )
        seen[i] = k


def _get(doc: dict[str, Any], key: str, typ: type, where: str) -> Any:
    if key not in doc:
        raise InstanceError("missing", field=where)
    val = doc[key]
    if not isinstance(val, typ):
        raise InstanceError(f"must be a JSON {'object' if typ is dict else 'array'}", field=where)
    return val


def _number(obj: dict[str, Any], key: str, where: str) -> float:
    if key not in obj:
        raise InstanceError("missing", field=where)
    val = obj[key]
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise InstanceError(f"must be a number, got {json.dumps(val)[:40]}", field=where)
    try:
        out = float(val)
    except OverflowError:
        raise InstanceError("number out of range", field=where) from None
    if not math.isfinite(out):
        raise InstanceError(f"must be finite, got {val!r}", field=where)
    return out


def _ident(obj: dict[str, Any], where: str) -> str:
    if "id" not in obj:
        raise InstanceError("missing", field=f"{where}.id")
    val = obj["id"]
    if not isinstance(val, str) or not val:
        raise InstanceError("must be a non-empty string", field=f"{where}.id")
    return val


def _num(x: float) -> float | int:
    """Write integral values as ints, others as shortest round-trip floats."""
    x = float(x)
    if x.is_integer() and abs(x) < 2**53:
        return int(x)
    return x


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return obj
