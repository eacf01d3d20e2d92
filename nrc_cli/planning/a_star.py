"""A* on the grid (Hart, Nilsson & Raphael 1968): 8-connected, diagonal steps of sqrt 2, no
corner cutting, the octile distance as the (consistent) heuristic, so the path is a shortest one."""

from __future__ import annotations

import heapq
import math

import numpy as np

from nrc_cli.planning.grid import SQRT2, STEPS, Cell, Plan, at_endpoints, line_of_sight, path_length_smoothed


def octile(a: Cell, b: Cell) -> float:
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return (SQRT2 - 1.0) * min(dr, dc) + max(dr, dc)


def a_star(free: np.ndarray, start: Cell, goal: Cell, rng=None, **_) -> Plan:
    """A* over the cells by their flat index r * W + c: the steps each cell may take are worked
    out for the whole grid at once (numpy, :func:`steps_allowed`), so the search itself only pops,
    relaxes and pushes. Ties on f go to the cell pushed first, and a neighbour is relaxed in
    the order of ``STEPS``: the path is the one a search over (row, column) cells in that order
    finds."""
    start, goal = tuple(start), tuple(goal)
    if (answer := at_endpoints(free, start, goal)) is not None:
        answer.info["expanded"] = 0.0
        return answer
    h, w = free.shape
    allowed = steps_allowed(free)
    moves = [(dr * w + dc, length) for dr, dc, length in STEPS]
    gr, gc = goal
    s, t = start[0] * w + start[1], gr * w + gc
    g = [math.inf] * (h * w)
    came = [-1] * (h * w)
    g[s] = 0.0
    heap = [(octile(start, goal), 0, s)]
    tie = 0
    expanded = 0
    while heap:
        _, _, cell = heapq.heappop(heap)
        if cell == t:
            path = [cell]
            while came[path[-1]] >= 0:
                path.append(came[path[-1]])
            return Plan([divmod(i, w) for i in reversed(path)], {"expanded": float(expanded)})
        expanded += 1
        base = g[cell]
        for ok, (offset, length) in zip(allowed[cell].tolist(), moves):  # noqa: B905 (8 and 8)
            if not ok:
                continue
            nb = cell + offset
            cost = base + length
            if cost < g[nb] - 1e-12:
                g[nb] = cost
                came[nb] = cell
                tie += 1
                r, c = divmod(nb, w)
                dr, dc = abs(r - gr), abs(c - gc)
                heapq.heappush(heap, (cost + ((SQRT2 - 1.0) * min(dr, dc) + max(dr, dc)), tie, nb))
    return Plan(None, {"expanded": float(expanded)})


def steps_allowed(free: np.ndarray) -> np.ndarray:
    """(H * W, 8) bool: for each cell (flat index) whether each of the 8 ``STEPS`` is allowed
    from it (onto a free cell of the grid, without cutting a corner)."""
    h, w = free.shape
    out = np.zeros((h, w, len(STEPS)), dtype=bool)
    for k, (dr, dc, _) in enumerate(STEPS):
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc:
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        out[r0:r1, c0:c1, k] = ok
    return out.reshape(h * w, len(STEPS))


plan = a_star


def euclidean_optimum(free: np.ndarray, start: Cell, goal: Cell) -> float:
    """The any-angle shortest path between cell centres over the visibility graph of the free
    cells' centres and the obstacle corners nearby: approximated by the straight line when it
    is clear, else by the grid optimum shortened by line-of-sight smoothing of its path."""
    centre = (start[0] + 0.5, start[1] + 0.5), (goal[0] + 0.5, goal[1] + 0.5)
    if line_of_sight(free, *centre):
        return math.hypot(goal[0] - start[0], goal[1] - start[1])
    plan = a_star(free, start, goal)
    if plan.path is None:
        return math.inf
    return path_length_smoothed(free, plan.path)
