"""Fire sets of any size: rows of 64-bit words, one bit per fire.

A set of fires over ``nf`` fires is a row of ``words(nf)`` signed 64-bit
integers; fire ``k`` is bit ``k % 64`` of word ``k // 64``. An array of sets
has shape ``(n, words(nf))``. Up to 64 fires a set is one word, and every
operation below costs what the single-integer masks cost (the fast path);
past 64 fires it costs one more column per 64 fires. Signed words are used
so that mixing them with numpy's default integers never promotes to floats;
the sign bit is bit 63 like any other.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import numpy.typing as npt

Sets = npt.NDArray[np.int64]
Index = npt.NDArray[np.int64]

WORD_BITS = 64


def words(nf: int) -> int:
    """Words per set over ``nf`` fires (at least one)."""
    return max(1, -(-int(nf) // WORD_BITS))


def empty(n: int, nf: int) -> Sets:
    """``n`` empty sets over ``nf`` fires."""
    return np.zeros((int(n), words(nf)), dtype=np.int64)


def _bit(k: Index) -> tuple[Index, Index]:
    k = np.asarray(k, dtype=np.int64)
    return k >> 6, np.left_shift(np.int64(1), k & 63)


def add(sets: Sets, k: Index) -> Sets:
    """A copy of ``sets`` (one row per entry of ``k``) with fire ``k[r]`` added to row ``r``."""
    out = np.array(sets, dtype=np.int64, copy=True)
    w, b = _bit(k)
    out[np.arange(len(out)), w] |= b
    return out


def has(sets: Sets, cand: Index) -> npt.NDArray[np.bool_]:
    """``(len(sets), len(cand))``: whether each set holds each candidate fire."""
    cand = np.asarray(cand, dtype=np.int64)
    if sets.shape[1] == 1:  # one word: no gather of columns
        return ((sets[:, :1] >> (cand & 63)[None, :]) & 1) != 0
    return ((sets[:, cand >> 6] >> (cand & 63)[None, :]) & 1) != 0


def of(fires: Iterable[int], nf: int) -> Sets:
    """The set (one row, shape ``(words(nf),)``) of the given fires."""
    row = np.zeros(words(nf), dtype=np.int64)
    for k in fires:
        row[int(k) >> 6] |= np.left_shift(np.int64(1), np.int64(int(k) & 63))
    return row


def members(sets: Sets, nf: int) -> tuple[Index, Index]:
    """``(row, fire)`` index pairs of every fire held, grouped by fire."""
    rows, fires = [], []
    for k in range(nf):
        sel = np.flatnonzero((sets[:, k >> 6] >> (k & 63)) & 1)
        rows.append(sel)
        fires.append(np.full(len(sel), k, dtype=np.int64))
    if not rows:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(rows).astype(np.int64), np.concatenate(fires)


def keys(sets: Sets) -> list[Index]:
    """The words of the sets as sort keys, most significant last (for :func:`numpy.lexsort`)."""
    return [sets[:, j] for j in range(sets.shape[1])]


def changes(sorted_sets: Sets) -> npt.NDArray[np.bool_]:
    """For sets sorted so that equal ones are adjacent: whether each differs from the previous
    (the first is ``True``)."""
    out = np.ones(len(sorted_sets), dtype=bool)
    if len(sorted_sets) > 1:
        out[1:] = (sorted_sets[1:] != sorted_sets[:-1]).any(axis=1)
    return out


def equal(sets: Sets, row: Sets) -> npt.NDArray[np.bool_]:
    """Whether each set equals ``row``."""
    return np.asarray((sets == row[None, :]).all(axis=1))


def key(row: Sets) -> bytes:
    """A hashable key of one set (for dictionaries keyed by fire set)."""
    return np.ascontiguousarray(row, dtype=np.int64).tobytes()
