"""What the planners share: the grid's moves (8-connected, diagonal steps of length sqrt 2, no
corner cutting), the one answer every planner gives at its endpoints (:func:`at_endpoints`), a
path's length, which cells a straight segment touches (exactly: :func:`cross`) and so line of
sight, and the exact grid optimum from ``scipy.sparse.csgraph`` that planners are measured
against."""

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


def at_endpoints(free: np.ndarray, start: Cell, goal: Cell) -> Plan | None:
    """The answer every planner gives before it plans, so that all four agree: no path when the
    start or the goal is outside the grid or on an occupied cell (``info["blocked"]`` 1), the
    path ``[start]`` when they are the same cell; None when there is something to plan."""
    h, w = free.shape
    ends = (tuple(start), tuple(goal))
    if not all(0 <= r < h and 0 <= c < w and free[r, c] for r, c in ends):
        return Plan(None, {"blocked": 1.0})
    if ends[0] == ends[1]:
        return Plan([ends[0]], {"blocked": 0.0})
    return None


def path_length(path: list[Cell]) -> float:
    return float(sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(path)))


def allowed_from(free: np.ndarray, dr: int, dc: int) -> tuple[tuple[slice, slice], np.ndarray]:
    """The step (dr, dc) over the whole grid at once (:func:`can_step` for every cell): the window
    of the cells it does not leave the grid from, and over that window whether it is allowed
    (from a free cell onto a free cell, without cutting a corner)."""
    h, w = free.shape
    r0, r1 = max(0, -dr), h - max(0, dr)
    c0, c1 = max(0, -dc), w - max(0, dc)
    ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
    if dr and dc:
        ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
    return (slice(r0, r1), slice(c0, c1)), ok


def steps_allowed(free: np.ndarray) -> np.ndarray:
    """(H * W,) uint8, by flat index r * W + c: bit k is set where ``STEPS[k]`` is allowed."""
    bits = np.zeros(free.shape, dtype=np.uint8)
    for k, (dr, dc, _) in enumerate(STEPS):
        window, ok = allowed_from(free, dr, dc)
        bits[window] |= ok.view(np.uint8) << k
    return bits.ravel()


def graph(free: np.ndarray):
    """The free cells as a sparse graph (N x N, N = H * W) with the 8 moves' lengths as weights."""
    from scipy.sparse import coo_matrix  # scipy is imported where it is used, not with nrc

    h, w = free.shape
    rows, cols, vals = [], [], []
    idx = np.arange(h * w).reshape(h, w)
    for dr, dc, length in STEPS:
        window, ok = allowed_from(free, dr, dc)
        src = idx[window][ok]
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


#: Two crossings closer than this (cells) are one: the segment passes through a lattice corner.
EPS = 1e-9


@dataclass
class Crossing:
    """What a straight segment meets on the grid: every cell whose closed square it touches, in
    the order it reaches them, with the length of the segment inside each (0 for a cell it only
    touches, at a corner or along an edge); and the cells of a chain from the first cell to the
    last that steps only across edges, so consecutive cells share a side."""

    cells: list[Cell]
    lengths: list[float]
    chain: list[Cell]


