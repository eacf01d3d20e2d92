"""ALVINN's laser range finder retina (groundwork, section 8.3.2; Pomerleau 1989): ``rows`` x
``cols`` ranges from pymunk segment queries.

Each column is an azimuth across the field of view, each row an elevation below the horizon
(the top row level). A beam goes out along its azimuth; it returns the nearer of the ground
point its elevation meets (height / tan(depression)) and the first tree (a pymunk static circle
of the car's space) the ray cast finds whose height covers the beam there. Activations grow
with closeness, 1 - range / max_range (0: nothing within range)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk


@dataclass
class Laser:
    rows: int = 8
    cols: int = 32
    fov: float = math.radians(60.0)
    height: float = 1.5
    max_range: float = 30.0
    depression: tuple[float, float] = (0.0, math.radians(12.0))  # the top and bottom rows' angles below level

    def __post_init__(self) -> None:
        self.azimuth = np.linspace(self.fov / 2, -self.fov / 2, self.cols)  # left to right
        self.down = np.linspace(*self.depression, self.rows)
        with np.errstate(divide="ignore"):
            self.ground = np.where(self.down > 1e-9, self.height / np.tan(np.maximum(self.down, 1e-9)), np.inf)

    def scan(
        self,
        space: pymunk.Space,
        pose: tuple[float, float, float],
        tree_height: dict | None = None,
        ignore: pymunk.ShapeFilter | None = None,
    ) -> np.ndarray:
        """The activation retina (rows, cols) from the car's pose: ``tree_height`` maps a tree's
        shape to its height (default: taller than any beam); ``ignore`` the car's own filter."""
        x, y, heading = pose
        flt = ignore or pymunk.ShapeFilter()
        heights = tree_height or {}
        t_dist = np.full(self.cols, np.inf)
        t_height = np.zeros(self.cols)
        for c, az in enumerate(self.azimuth.tolist()):  # Python floats: no numpy scalar arithmetic per beam
            a = heading + az
            end = (x + self.max_range * math.cos(a), y + self.max_range * math.sin(a))
            hit = space.segment_query_first((x, y), end, 0.0, flt)
            if hit is not None:
                t_dist[c] = hit.alpha * self.max_range
                t_height[c] = heights.get(hit.shape, math.inf)
        ground = np.minimum(self.ground, self.max_range)[:, None]  # (rows, 1)
        # a beam is at height h - d tan(depression) at distance d: it meets a tree whose top is above that
        with np.errstate(invalid="ignore"):
            meets = (t_dist[None, :] < ground) & (
                self.height - t_dist[None, :] * np.tan(self.down)[:, None] <= t_height
            )
        rng = np.where(meets, t_dist[None, :], ground)
        return np.maximum(0.0, 1.0 - rng / self.max_range)
