"""Parameter checks shared by every constructor: one message format everywhere."""

from __future__ import annotations

import numpy as np

from .errors import InputError


def _first_bad(values: np.ndarray, ok: np.ndarray):
    bad = np.flatnonzero(~ok)
    return bad[0], values.ravel()[bad[0]]


def check_range(
    name: str,
    value,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
    allow_inf: bool = False,
) -> np.ndarray:
    """Raise :class:`InputError` unless every entry of ``value`` lies in the range.

    The message names the parameter, the offending value (and its index for
    arrays) and the allowed range.
    """
    arr = np.asarray(value, dtype=float)
    ok = ~np.isnan(arr) if allow_inf else np.isfinite(arr)
    if low is not None:
        ok &= (arr >= low) if low_inclusive else (arr > low)
    if high is not None:
        ok &= (arr <= high) if high_inclusive else (arr < high)
    if not ok.all():
        idx, val = _first_bad(arr, ok.ravel())
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "[" if (low is not None and low_inclusive) else "("
        hb = "]" if (high is not None and high_inclusive) else ")"
        where = f" (entry {idx})" if arr.ndim > 0 and arr.size > 1 else ""
        raise InputError(
            f"{name} = {float(val):g}{where} is outside the allowed range {lb}{lo}, {hi}{hb}"
        )
    return arr


def check_positive(name: str, value) -> np.ndarray:
    """Every entry finite and strictly positive."""
    return check_range(name, value, 0.0, None, low_inclusive=False)


def check_shape(name: str, value, shape: tuple) -> np.ndarray:
    """Array of float with the given shape (``-1`` matches any length)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim != len(shape) or any(s not in (-1, t) for s, t in zip(shape, arr.shape)):
        want = "x".join("N" if s == -1 else str(s) for s in shape)
        raise InputError(f"{name} must have shape {want}; got {arr.shape}")
    return arr


def check_indices(name: str, idx, n: int) -> np.ndarray:
    """Integer particle indices in [0, n)."""
    arr = np.atleast_1d(np.asarray(idx))
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        if not np.all(np.mod(arr, 1) == 0):
            raise InputError(f"{name} must be integer particle indices; got {arr[:5]}")
        arr = arr.astype(np.int64)
    arr = arr.astype(np.int64)
    if arr.size and (arr.min() < 0 or arr.max() >= n):
        bad = arr[(arr < 0) | (arr >= n)][0]
        raise InputError(f"{name} = {bad} is outside the allowed range [0, {n - 1}] of particles")
    return arr
