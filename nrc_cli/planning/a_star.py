"""A* on the grid (Hart, Nilsson & Raphael 1968): 8-connected, diagonal steps of sqrt 2, no
corner cutting, the octile distance as the (consistent) heuristic, so the path is a shortest one."""

from __future__ import annotations

import heapq
import math

import numpy as np

from nrc_cli.planning.grid import (
    SQRT2,
    STEPS,
    Cell,
    Plan,
    at_endpoints,
    line_of_sight,
    path_length_smoothed,
    steps_allowed,
)

#: What a diagonal step adds to the octile distance over a straight one.
OCTILE_DIAGONAL = SQRT2 - 1.0


def octile(a: Cell, b: Cell) -> float:
    """The octile distance: the grid's path length between two cells with no obstacle between."""
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return OCTILE_DIAGONAL * min(dr, dc) + max(dr, dc)


def a_star(free: np.ndarray, start: Cell, goal: Cell, rng=None, **_) -> Plan:
    """A* over the cells by their flat index r * W + c: the steps each cell may take are worked
    out for the whole grid at once (numpy, :func:`~nrc_cli.planning.grid.steps_allowed`, a bit
    per step), so the search itself only pops, relaxes and pushes. Ties on f go to the cell
    pushed first, and a neighbour is relaxed in the order of ``STEPS``: the path is the one a
    search over (row, column) cells in that order finds."""
    start, goal = tuple(start), tuple(goal)
    if (answer := at_endpoints(free, start, goal)) is not None:
        answer.info["expanded"] = 0.0
        return answer
    h, w = free.shape
    bits = steps_allowed(free)
    moves = [(dr * w + dc, length) for dr, dc, length in STEPS]
    moves_of = [[]] * (1 << len(STEPS))  # the moves a cell's bits allow, in STEPS's order
    for b in np.flatnonzero(np.bincount(bits)).tolist():  # the sets of bits the grid has
        moves_of[b] = [m for k, m in enumerate(moves) if b >> k & 1]
    bits = bits.tolist()
    gr, gc = goal
    s, t = start[0] * w + start[1], gr * w + gc
    g = [math.inf] * (h * w)
    came = [-1] * (h * w)
    g[s] = 0.0
    heap = [(octile(start, goal), 0, s)]
    tie = 0
    expanded = 0
    pop, push, diagonal = heapq.heappop, heapq.heappush, OCTILE_DIAGONAL  # looked up once, not per cell
    while heap:
        _, _, cell = pop(heap)
        if cell == t:
            path = [cell]
            while came[path[-1]] >= 0:
                path.append(came[path[-1]])
            return Plan([divmod(i, w) for i in reversed(path)], {"expanded": float(expanded)})
        expanded += 1
        base = g[cell]
        for offset, length in moves_of[bits[cell]]:
            nb = cell + offset
            cost = base + length
            if cost < g[nb] - 1e-12:
                g[nb] = cost
                came[nb] = cell
                tie += 1
                r, c = divmod(nb, w)
                dr = r - gr if r > gr else gr - r
                dc = c - gc if c > gc else gc - c  # octile(): the same sum, without the calls
                push(heap, (cost + (diagonal * dc + dr if dr > dc else diagonal * dr + dc), tie, nb))
    return Plan(None, {"expanded": float(expanded)})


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
