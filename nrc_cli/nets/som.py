"""A Kohonen lattice whose neurons also hold a joint vector and a Jacobian (Ritter, Martinetz &
Schulten 1989; section 8.1.1, Approach 2).

Neuron j sits at integer coordinates r_j of a 3-D lattice and holds an input weight w_j (the 4-D
retinal position it stands for), a posture theta_j and a Jacobian A_j (3 x 4, joint angles per
retinal coordinate). Learning pulls every neuron towards the winner's new estimates, weighted by
a Gaussian of lattice distance (eq. 6.6's neighbourhood):

    g_jk = exp(-|r_j - r_k|^2 / (2 sigma^2)).

Everything is an array over neurons; a learning step is a handful of whole-lattice operations.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def exponential(start: float, end: float, frac: float) -> float:
    """start * (end/start)^frac: the usual annealing schedule, from ``start`` at frac = 0 to
    ``end`` at frac = 1."""
    return start * (end / start) ** min(1.0, max(0.0, frac))


class JacobianLattice:
    """Neurons on a lattice of ``shape`` with w (n, d_in), theta (n, d_out), A (n, d_out, d_in)."""

    def __init__(self, shape: Sequence[int], w: np.ndarray, theta: np.ndarray, A: np.ndarray) -> None:
        self.shape = tuple(int(s) for s in shape)
        self.grid = np.indices(self.shape).reshape(len(self.shape), -1).T.astype(float)  # r_j
        n = self.grid.shape[0]
        #: |r_j - r_k|^2 for every pair, once: the neighbourhoods' distances do not change
        self.d2 = np.sum((self.grid[:, None, :] - self.grid[None, :, :]) ** 2, axis=2)
        if w.shape[0] != n or theta.shape[0] != n or A.shape[0] != n:
            raise ValueError(f"a {self.shape} lattice has {n} neurons")
        self.w, self.theta, self.A = w, theta, A
        self.wins = np.zeros(n, dtype=int)  # how often each neuron has won a training trial

    @property
    def size(self) -> int:
        return self.grid.shape[0]

    def winner(self, x: np.ndarray) -> int:
        """k: the neuron whose w is nearest to x (the highest activation)."""
        d = self.w - x
        d *= d
        # |w_j - x|^2 summed coordinate by coordinate, in the order np.sum(..., axis=1) adds them
        # (the same bits), without its reduction's overhead on rows of a few numbers
        dist = d[:, 0].copy()
        for i in range(1, d.shape[1]):
            dist += d[:, i]
        return int(np.argmin(dist))

    def winners(self, X: np.ndarray) -> np.ndarray:
        """Winners of a batch of inputs (N, d_in)."""
        d = np.sum(X * X, axis=1)[:, None] - 2.0 * X @ self.w.T + np.sum(self.w * self.w, axis=1)[None, :]
        return np.argmin(d, axis=1)

    def neighbourhood(self, k: int, sigma: float) -> np.ndarray:
        """g_jk for all j; sigma = 0 gives delta_jk (no neighbourhood)."""
        if sigma <= 0:
            g = np.zeros(self.size)
            g[k] = 1.0
            return g
        return np.exp(-self.d2[k] / (2.0 * sigma * sigma))

    def learn_input(self, x: np.ndarray, g: np.ndarray, rate: float) -> None:
        """w_j += gamma g_jk (x - w_j)."""
        learn_input(self.w, x, rate * g)

    def learn_output(self, theta_star: np.ndarray, A_star: np.ndarray, g: np.ndarray, rate: float) -> None:
        """(theta, A)_j += gamma' g'_jk ((theta, A)* - (theta, A)_j)."""
        learn_output(self.theta, self.A, theta_star, A_star, rate * g)

    def edges(self) -> np.ndarray:
        """Pairs of lattice neighbours (index pairs), for drawing the lattice."""
        idx = np.arange(self.size).reshape(self.shape)
        pairs = []
        for axis in range(len(self.shape)):
            a = np.take(idx, range(self.shape[axis] - 1), axis=axis).ravel()
            b = np.take(idx, range(1, self.shape[axis]), axis=axis).ravel()
            pairs.append(np.stack([a, b], axis=1))
        return np.concatenate(pairs)


# The learning steps in place, on one lattice or on a batch of lattices (a leading axis over
# maps, as in lock-step training): h = gamma g the per-neuron step, (..., n).
def learn_input(w: np.ndarray, x: np.ndarray, h: np.ndarray) -> None:
    """w_j += h_j (x - w_j): w (..., n, d_in), x (..., d_in)."""
    w += h[..., None] * (x[..., None, :] - w)


def learn_output(theta: np.ndarray, A: np.ndarray, theta_star: np.ndarray, A_star: np.ndarray, h: np.ndarray) -> None:
    """(theta, A)_j += h_j ((theta, A)* - (theta, A)_j): theta (..., n, d_out), A (..., n,
    d_out, d_in), theta* (..., d_out), A* (..., d_out, d_in)."""
    if theta_star.ndim < theta.ndim:  # one estimate for every neuron
        theta_star = theta_star[..., None, :]
    theta += h[..., None] * (theta_star - theta)
    A += h[..., None, None] * (A_star[..., None, :, :] - A)
