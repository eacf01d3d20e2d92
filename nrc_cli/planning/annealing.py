"""Path relaxation by simulated annealing (Kirkpatrick, Gelatt & Vecchi 1983; the chapter's
"more than 1000 settling trials" of Jorgensen's planner).

The path is a polyline from start to goal through ``via`` movable points, at first the straight
line. Its energy is its length plus ``penalty`` times its length inside occupied cells
(sampled every 0.2 cell). A trial moves one via-point by N(0, (0.5 + 4 T / T0)^2) cells and is
accepted by the Metropolis rule at temperature T, which cools geometrically from T0 to T1 over
``trials`` trials. The settling trials are the first trial at which the path is free of
collisions and at most 1.1x (and 1.0x) a reference length, the distance transform's path.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from nrc_cli.planning.grid import Cell, Plan


def _samples(pts: np.ndarray, step: float = 0.2) -> tuple[np.ndarray, np.ndarray]:
    """Points every ``step`` along each segment, and each sample's share of its segment's length."""
    out, weights = [], []
    for a, b in itertools.pairwise(pts):
        seg = float(np.hypot(*(b - a)))
        n = max(1, int(seg / step))
        t = (np.arange(n) + 0.5) / n
        out.append(a + t[:, None] * (b - a))
        weights.append(np.full(n, seg / n))
    return np.concatenate(out), np.concatenate(weights)


def energy(occupied: np.ndarray, pts: np.ndarray, penalty: float) -> tuple[float, float, float]:
    """(energy, length, length in collision) of a polyline in cell coordinates."""
    length = float(np.sum(np.hypot(*(pts[1:] - pts[:-1]).T)))
    s, wt = _samples(pts)
    h, w = occupied.shape
    r, c = np.floor(s[:, 0]).astype(int), np.floor(s[:, 1]).astype(int)
    outside = (r < 0) | (r >= h) | (c < 0) | (c >= w)
    hit = outside.copy()
    hit[~outside] = occupied[r[~outside], c[~outside]]
    bad = float(wt[hit].sum())
    return length + penalty * bad, length, bad


def relax(
    occupied: np.ndarray,
    start: Cell,
    goal: Cell,
    rng: np.random.Generator,
    reference: float | None = None,
    trials: int = 5000,
    via: int = 8,
    penalty: float = 20.0,
    t0: float = 5.0,
    t1: float = 0.02,
) -> tuple[np.ndarray, dict[str, float]]:
    """The relaxed polyline (via + 2, 2) and: settle_11 / settle_10 (the first trial free of
    collisions within 1.1x / 1.0x ``reference``; -1 if never), collision-free at the end,
    final length."""
    a = np.array(start, float) + 0.5
    b = np.array(goal, float) + 0.5
    pts = a + np.linspace(0.0, 1.0, via + 2)[:, None] * (b - a)
    e, length, bad = energy(occupied, pts, penalty)
    settle = {1.1: -1.0, 1.0: -1.0}

    def check(k: int, length: float, bad: float) -> None:
        if bad == 0 and reference is not None:
            for f in settle:
                if settle[f] < 0 and length <= f * reference + 1e-9:
                    settle[f] = float(k)

    check(0, length, bad)
    cool = (t1 / t0) ** (1.0 / max(1, trials - 1))
    temp = t0
    for k in range(1, trials + 1):
        i = int(rng.integers(1, via + 1))
        moved = pts.copy()
        moved[i] += rng.normal(size=2) * (0.5 + 4.0 * temp / t0)
        e2, l2, b2 = energy(occupied, moved, penalty)
        if e2 <= e or rng.random() < math.exp(-(e2 - e) / temp):
            pts, e, length, bad = moved, e2, l2, b2
            check(k, length, bad)
        temp *= cool
    info = {
        "settle_11": settle[1.1],
        "settle_10": settle[1.0],
        "collision_free": float(bad == 0),
        "length": length,
    }
    return pts, info


def raster(pts: np.ndarray) -> list[Cell]:
    """The cells a polyline passes, as an 8-connected path (consecutive duplicates removed)."""
    cells: list[Cell] = []
    for a, b in itertools.pairwise(pts):
        n = max(2, int(np.hypot(*(b - a)) / 0.1) + 2)
        for t in np.linspace(0.0, 1.0, n):
            p = a + t * (b - a)
            cell = (math.floor(p[0]), math.floor(p[1]))
            if not cells or cells[-1] != cell:
                if cells and max(abs(cell[0] - cells[-1][0]), abs(cell[1] - cells[-1][1])) > 1:
                    continue
                cells.append(cell)
    return cells


def plan(free: np.ndarray, start: Cell, goal: Cell, rng: np.random.Generator, reference=None, **opts) -> Plan:
    pts, info = relax(~free, start, goal, rng, reference, **opts)
    path = raster(pts) if info["collision_free"] else None
    if path and tuple(path[-1]) != tuple(goal):
        path.append(tuple(goal))
    return Plan(path, info)
