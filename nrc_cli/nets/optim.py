"""Gradient-descent optimisers that update a list of numpy arrays in place."""

from __future__ import annotations

import numpy as np


class SGD:
    """Plain gradient descent with (heavy-ball) momentum: v <- mu v - lr g;  w <- w + v."""

    def __init__(self, params: list[np.ndarray], momentum: float = 0.0) -> None:
        self.params, self.momentum = params, momentum
        self.velocity = [np.zeros_like(p) for p in params]

    def step(self, grads: list[np.ndarray], lr: float) -> None:
        for p, v, g in zip(self.params, self.velocity, grads, strict=True):
            v *= self.momentum
            v -= lr * g
            p += v


class Adam:
    """Adam (Kingma & Ba 2015): per-weight steps from bias-corrected first and second moments."""

    def __init__(
        self,
        params: list[np.ndarray],
        beta1: float = 0.9,
        beta2: float = 0.999,
        eps: float = 1e-8,
        lr_scale: list[np.ndarray] | None = None,
    ) -> None:
        """``lr_scale``: a per-weight factor on the step (an array like each parameter), or None."""
        self.params, self.beta1, self.beta2, self.eps = params, beta1, beta2, eps
        self.lr_scale = lr_scale
        self.m = [np.zeros_like(p) for p in params]
        self.v = [np.zeros_like(p) for p in params]
        self.t = 0

    def step(self, grads: list[np.ndarray], lr: float) -> None:
        self.t += 1
        b1, b2 = self.beta1, self.beta2
        scale = lr * np.sqrt(1.0 - b2**self.t) / (1.0 - b1**self.t)
        for k, (p, m, v, g) in enumerate(zip(self.params, self.m, self.v, grads, strict=True)):
            m *= b1
            m += (1.0 - b1) * g
            v *= b2
            v += (1.0 - b2) * g * g
            if self.lr_scale is None:
                p -= scale * m / (np.sqrt(v) + self.eps)
            else:
                p -= scale * self.lr_scale[k] * m / (np.sqrt(v) + self.eps)


def make_optimizer(name: str, params: list[np.ndarray], momentum: float = 0.9) -> SGD | Adam:
    if name == "adam":
        return Adam(params)
    if name == "sgd":
        return SGD(params, momentum)
    raise ValueError(f"unknown optimiser {name!r}")
