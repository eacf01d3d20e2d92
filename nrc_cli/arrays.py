"""Array helpers shared by plants and sensors: a leading batch axis in, the caller's shape out."""

from __future__ import annotations

import numpy as np

TWO_PI = 2.0 * np.pi


def as_batch(a: np.ndarray, width: int, what: str) -> tuple[np.ndarray, bool]:
    """Return ``a`` as a float array of shape (N, width) and whether it was a single row.

    Plants accept one sample ``(width,)`` or a batch ``(N, width)`` and answer in the same
    shape; this is the one place that rule lives.
    """
    arr = np.asarray(a, dtype=float)
    single = arr.ndim == 1
    if single:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{what} must have shape ({width},) or (N, {width}), got {np.shape(a)}")
    return arr, single


def unbatch(a: np.ndarray, single: bool) -> np.ndarray:
    """Drop the batch axis again for a caller that passed a single sample."""
    return a[0] if single else a


def wrap_into(angles: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """Wrap angles into the window [lower, lower + 2*pi), joint by joint.

    Closed-form IK yields angles modulo 2*pi; wrapping them into the joint's own window
    (rather than a fixed (-pi, pi]) means a limit such as [0, 2*pi] is honoured too.
    (``floor`` rather than ``np.mod``: the same result, several times faster.)
    """
    shifted = angles - lower
    return angles - TWO_PI * np.floor(shifted * (1.0 / TWO_PI))


def project_into_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Postures moved into the joint limits: a joint with a full turn of range is wrapped into
    it (crossing +-pi is no obstacle), any other is clipped."""
    full_turn = upper - lower >= 2.0 * np.pi - 1e-9
    return np.where(full_turn, wrap_into(q, lower), np.clip(q, lower, upper))


def cos_sin(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos t and sin t from the half-angle tangent u = tan(t/2):
    cos t = (1 - u^2) / (1 + u^2),  sin t = 2u / (1 + u^2).

    numpy evaluates float64 cos and sin one element at a time, but tan with SIMD; on the
    machines nrc is measured on this is about 3x faster for the pair, and as accurate to a
    few ulp (at t = +-pi, u is about 1.6e16 and the formulas give -1 and 1.2e-16, as cos and
    sin do). The kinematics are the hot path of every method, hence the trouble. A plain float
    ``t`` gives plain floats (the one-posture paths), with numpy's tan all the same: libm's
    ``math.tan`` differs from numpy's SIMD tan in the last bit of about 1 value in 200 on
    AVX-512 machines, and the one-posture and batch paths must agree to the bit.
    """
    u = float(np.tan(0.5 * t)) if isinstance(t, float) else np.tan(0.5 * t)
    u2 = u * u
    r = 1.0 / (1.0 + u2)
    return (1.0 - u2) * r, 2.0 * u * r


def assemble_solutions(
    columns: list[np.ndarray], lower: np.ndarray, upper: np.ndarray, tol: float = 1e-12
) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form IK solutions given joint by joint, wrapped into each joint's window and
    checked against its limits: columns[j] (N, k) -> (solutions (N, k, dof), within (N, k)).

    Working a joint at a time, with the joint's limits as scalars, keeps numpy's inner loops
    long: broadcasting a (dof,) vector over the last axis of (N, k, dof) is several times
    slower. A joint whose range is a full turn needs no check once wrapped.
    """
    within = np.ones(columns[0].shape, dtype=bool)
    wrapped = []
    for t, lo, hi in zip(columns, lower, upper, strict=True):
        t = wrap_into(t, lo)
        if hi - lo < TWO_PI - tol:
            within &= (t >= lo - tol) & (t <= hi + tol)
        wrapped.append(t)
    return np.stack(wrapped, axis=-1), within
