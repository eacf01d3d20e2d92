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


def segment(occupied: np.ndarray, a: np.ndarray, b: np.ndarray, step: float = 0.2) -> tuple[float, float]:
    """(length, length in collision) of the segment a-b, sampled every ``step`` cells (outside
    the grid counts as collision)."""
    seg = float(math.hypot(b[0] - a[0], b[1] - a[1]))
    n = max(1, int(seg / step))
    t = (np.arange(n) + 0.5) / n
    r = np.floor(a[0] + t * (b[0] - a[0])).astype(int)
    c = np.floor(a[1] + t * (b[1] - a[1])).astype(int)
    h, w = occupied.shape
    inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
    hit = ~inside
    hit[inside] = occupied[r[inside], c[inside]]
    return seg, seg * float(hit.sum()) / n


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
    final length. A trial re-measures only the two segments its via-point joins."""
    a = np.array(start, float) + 0.5
    b = np.array(goal, float) + 0.5
    pts = a + np.linspace(0.0, 1.0, via + 2)[:, None] * (b - a)
    segs = np.array([segment(occupied, pts[k], pts[k + 1]) for k in range(via + 1)])  # (length, bad)
    settle = {1.1: -1.0, 1.0: -1.0}

    def check(k: int) -> None:
        length, bad = segs[:, 0].sum(), segs[:, 1].sum()
        if bad == 0 and reference is not None:
            for f in settle:
                if settle[f] < 0 and length <= f * reference + 1e-9:
                    settle[f] = float(k)

    check(0)
    cool = (t1 / t0) ** (1.0 / max(1, trials - 1))
    temp = t0
    for k in range(1, trials + 1):
        i = int(rng.integers(1, via + 1))
        p = pts[i] + rng.normal(size=2) * (0.5 + 4.0 * temp / t0)
        left, right = segment(occupied, pts[i - 1], p), segment(occupied, p, pts[i + 1])
        old = segs[i - 1, 0] + segs[i, 0] + penalty * (segs[i - 1, 1] + segs[i, 1])
        new = left[0] + right[0] + penalty * (left[1] + right[1])
        if new <= old or rng.random() < math.exp(-(new - old) / temp):
            pts[i] = p
            segs[i - 1], segs[i] = left, right
            check(k)
        temp *= cool
    info = {
        "settle_11": settle[1.1],
        "settle_10": settle[1.0],
        "collision_free": float(segs[:, 1].sum() == 0),
        "length": float(segs[:, 0].sum()),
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
