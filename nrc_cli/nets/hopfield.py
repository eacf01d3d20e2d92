"""Hopfield networks of +-1 units for map recall (Hopfield 1982; Jorgensen 1987; section 8.3.1).

One unit per cell, +1 occupied and -1 free. The weights W (N x N, float32, zero diagonal) store
K patterns xi^mu (the rows of Xi, K x N) by one of three rules:

- ``hebb``: the outer-product rule, W = Xi^T Xi / N;
- ``covariance``: the same on the mean-subtracted patterns, W = kappa Delta^T Delta / N with
  Delta = Xi - m, kappa = N / mean |Delta^mu|^2, and the bias b = m - W m that makes the mean
  map a fixed point of the field (Amit, Gutfreund & Sompolinsky 1987);
- ``pseudo-inverse``: the projection onto the patterns' span, W = Xi^T (Xi Xi^T)^-1 Xi (Personnaz,
  Guyon & Dreyfus 1985), under which every stored pattern is a fixed point, correlated or not.

Recall clamps the observed units and lets the others follow sgn(W s + b): synchronously (all at
once) until a fixed point, a 2-cycle or an iteration cap, or asynchronously (one at a time in
random order, the field updated incrementally) until a sweep flips nothing. A tie (field 0)
keeps the unit's value, or -1 (free) if it is still 0. The energy E = -s^T W s / 2 - b^T s is
recorded after every sweep.

:class:`DenseHopfield` is the "modern" network of Ramsauer et al. (2020): p = softmax(beta Xi s),
s <- Xi^T p on the unknown units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Rule = Literal["hebb", "covariance", "pseudo-inverse"]


@dataclass
class Recall:
    """What a recall ended with: the state (N,), the sweeps it took, how it stopped ('fixed',
    'cycle' for a 2-cycle, 'cap'), and the energy after each sweep."""

    state: np.ndarray
    iterations: int
    stop: str
    energy: list[float] = field(default_factory=list)


class Hopfield:
    """A Hopfield network storing the rows of ``patterns`` (K, N) in {+1, -1} by ``rule``."""

    def __init__(self, patterns: np.ndarray, rule: Rule = "pseudo-inverse") -> None:
        xi = np.asarray(patterns, dtype=np.float64)
        _k, n = xi.shape
        self.rule = rule
        self.n = n
        self.mean = xi.mean(axis=0)
        self.b = np.zeros(n)
        if rule == "hebb":
            w = xi.T @ xi / n
        elif rule == "covariance":
            delta = xi - self.mean
            kappa = n / max(np.mean(np.sum(delta * delta, axis=1)), 1e-12)
            w = kappa * delta.T @ delta / n
        elif rule == "pseudo-inverse":
            w = xi.T @ np.linalg.pinv(xi @ xi.T) @ xi
        else:
            raise ValueError(f"unknown rule {rule!r}")
        np.fill_diagonal(w, 0.0)
        if rule == "covariance":
            self.b = self.mean - w @ self.mean
        self.W = w.astype(np.float32)
        self.b = self.b.astype(np.float32)

    @property
    def weight_bytes(self) -> int:
        """The weights' memory as stored (float32); at one byte a weight it is N^2 (the book's
        'more than 1 Mbyte' for 1024 units)."""
        return int(self.W.nbytes)

    def energy(self, s: np.ndarray) -> float:
        s = s.astype(np.float32)
        return float(-0.5 * s @ (self.W @ s) - self.b @ s)

    def start(self, x: np.ndarray, observed: np.ndarray, init: str = "zero", rng: np.random.Generator | None = None):
        """The initial state: the observation where it saw something; elsewhere 0 (``zero``), the
        stored patterns' mean (``mean``), or random +-1 (``random``)."""
        s = np.asarray(x, dtype=np.float32).copy()
        unknown = ~observed
        if init == "mean":
            s[unknown] = self.mean[unknown]
        elif init == "random":
            s[unknown] = (rng or np.random.default_rng(0)).choice([-1.0, 1.0], size=int(unknown.sum()))
        else:
            s[unknown] = 0.0
        return s

    def recall_sync(self, s: np.ndarray, clamped: np.ndarray, cap: int = 100) -> Recall:
        """Synchronous updates of the unclamped units until a fixed point, a 2-cycle or ``cap``.
        One product with W an iteration: the new state's W s gives both its energy now and its
        field at the next iteration."""
        free = ~clamped
        prev = None
        energy = []
        ws = self.W @ s
        for it in range(1, cap + 1):
            new = s.copy()
            new[free] = np.sign((ws + self.b)[free])  # a unit whose field is 0 keeps its state (0: -1)
            tied = free & (new == 0)
            if tied.any():
                new[tied] = np.where(s[tied] == 0, -1.0, s[tied])
            if np.array_equal(new, s):
                energy.append(float(-0.5 * new @ ws - self.b @ new))
                return Recall(new, it, "fixed", energy)
            w_new = self.W @ new
            energy.append(float(-0.5 * new @ w_new - self.b @ new))
            if prev is not None and np.array_equal(new, prev):
                return Recall(new, it, "cycle", energy)
            prev, s, ws = s, new, w_new
        return Recall(s, cap, "cap", energy)

    def recall_async(self, s: np.ndarray, clamped: np.ndarray, rng: np.random.Generator, cap: int = 50) -> Recall:
        """Asynchronous updates in random order, the field kept up to date column by column,
        until a sweep flips no unit or ``cap`` sweeps."""
        s = s.astype(np.float32).copy()
        h = self.W @ s + self.b
        free = np.flatnonzero(~clamped)
        energy = []
        W = self.W
        for sweep in range(1, cap + 1):
            flips = 0
            for i in rng.permutation(free).tolist():  # Python ints: the cheapest indices
                hi, si = h[i], float(s[i])
                new = 1.0 if hi > 0 else -1.0 if hi < 0 else (si if si != 0 else -1.0)
                if new != si:
                    h += W[i] * (new - si)  # W is symmetric: its row i is the column, contiguous
                    flips += si != 0
                    s[i] = new
            energy.append(self.energy(s))
            if not flips and sweep > 1:
                return Recall(s, sweep, "fixed", energy)
        return Recall(s, cap, "cap", energy)

    def is_fixed_point(self, pattern: np.ndarray) -> bool:
        """Whether a pattern is a fixed point of the unclamped network (every unit agrees with
        the sign of its field)."""
        p = np.asarray(pattern, dtype=np.float32)
        return bool(np.all(np.sign(self.W @ p + self.b) * p > 0))

    def unstable_fraction(self, pattern: np.ndarray) -> float:
        p = np.asarray(pattern, dtype=np.float32)
        return float(np.mean(np.sign(self.W @ p + self.b) * p <= 0))


class DenseHopfield:
    """The dense ("modern") Hopfield network: the stored patterns themselves, and a softmax of
    beta times their overlaps with the state picking the mixture to move to."""

    def __init__(self, patterns: np.ndarray, beta: float = 0.1) -> None:
        self.xi = np.asarray(patterns, dtype=np.float32)
        self.beta = beta

    @property
    def weight_bytes(self) -> int:
        return int(self.xi.nbytes)

    def recall(self, s: np.ndarray, clamped: np.ndarray, iterations: int = 3) -> Recall:
        """s_unknown <- Xi^T softmax(beta Xi s), ``iterations`` times, then signs."""
        s = s.astype(np.float32).copy()
        free = ~clamped
        for _ in range(iterations):
            a = self.beta * (self.xi @ s)
            p = np.exp(a - a.max())
            p /= p.sum()
            s[free] = (self.xi.T @ p)[free]
        s[free] = np.where(s[free] >= 0, 1.0, -1.0)
        return Recall(s, iterations, "fixed")
