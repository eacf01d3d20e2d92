"""The distance-transform planner (the wavefront of the chapter's "distance transform"; Jarvis
1985): every free cell gets its path distance to the goal, 8-connected with diagonal steps of
sqrt 2 and no corner cutting, and the robot descends it.

The distances are relaxed over the whole grid at once (numpy): each pass lowers every cell to
the smallest neighbour's distance plus the step's length, until nothing changes. That is
Bellman-Ford on the grid graph, so the field is the exact path distance (a test holds it to
scipy's Dijkstra), and steepest descent on it follows a shortest path.
"""

from __future__ import annotations

import numpy as np

from nrc_cli.planning.grid import STEPS, Cell, Plan, at_endpoints, can_step


def distance_field(free: np.ndarray, goal: Cell) -> tuple[np.ndarray, int]:
    """Path distance to ``goal`` of every cell (inf where it cannot be reached or is occupied),
    and the relaxation passes it took."""
    h, w = free.shape
    d = np.full((h + 2, w + 2), np.inf)
    f = np.zeros((h + 2, w + 2), dtype=bool)
    f[1:-1, 1:-1] = free
    d[goal[0] + 1, goal[1] + 1] = 0.0
    allowed = []  # per step, the free cells (r, c) whose step to the neighbour (r + dr, c + dc) is allowed
    for dr, dc, length in STEPS:
        ok = np.roll(np.roll(f, -dr, axis=0), -dc, axis=1)
        if dr and dc:
            ok = ok & np.roll(f, -dr, axis=0) & np.roll(f, -dc, axis=1)
        allowed.append((dr, dc, length, f & ok))
    passes = 0
    while True:
        passes += 1
        new = d.copy()
        for dr, dc, length, ok in allowed:
            nb = np.roll(np.roll(d, -dr, axis=0), -dc, axis=1)  # the neighbour's distance
            new = np.where(ok, np.minimum(new, nb + length), new)
        if np.array_equal(new, d):
            return d[1:-1, 1:-1], passes
        d = new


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
        answer.info["passes"] = 0.0
        return answer
    dist, passes = distance_field(free, goal)
    return Plan(descend(free, dist, start, goal), {"passes": float(passes)})
