"""Path relaxation by simulated annealing (Kirkpatrick, Gelatt & Vecchi 1983; the chapter's
"more than 1000 settling trials" of Jorgensen's planner).

The path is a polyline from start to goal through ``via`` movable points, at first the straight
line. Its energy is its length plus ``penalty`` times its length inside occupied cells (exactly,
:func:`~nrc_cli.planning.grid.cross`; outside the grid counts as occupied), a cell only touched
at a corner or along an edge counting as ``TOUCH`` cells of it. A trial moves one via-point by
N(0, (0.5 + 4 T / T0)^2) cells and is accepted by the Metropolis rule at temperature T, which
cools geometrically from T0 to T1 over ``trials`` trials. The settling trials are the first
trial at which the path touches no occupied cell and is at most 1.1x (and 1.0x) a reference
length, the distance transform's path.

The plan returned is the cells the final polyline crosses, as a path by the grid's own rules:
the traversal's edge-to-edge chain, with a diagonal step wherever the grid allows one (both
cells beside it free) and the free orthogonal cell kept where a diagonal would cut a corner.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from nrc_cli.planning.grid import Cell, Plan, at_endpoints, can_step, cross, segment_collision

#: A cell the path only touches (a corner, an edge) counts as this much of its length in collision.
TOUCH = 0.01


def segment(free: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """(length, collision) of the segment a-b: its length inside occupied cells plus ``TOUCH``
    for each occupied cell it only touches; 0 exactly when it touches none."""
    length, inside, touched = segment_collision(free, (a[0], a[1]), (b[0], b[1]))
    return length, inside + TOUCH * touched


def relax(
    free: np.ndarray,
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
    segs = np.array([segment(free, pts[k], pts[k + 1]) for k in range(via + 1)])  # (length, bad)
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
        left, right = segment(free, pts[i - 1], p), segment(free, p, pts[i + 1])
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


def raster(free: np.ndarray, pts: np.ndarray) -> list[Cell]:
    """The cells a collision-free polyline crosses as a path by the grid's rules: the chain of
    cells it passes from edge to edge, loops cut out, and each turn of two orthogonal steps
    made one diagonal step where both cells beside it are free (else the free orthogonal cell
    is kept: the diagonal would cut a corner)."""
    chain: list[Cell] = []
    for a, b in itertools.pairwise(pts):
        for cell in cross((a[0], a[1]), (b[0], b[1])).chain:
            if not chain or chain[-1] != cell:
                chain.append(cell)
    path: list[Cell] = []
    where: dict[Cell, int] = {}
    for cell in chain:  # a cell met again: the loop since it is cut out
        if cell in where:
            for gone in path[where[cell] + 1 :]:
                del where[gone]
            del path[where[cell] + 1 :]
            continue
        where[cell] = len(path)
        path.append(cell)
    out: list[Cell] = []
    for cell in path:
        if len(out) >= 2:
            (r0, c0), (r1, c1) = out[-2], cell
            dr, dc = r1 - r0, c1 - c0
            if abs(dr) == 1 and abs(dc) == 1 and can_step(free, r0, c0, dr, dc):
                out[-1] = cell  # two orthogonal steps around a free corner: one diagonal
                continue
        out.append(cell)
    return out


def plan(free: np.ndarray, start: Cell, goal: Cell, rng: np.random.Generator, reference=None, **opts) -> Plan:
    if (answer := at_endpoints(free, start, goal)) is not None:
        answer.info |= {"settle_11": 0.0, "settle_10": 0.0, "collision_free": float(answer.path is not None)}
        return answer
    pts, info = relax(free, start, goal, rng, reference, **opts)
    return Plan(raster(free, pts) if info["collision_free"] else None, info)
