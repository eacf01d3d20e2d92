"""A sonar ring's 180-degree scan over an occupancy grid (Jorgensen 1987; section 8.3.1).

Coordinates are in cells: cell (r, c) covers rows [r, r + 1) and columns [c, c + 1); a pose is
a point (y, x) and a heading theta, the beam direction being (sin theta, cos theta) in (row,
column). A beam is traced exactly through the cells it crosses (Amanatides & Woo 1987): its
echo, at the first occupied cell, is marked occupied and every cell before it free; a beam that
meets nothing within range marks the cells it crossed free; a dropped beam marks nothing. The
range of an echo has Gaussian noise (in cells), so a noisy echo may fall short of a wall or
beyond it, as a real one does.

An observation is a vector over the cells, row-major, in {+1 occupied, -1 free, 0 unknown};
several scans are fused per cell by :func:`fuse`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.registry import Config

#: The most rays a sonar scan may trace (beams x sub_rays): a scan of 4,096 rays takes about 0.2 s.
MAX_RAYS = 4096


def traverse(grid_shape: tuple[int, int], y: float, x: float, theta: float, reach: float) -> tuple[list, list]:
    """The cells a ray from (y, x) along theta crosses within ``reach`` cells, in order, as flat
    row-major indices (r * W + c), and the distance at which it leaves each (Amanatides & Woo's
    grid traversal: the ray leaves a cell where it meets the nearer of the next row and the
    next column boundary, at t_r or t_c, each a whole cell's d_r or d_c beyond the last)."""
    h, w = grid_shape
    dy, dx = math.sin(theta), math.cos(theta)
    r, c = math.floor(y), math.floor(x)
    step_r, step_c = (1 if dy > 0 else -1), (1 if dx > 0 else -1)
    inf = math.inf
    t_r = ((r + (step_r > 0)) - y) / dy if abs(dy) > 1e-12 else inf
    t_c = ((c + (step_c > 0)) - x) / dx if abs(dx) > 1e-12 else inf
    d_r = abs(1.0 / dy) if abs(dy) > 1e-12 else inf
    d_c = abs(1.0 / dx) if abs(dx) > 1e-12 else inf
    cells, exits = [], []
    while 0 <= r < h and 0 <= c < w:
        cells.append(r * w + c)
        if t_r < t_c:  # out through a row boundary
            if t_r >= reach:
                exits.append(reach)
                break
            exits.append(t_r)
            r, t_r = r + step_r, t_r + d_r
        else:  # through a column boundary (or the corner where both meet)
            if t_c >= reach:
                exits.append(reach)
                break
            exits.append(t_c)
            c, t_c = c + step_c, t_c + d_c
    return cells, exits


@dataclass
class Sonar:
    """``beams`` beams over 180 degrees, each ``sub_rays`` rays over a cone of ``cone_deg``
    (the nearest echo of the cone is placed on the beam's axis), out to ``range_cells``; echo
    range noise ``noise_cells`` (standard deviation) and a ``dropout`` probability per beam."""

    beams: int = 45
    range_cells: float = 40.0
    noise_cells: float = 0.3
    dropout: float = 0.05
    cone_deg: float = 0.0
    sub_rays: int = 1

    def headings(self, theta: float) -> np.ndarray:
        """The beams' directions: evenly over theta +- 90 degrees, both ends included."""
        if self.beams == 1:
            return np.array([theta])
        return theta + np.linspace(-math.pi / 2, math.pi / 2, self.beams)

    def scan(self, occupied: np.ndarray, y: float, x: float, theta: float, rng: np.random.Generator) -> np.ndarray:
        """One scan of the grid ``occupied`` (H, W) bool from pose (y, x, theta): hit and free
        counts per cell, (2, H * W) int."""
        h, w = occupied.shape
        occ = occupied.ravel().tolist()  # plain Python: a beam reads a cell at a time
        hits, frees = [], []
        for phi in self.headings(theta).tolist():
            # every beam draws its dropout and its noise, so one beam's luck never shifts another's
            dropped = rng.random() < self.dropout
            noise = rng.normal() * self.noise_cells
            if dropped:
                continue
            cells, exits = traverse((h, w), y, x, phi, self.range_cells)
            hit = self._nearest_echo(occ, (h, w), y, x, phi, (cells, exits))
            if hit is None:  # nothing within range: what the beam crossed is free
                frees += cells
                continue
            measured = min(max(hit + noise, 0.0), self.range_cells)
            for cell, t_exit in zip(cells, exits, strict=True):
                if t_exit <= measured:
                    frees.append(cell)
                else:  # the cell the echo range falls in
                    hits.append(cell)
                    break
        counts = np.zeros((2, h * w), dtype=np.int32)
        counts[0] = np.bincount(np.array(hits, dtype=np.intp), minlength=h * w)
        counts[1] = np.bincount(np.array(frees, dtype=np.intp), minlength=h * w)
        return counts

    def _nearest_echo(
        self, occ: list, shape: tuple[int, int], y: float, x: float, phi: float, axis: tuple
    ) -> float | None:
        """The distance at which the nearest ray of the beam's cone enters an occupied cell
        (``occ`` row-major; ``axis`` the beam's own traversal, the one ray of a thin beam)."""
        if self.sub_rays == 1:
            traversals = [axis]
        else:
            spread = math.radians(self.cone_deg) / 2
            rays = phi + np.linspace(-spread, spread, self.sub_rays)
            traversals = [traverse(shape, y, x, ray, self.range_cells) for ray in rays]
        best = None
        for cells, exits in traversals:
            t_enter = 0.0
            for cell, t_exit in zip(cells, exits, strict=True):
                if occ[cell]:
                    best = t_enter if best is None else min(best, t_enter)
                    break
                t_enter = t_exit
        return best


def fuse(counts: np.ndarray) -> np.ndarray:
    """Per cell, from summed (hits, frees): +1 occupied when there are hits and 2 hits >= frees,
    -1 free when frees > 2 hits, 0 unknown otherwise (no evidence, or too little either way)."""
    hits, frees = counts
    out = np.zeros(hits.shape, dtype=np.int8)
    out[(hits > 0) & (2 * hits >= frees)] = 1
    out[frees > 2 * hits] = -1
    return out


# -- the spec section ------------------------------------------------------------------------------
class SonarConfig(Config):
    """The sonar: a 180-degree scan of evenly spread beams."""

    kind: Literal["sonar"] = "sonar"
    beams: int = Field(
        45, ge=1, le=720, description="Beams over the 180 degrees in front (at most 720: a quarter degree)."
    )
    range_m: float = Field(4.0, gt=0, le=1000, description="Range, m.")
    noise_cells: float = Field(0.3, ge=0, le=100, description="Standard deviation of an echo's range, cells.")
    dropout: float = Field(0.05, ge=0, le=1, description="Probability that a beam returns nothing.")
    cone_deg: float = Field(0.0, ge=0, le=180, description="Beam width: its sub-rays spread over this cone, degrees.")
    sub_rays: int = Field(1, ge=1, le=32, description="Rays per beam (1: a thin beam).")

    @model_validator(mode="after")
    def _rays(self) -> SonarConfig:
        if self.beams * self.sub_rays > MAX_RAYS:
            raise ValueError(
                f"beams x sub_rays: {self.beams * self.sub_rays:,} rays a scan, more than {MAX_RAYS:,} (each ray is "
                "traced cell by cell: such a scan takes seconds, and a run makes hundreds)"
            )
        return self

    def build(self, cell_m: float) -> Sonar:
        return Sonar(self.beams, self.range_m / cell_m, self.noise_cells, self.dropout, self.cone_deg, self.sub_rays)
