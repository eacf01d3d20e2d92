"""A multilayer perceptron in numpy, vectorised over the batch (chapter 4's back-propagation).

Layer k computes a_k = F(W_k a_{k-1} + b_k). Inputs are scaled from the plant's ranges to
[-1, 1] and outputs from the network's range back to the plant's (the joint box), so the
weights see numbers of order one whatever the units. ``backward`` takes an *arbitrary* error
at the output, dL/dy, not a target: that is what specialised learning needs, where the error
arrives from the far side of the plant (eq. 8.5 and the delta rule of eq. 4.14 with the plant
as one more, unmodifiable layer). It also returns dL/dx, the gradient with respect to the input.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


def _sigmoid(s: np.ndarray) -> np.ndarray:
    """The logistic function, scipy's (imported here, where it is used, not with nrc)."""
    from scipy.special import expit

    return expit(s)


#: Unit nonlinearities F and their derivatives written in terms of the unit's output a = F(s).
ACTIVATIONS = {
    "tanh": (np.tanh, lambda a: 1.0 - a * a),
    "sigmoid": (_sigmoid, lambda a: a * (1.0 - a)),
    "linear": (lambda s: s, lambda a: np.ones_like(a)),
}


@dataclass
class Trace:
    """What ``forward`` keeps for ``backward``: the scaled input and every layer's output."""

    activations: list[np.ndarray]


class MLP:
    """Fully connected network: sizes = [n_in, hidden..., n_out].

    ``in_range`` and ``out_range`` are (low, high) arrays: inputs in that box map to [-1, 1];
    the output units' range (-1..1 for tanh, 0..1 for sigmoid, unbounded for linear, centred
    on 0) maps onto the output box, so a tanh output layer keeps every answer inside it.
    Hidden weights start at N(0, 1/fan_in) (LeCun), the output layer's at ``init_gain`` times
    that: a small gain gives a nearly constant initial network.
    """

    def __init__(
        self,
        sizes: Sequence[int],
        rng: np.random.Generator,
        *,
        hidden: str = "tanh",
        output: str = "linear",
        init_gain: float = 1.0,
        in_range: tuple[np.ndarray, np.ndarray] | None = None,
        out_range: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        if len(sizes) < 2 or min(sizes) < 1:
            raise ValueError(f"sizes must list at least an input and an output width, got {list(sizes)}")
        self.sizes = list(sizes)
        self.hidden, self.output = hidden, output
        # All weights live in one flat vector (W_k and b_k are views of it), and so do their
        # gradients: an optimiser step is then a handful of whole-vector operations.
        self._shapes = [s for n_in, n_out in itertools.pairwise(sizes) for s in ((n_in, n_out), (n_out,))]
        self.flat = np.zeros(sum(int(np.prod(s)) for s in self._shapes))
        self.grad = np.zeros_like(self.flat)
        self._bind()
        for k, W in enumerate(self.W):
            gain = init_gain if k == len(self.W) - 1 else 1.0
            W[...] = rng.normal(0.0, gain / np.sqrt(W.shape[0]), size=W.shape)
        self.in_mid, self.in_half = _mid_half(in_range, sizes[0])
        self.out_mid, self.out_half = _mid_half(out_range, sizes[-1])
        if output == "sigmoid":  # sigmoid units span 0..1: shift so 0.5 is the box's middle
            self.out_mid = self.out_mid - self.out_half
            self.out_half = 2.0 * self.out_half

    def _bind(self) -> None:
        """Make W_k, b_k (and their gradients) views into the flat vectors."""
        views, gviews, start = [], [], 0
        for shape in self._shapes:
            size = int(np.prod(shape))
            views.append(self.flat[start : start + size].reshape(shape))
            gviews.append(self.grad[start : start + size].reshape(shape))
            start += size
        self.W, self.b = views[0::2], views[1::2]
        self._gW, self._gb = gviews[0::2], gviews[1::2]

    def copy(self) -> MLP:
        """An independent network with the same weights and scaling."""
        other = copy.copy(self)
        other.flat, other.grad = self.flat.copy(), np.zeros_like(self.grad)
        other._bind()
        return other

    @property
    def params(self) -> list[np.ndarray]:
        """The weights and biases as one flat vector (in a list, for the optimisers)."""
        return [self.flat]

    def forward(self, x: np.ndarray) -> tuple[np.ndarray, Trace]:
        """Network output y (N, n_out) in plant units for inputs x (N, n_in), with its trace."""
        a = (np.asarray(x, dtype=float) - self.in_mid) / self.in_half
        acts = [a]
        last = len(self.W) - 1
        for k, (W, b) in enumerate(zip(self.W, self.b, strict=True)):
            F = ACTIVATIONS[self.output if k == last else self.hidden][0]
            a = F(a @ W + b)
            acts.append(a)
        return self.out_mid + self.out_half * a, Trace(acts)

    def saturated_fraction(self, x: np.ndarray) -> float:
        """The fraction of hidden units that are saturated (F'(s) below 1% of its peak, |tanh| >
        0.995) on at least 95% of the inputs x: units that pass almost no gradient any more, so
        learning has stopped for them."""
        _, trace = self.forward(x)
        hidden = trace.activations[1:-1]
        if not hidden:
            return 0.0
        peak = 1.0 if self.hidden == "tanh" else 0.25
        dF = ACTIVATIONS[self.hidden][1]
        stuck = [np.mean(dF(a) < 0.01 * peak, axis=0) >= 0.95 for a in hidden] if self.hidden != "linear" else []
        return float(np.mean(np.concatenate(stuck))) if stuck else 0.0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.forward(x)[0]

    def backward(self, trace: Trace, dL_dy: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
        """Back-propagate an output-side error dL/dy (N, n_out), summed over the batch.

        Returns the gradient of L with respect to ``params`` (one flat vector, overwritten by
        the next call) and dL/dx (N, n_in). The deltas are eq. 4.14's:
        delta_k = F'(s_k) * (W_{k+1} delta_{k+1}).
        """
        acts = trace.activations
        last = len(self.W) - 1
        delta = np.asarray(dL_dy, dtype=float) * self.out_half * ACTIVATIONS[self.output][1](acts[-1])
        for k in range(last, -1, -1):
            np.sum(delta, axis=0, out=self._gb[k])
            np.matmul(acts[k].T, delta, out=self._gW[k])
            delta = delta @ self.W[k].T
            if k > 0:
                delta = delta * ACTIVATIONS[self.hidden][1](acts[k])
        return [self.grad], delta / self.in_half

    def weight_norm(self) -> float:
        """Largest absolute weight or bias: a cheap divergence watch."""
        return float(np.max(np.abs(self.flat)))


def _mid_half(box: tuple[np.ndarray, np.ndarray] | None, n: int) -> tuple[np.ndarray, np.ndarray]:
    if box is None:
        return np.zeros(n), np.ones(n)
    lo, hi = (np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in box)
    if np.any(hi <= lo):
        raise ValueError("every range must have high > low")
    return (lo + hi) / 2.0, (hi - lo) / 2.0
