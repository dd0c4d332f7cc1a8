"""The table of kernels: every kernel's plain Python function, registered by :func:`kernel`.

A kernel is a function of floats, ints and numpy arrays that numba can
compile as is. Each module of :mod:`creds.kernels` registers its kernels here
at import (in definition order); :mod:`creds.kernels.lazy` binds either these
plain functions or their compiled forms to the kernels' names.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

#: "No winner" in the consensus' winners rows (:data:`creds.consensus.NONE`).
NONE = -1

_F = TypeVar("_F", bound=Callable[..., Any])
#: Every kernel's plain Python function, by the name the kernels call it (definition order).
PLAIN: dict[str, Callable[..., Any]] = {}


def kernel(fn: _F, name: str | None = None) -> _F:
    """Register ``fn`` as a kernel under ``name`` (default its own); returns ``fn`` unchanged.

    Raises
    ------
    ValueError
        If another function is registered under that name.
    """
    key = name or fn.__name__
    if PLAIN.get(key, fn) is not fn:
        raise ValueError(f"two kernels named {key!r}")
    PLAIN[key] = fn
    return fn
