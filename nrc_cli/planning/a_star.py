"""A* on the grid (Hart, Nilsson & Raphael 1968): 8-connected, diagonal steps of sqrt 2, no
corner cutting, the octile distance as the (consistent) heuristic, so the path is a shortest one."""

from __future__ import annotations

import heapq
import math

import numpy as np

from nrc_cli.planning.grid import SQRT2, STEPS, Cell, Plan, at_endpoints, can_step, line_of_sight, path_length_smoothed


def octile(a: Cell, b: Cell) -> float:
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    return (SQRT2 - 1.0) * min(dr, dc) + max(dr, dc)


def a_star(free: np.ndarray, start: Cell, goal: Cell, rng=None, **_) -> Plan:
    start, goal = tuple(start), tuple(goal)
    if (answer := at_endpoints(free, start, goal)) is not None:
        answer.info["expanded"] = 0.0
        return answer
    g = {start: 0.0}
    came: dict[Cell, Cell] = {}
    heap = [(octile(start, goal), 0, start)]
    tie = 0
    expanded = 0
    while heap:
        _, _, cell = heapq.heappop(heap)
        if cell == goal:
            path = [cell]
            while path[-1] in came:
                path.append(came[path[-1]])
            return Plan(path[::-1], {"expanded": float(expanded)})
        expanded += 1
        r, c = cell
        for dr, dc, length in STEPS:
            if not can_step(free, r, c, dr, dc):
                continue
            rr, cc = r + dr, c + dc
            cost = g[cell] + length
            if cost < g.get((rr, cc), math.inf) - 1e-12:
                g[(rr, cc)] = cost
                came[(rr, cc)] = cell
                tie += 1
                heapq.heappush(heap, (cost + octile((rr, cc), goal), tie, (rr, cc)))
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
