"""ALVINN's output code (Pomerleau 1989; section 8.3.2, figure 8.9): a steering curvature as a
Gaussian hill of activation over a row of output units, and back.

The ``units`` output units stand for curvatures evenly spaced over [-kappa_max, +kappa_max]
(the sharpest left turn at unit 0). A curvature is encoded as a hill centred on its (fractional)
unit position with a standard deviation that puts its 9 most active units above e^-2 (Pomerleau's
9-unit profile); activations run from -1 to 1 like the network's tanh outputs. An output row is
decoded by its peak, refined by a parabola through the logarithms of the peak and its two
neighbours (a Gaussian's logarithm is a parabola, so a clean hill is read back exactly; at the
ends of the row the peak unit itself is the answer).
"""

from __future__ import annotations

import numpy as np


class Hill:
    def __init__(self, units: int = 45, kappa_max: float = 0.04, width: int = 9) -> None:
        self.units, self.kappa_max = units, kappa_max
        self.sigma = (width - 1) / 4.0  # the hill's 9 units lie within +-2 sigma
        self.step = 2 * kappa_max / (units - 1)

    def position(self, kappa: np.ndarray) -> np.ndarray:
        """The fractional unit a curvature stands at (clipped to the row)."""
        return np.clip((np.asarray(kappa, float) + self.kappa_max) / self.step, 0.0, self.units - 1.0)

    def encode(self, kappa: np.ndarray) -> np.ndarray:
        """(N, units) targets in [-1, 1]: a Gaussian hill on each curvature's position."""
        pos = self.position(np.atleast_1d(kappa))[:, None]
        j = np.arange(self.units)[None, :]
        return 2.0 * np.exp(-0.5 * ((j - pos) / self.sigma) ** 2) - 1.0

    def decode(self, outputs: np.ndarray) -> np.ndarray:
        """(N,) curvatures: each row's peak, refined by the parabola through the logs of it and its
        neighbours."""
        y = np.atleast_2d(np.asarray(outputs, float))
        k = np.argmax(y, axis=1)
        g = np.log(np.clip((y + 1.0) / 2.0, 1e-9, None))  # the hill without its offset, in logs
        inner = (k > 0) & (k < self.units - 1)
        shift = np.zeros(len(y))
        r = np.arange(len(y))[inner]
        a, b, c = g[r, k[inner] - 1], g[r, k[inner]], g[r, k[inner] + 1]
        den = a - 2 * b + c
        shift[inner] = np.where(np.abs(den) > 1e-12, 0.5 * (a - c) / np.where(np.abs(den) > 1e-12, den, 1.0), 0.0)
        return (k + np.clip(shift, -0.5, 0.5)) * self.step - self.kappa_max

    def units_off(self, outputs: np.ndarray, kappa: np.ndarray) -> np.ndarray:
        """How many output units each decoded curvature is from the correct one (the open-loop
        accuracy's measure: within 1, within 2)."""
        return np.abs(self.position(self.decode(outputs)) - self.position(kappa))
