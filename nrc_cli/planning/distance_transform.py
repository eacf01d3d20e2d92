"""The distance-transform planner (the wavefront of the chapter's "distance transform"; Jarvis
1985): every free cell gets its path distance to the goal, 8-connected with diagonal steps of
sqrt 2 and no corner cutting, and the robot descends it.

The wavefront is Dijkstra's: from the goal, the cells are settled in the order of their path
distance, each from its settled neighbour that gives it the shortest (``scipy.sparse.csgraph``
on the grid's graph, :func:`~nrc_cli.planning.grid.graph`, whose moves go both ways). So the
field is the exact path distance, and steepest descent on it follows a shortest path.
"""

from __future__ import annotations

import numpy as np

from nrc_cli.planning.grid import STEPS, Cell, Plan, at_endpoints, can_step, graph


def distance_field(free: np.ndarray, goal: Cell) -> tuple[np.ndarray, int]:
    """Path distance to ``goal`` of every cell (inf where it cannot be reached or is occupied),
    and the cells the wavefront settled (those it reached)."""
    from scipy.sparse.csgraph import dijkstra  # scipy is imported where it is used, not with nrc

    h, w = free.shape
    d = dijkstra(graph(free), indices=goal[0] * w + goal[1]).reshape(h, w)
    return d, int(np.isfinite(d).sum())


def descend(free: np.ndarray, dist: np.ndarray, start: Cell, goal: Cell) -> list[Cell] | None:
    """Steepest descent on the distance field from ``start``: each step to the neighbour that
    lowers the distance most by its step's length (ties to the one nearer the goal)."""
    if not np.isfinite(dist[start]):
        return None
    path = [start]
    r, c = start
    while (r, c) != tuple(goal):
        best, best_key = None, None
        for dr, dc, length in STEPS:
            if not can_step(free, r, c, dr, dc):
                continue
            rr, cc = r + dr, c + dc
            if abs(dist[rr, cc] + length - dist[r, c]) > 1e-9:
                continue  # not on a shortest path
            key = (rr - goal[0]) ** 2 + (cc - goal[1]) ** 2
            if best is None or key < best_key:
                best, best_key = (rr, cc), key
        if best is None:
            return None
        r, c = best
        path.append(best)
    return path


def plan(free: np.ndarray, start: Cell, goal: Cell, rng=None, **_) -> Plan:
    if (answer := at_endpoints(free, start, goal)) is not None:
        answer.info["settled"] = 0.0
        return answer
    dist, settled = distance_field(free, goal)
    return Plan(descend(free, dist, start, goal), {"settled": float(settled)})
