"""What the planners share: the grid's moves (8-connected, diagonal steps of length sqrt 2, no
corner cutting), a path's length, line of sight, and the exact grid optimum from
``scipy.sparse.csgraph`` that planners are measured against."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

SQRT2 = math.sqrt(2.0)
#: (d_row, d_col, length) of the 8 moves.
STEPS = [
    (-1, 0, 1.0),
    (1, 0, 1.0),
    (0, -1, 1.0),
    (0, 1, 1.0),
    (-1, -1, SQRT2),
    (-1, 1, SQRT2),
    (1, -1, SQRT2),
    (1, 1, SQRT2),
]

Cell = tuple[int, int]


@dataclass
class Plan:
    """A planner's answer: the path of cells from start to goal (None: it found none), and what
    it reports of itself (local minima, settling trials, ...)."""

    path: list[Cell] | None
    info: dict[str, float] = field(default_factory=dict)


def can_step(free: np.ndarray, r: int, c: int, dr: int, dc: int) -> bool:
    """Whether the step (dr, dc) from (r, c) stays on free cells without cutting a corner."""
    h, w = free.shape
    rr, cc = r + dr, c + dc
    if not (0 <= rr < h and 0 <= cc < w and free[rr, cc]):
        return False
    return not (dr and dc) or (free[r + dr, c] and free[r, c + dc])


def path_length(path: list[Cell]) -> float:
    return float(sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(path)))


def graph(free: np.ndarray):
    """The free cells as a sparse graph (N x N, N = H * W) with the 8 moves' lengths as weights."""
    from scipy.sparse import coo_matrix  # scipy is imported where it is used, not with nrc

    h, w = free.shape
    rows, cols, vals = [], [], []
    idx = np.arange(h * w).reshape(h, w)
    for dr, dc, length in STEPS:
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        a = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc:
            a &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        src = idx[r0:r1, c0:c1][a]
        rows.append(src)
        cols.append(src + dr * w + dc)
        vals.append(np.full(src.size, length))
    n = h * w
    return coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()


def grid_optimum(free: np.ndarray, start: Cell, goal: Cell) -> float:
    """The shortest 8-connected path length without corner cutting (inf if none): scipy's
    Dijkstra on :func:`graph`."""
    from scipy.sparse.csgraph import dijkstra

    w = free.shape[1]
    d = dijkstra(graph(free), indices=start[0] * w + start[1])
    return float(d[goal[0] * w + goal[1]])


def line_of_sight(free: np.ndarray, a: tuple[float, float], b: tuple[float, float], step: float = 0.2) -> bool:
    """Whether the straight segment between two points (cell coordinates) stays on free cells,
    sampled every ``step`` cells."""
    n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / step) + 2)
    t = np.linspace(0.0, 1.0, n)
    rr = np.floor(a[0] + t * (b[0] - a[0])).astype(int)
    cc = np.floor(a[1] + t * (b[1] - a[1])).astype(int)
    h, w = free.shape
    inside = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
    return bool(inside.all() and free[rr, cc].all())


def euclidean_optimum(free: np.ndarray, start: Cell, goal: Cell) -> float:
    """The any-angle shortest path between cell centres over the visibility graph of the free
    cells' centres and the obstacle corners nearby: approximated by the straight line when it
    is clear, else by the grid optimum shortened by line-of-sight smoothing of its path."""
    from nrc_cli.planning.a_star import a_star

    centre = (start[0] + 0.5, start[1] + 0.5), (goal[0] + 0.5, goal[1] + 0.5)
    if line_of_sight(free, *centre):
        return math.hypot(goal[0] - start[0], goal[1] - start[1])
    plan = a_star(free, start, goal)
    if plan.path is None:
        return math.inf
    return path_length_smoothed(free, plan.path)


def path_length_smoothed(free: np.ndarray, path: list[Cell]) -> float:
    """A path's length after string pulling: from each kept cell, jump to the farthest later
    cell in line of sight (centre to centre)."""
    pts = [(r + 0.5, c + 0.5) for r, c in path]
    i, total = 0, 0.0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not line_of_sight(free, pts[i], pts[j]):
            j -= 1
        total += math.hypot(pts[j][0] - pts[i][0], pts[j][1] - pts[i][1])
        i = j
    return total
