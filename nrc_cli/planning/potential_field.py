"""The potential-field planner (Khatib 1986; section 8.3.1's "local" method): an attractive
bowl at the goal plus a repulsion from obstacles, descended step by step,

    U(q) = 1/2 |q - g|^2 + 1/2 eta (1/rho(q) - 1/rho_0)^2   for rho(q) < rho_0, else the bowl alone,

with rho the Euclidean distance to the nearest occupied cell (``scipy.ndimage``'s exact
distance transform). Discrete steepest descent over the 8 moves (no corner cutting); a cell
with no lower neighbour that is not the goal is a local minimum: the planner fails there, and
says so (Koren & Borenstein 1991)."""

from __future__ import annotations

import numpy as np

from nrc_cli.planning.grid import STEPS, Cell, Plan, at_endpoints, can_step


def potential(free: np.ndarray, goal: Cell, eta: float = 25.0, rho0: float = 2.0) -> np.ndarray:
    from scipy import ndimage

    rho = ndimage.distance_transform_edt(free)
    rr, cc = np.indices(free.shape)
    u = 0.5 * ((rr - goal[0]) ** 2 + (cc - goal[1]) ** 2)
    near = (rho < rho0) & free
    u = u + np.where(near, 0.5 * eta * (1.0 / np.maximum(rho, 1e-9) - 1.0 / rho0) ** 2, 0.0)
    return np.where(free, u, np.inf)


def plan(free: np.ndarray, start: Cell, goal: Cell, rng=None, eta: float = 25.0, rho0: float = 2.0, **_) -> Plan:
    if (answer := at_endpoints(free, start, goal)) is not None:
        answer.info["local_minimum"] = 0.0
        return answer
    u = potential(free, goal, eta, rho0)
    h, w = free.shape
    path = [tuple(start)]
    r, c = start
    for _ in range(4 * h * w):
        if (r, c) == tuple(goal):
            return Plan(path, {"local_minimum": 0.0})
        best, best_u = None, u[r, c]
        for dr, dc, _length in STEPS:
            if not can_step(free, r, c, dr, dc):
                continue
            rr, cc = r + dr, c + dc
            if u[rr, cc] < best_u:
                best, best_u = (rr, cc), u[rr, cc]
        if best is None:
            return Plan(None, {"local_minimum": 1.0})
        r, c = best
        path.append(best)
    return Plan(None, {"local_minimum": 1.0})
