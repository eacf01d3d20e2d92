"""A multilayer perceptron in numpy, vectorised over the batch (chapter 4's back-propagation).

Layer k computes a_k = F(W_k a_{k-1} + b_k). Inputs are scaled from the plant's ranges to
[-1, 1] and outputs from the network's range back to the plant's (the joint box), so the
weights see numbers of order one whatever the units. ``backward`` takes an *arbitrary* error
at the output, dL/dy, not a target: that is what specialised learning needs, where the error
arrives from the far side of the plant (eq. 8.5 and the delta rule of eq. 4.14 with the plant
as one more, unmodifiable layer). It also returns dL/dx, the gradient with respect to the input.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.special import expit

#: Unit nonlinearities F and their derivatives written in terms of the unit's output a = F(s).
ACTIVATIONS = {
    "tanh": (np.tanh, lambda a: 1.0 - a * a),
    "sigmoid": (expit, lambda a: a * (1.0 - a)),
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
        self.W: list[np.ndarray] = []
        self.b: list[np.ndarray] = []
        for k, (n_in, n_out) in enumerate(itertools.pairwise(sizes)):
            gain = init_gain if k == len(sizes) - 2 else 1.0
            self.W.append(rng.normal(0.0, gain / np.sqrt(n_in), size=(n_in, n_out)))
            self.b.append(np.zeros(n_out))
        self.in_mid, self.in_half = _mid_half(in_range, sizes[0])
        self.out_mid, self.out_half = _mid_half(out_range, sizes[-1])
        if output == "sigmoid":  # sigmoid units span 0..1: shift so 0.5 is the box's middle
            self.out_mid = self.out_mid - self.out_half
            self.out_half = 2.0 * self.out_half

    @property
    def params(self) -> list[np.ndarray]:
        """All weights and biases, in the order ``backward`` returns their gradients."""
        return [p for pair in zip(self.W, self.b, strict=True) for p in pair]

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

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.forward(x)[0]

    def backward(self, trace: Trace, dL_dy: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
        """Back-propagate an output-side error dL/dy (N, n_out), summed over the batch.

        Returns the gradients of L with respect to ``params`` and dL/dx (N, n_in). The deltas
        are eq. 4.14's: delta_k = F'(s_k) * (W_{k+1} delta_{k+1}).
        """
        acts = trace.activations
        last = len(self.W) - 1
        delta = np.asarray(dL_dy, dtype=float) * self.out_half * ACTIVATIONS[self.output][1](acts[-1])
        grads: list[np.ndarray] = []
        for k in range(last, -1, -1):
            grads.append(delta.sum(axis=0))  # db_k
            grads.append(acts[k].T @ delta)  # dW_k
            delta = delta @ self.W[k].T
            if k > 0:
                delta = delta * ACTIVATIONS[self.hidden][1](acts[k])
        grads.reverse()  # -> W_0, b_0, W_1, b_1, ...
        return grads, delta / self.in_half

    def weight_norm(self) -> float:
        """Largest absolute weight: a cheap divergence watch."""
        return max(float(np.max(np.abs(W))) for W in self.W)


def _mid_half(box: tuple[np.ndarray, np.ndarray] | None, n: int) -> tuple[np.ndarray, np.ndarray]:
    if box is None:
        return np.zeros(n), np.ones(n)
    lo, hi = (np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in box)
    if np.any(hi <= lo):
        raise ValueError("every range must have high > low")
    return (lo + hi) / 2.0, (hi - lo) / 2.0