def cross(a: tuple[float, float], b: tuple[float, float]) -> Crossing:
    """The cells the segment a-b (points in cell coordinates: cell (r, c) covers rows [r, r + 1)
    and columns [c, c + 1)) crosses, by Amanatides & Woo's traversal (1987, as the sonar traces
    its beams), with the grid's no-corner-cutting rule made exact: where the segment passes
    through a lattice corner it touches all four cells around it, and where it starts, ends or
    runs on a grid line it touches the cells on both sides. Cells outside the grid are listed
    too (a caller decides what they are)."""
    y0, x0 = float(a[0]), float(a[1])
    y1, x1 = float(b[0]), float(b[1])
    dy, dx = y1 - y0, x1 - x0
    length = math.hypot(dy, dx)
    cells: list[Cell] = []
    lengths: list[float] = []
    seen: dict[Cell, int] = {}

    def add(cell: Cell, inside: float) -> None:
        if cell in seen:
            lengths[seen[cell]] += inside
            return
        seen[cell] = len(cells)
        cells.append(cell)
        lengths.append(inside)

    def touch_point(y: float, x: float) -> None:
        """Every cell whose closed square holds the point (y, x): up to four on a corner."""
        rows = {math.floor(y)} | ({round(y) - 1, round(y)} if abs(y - round(y)) <= EPS else set())
        cols = {math.floor(x)} | ({round(x) - 1, round(x)} if abs(x - round(x)) <= EPS else set())
        for r in sorted(rows):
            for c in sorted(cols):
                add((r, c), 0.0)

    r, c = math.floor(y0), math.floor(x0)
    step_r, step_c = (1 if dy > 0 else -1), (1 if dx > 0 else -1)
    # the parameter t in [0, 1] at which the segment crosses the next row (column) line
    t_r = ((r + (step_r > 0)) - y0) / dy if abs(dy) > EPS else math.inf
    t_c = ((c + (step_c > 0)) - x0) / dx if abs(dx) > EPS else math.inf
    d_r = 1.0 / abs(dy) if abs(dy) > EPS else math.inf
    d_c = 1.0 / abs(dx) if abs(dx) > EPS else math.inf
    tie = EPS / max(length, EPS)  # two crossings this close in t are one corner
    chain = [(r, c)]
    t = 0.0
    touch_point(y0, x0)
    while True:
        t_next = min(t_r, t_c, 1.0)
        add((r, c), (t_next - t) * length)
        if t_next >= 1.0 - tie:
            break
        if abs(t_r - t_c) <= tie:  # through a lattice corner: the two cells beside it are touched
            add((r + step_r, c), 0.0)
            add((r, c + step_c), 0.0)
            chain.append((r + step_r, c))
            r, c = r + step_r, c + step_c
            t, t_r, t_c = t_next, t_r + d_r, t_c + d_c
        elif t_r < t_c:
            r, t, t_r = r + step_r, t_r, t_r + d_r
        else:
            c, t, t_c = c + step_c, t_c, t_c + d_c
        chain.append((r, c))
    touch_point(y1, x1)
    # a segment along a row (column) line touches the cells on its other side all the way
    if abs(dy) <= EPS and abs(y0 - round(y0)) <= EPS:
        for cc in range(min(math.floor(x0), math.floor(x1)), max(math.floor(x0), math.floor(x1)) + 1):
            add((round(y0) - 1, cc), 0.0)
            add((round(y0), cc), 0.0)
    if abs(dx) <= EPS and abs(x0 - round(x0)) <= EPS:
        for rr in range(min(math.floor(y0), math.floor(y1)), max(math.floor(y0), math.floor(y1)) + 1):
            add((rr, round(x0) - 1), 0.0)
            add((rr, round(x0)), 0.0)
    return Crossing(cells, lengths, chain)


def segment_collision(free: np.ndarray, a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float, int]:
    """(length, length inside occupied cells, occupied cells only touched) of the segment a-b,
    exactly (:func:`cross`); outside the grid counts as occupied."""
    crossing = cross(a, b)
    h, w = free.shape
    inside, touched = 0.0, 0
    for (r, c), length in zip(crossing.cells, crossing.lengths, strict=True):
        if 0 <= r < h and 0 <= c < w and free[r, c]:
            continue
        if length > 0.0:
            inside += length
        else:
            touched += 1
    return math.hypot(b[0] - a[0], b[1] - a[1]), inside, touched


def line_of_sight(free: np.ndarray, a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Whether the straight segment between two points (cell coordinates) touches no occupied
    cell and stays on the grid (exactly: a corner or an edge of an occupied cell counts)."""
    h, w = free.shape
    return all(0 <= r < h and 0 <= c < w and free[r, c] for r, c in cross(a, b).cells)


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
