"""The planners' grid geometry and their shared rules: which cells a segment touches (exactly),
annealing's paths valid by the grid's rules, and one answer at the endpoints for all four."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nrc_cli.planning import PLANNERS
from nrc_cli.planning.annealing import raster, relax
from nrc_cli.planning.grid import STEPS, can_step, cross, graph, line_of_sight, path_length, steps_allowed


def touches(cell: tuple[int, int], a, b) -> bool:
    """Whether the closed segment a-b meets the closed square of ``cell``, in exact arithmetic:
    Liang-Barsky clipping of the segment's parameter to the square's four slabs."""
    r, c = cell
    (y0, x0), (y1, x1) = [tuple(Fraction(v) for v in p) for p in (a, b)]
    lo, hi = Fraction(0), Fraction(1)
    for p0, d, low, high in ((y0, y1 - y0, r, r + 1), (x0, x1 - x0, c, c + 1)):
        if d == 0:
            if not low <= p0 <= high:
                return False
            continue
        t_a, t_b = (low - p0) / d, (high - p0) / d
        lo, hi = max(lo, min(t_a, t_b)), min(hi, max(t_a, t_b))
    return lo <= hi


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.floats(0.0, 0.6), st.integers(0, 2**32 - 1))
def test_the_whole_grid_step_rule_is_can_step_at_every_cell(h, w, p, seed):
    """A*'s step bits and the distance transform's graph both say what ``can_step`` says, cell by
    cell and step by step (the graph's edge weighs the step's length)."""
    free = np.random.default_rng(seed).random((h, w)) >= p
    bits = steps_allowed(free).reshape(h, w)
    edges = graph(free).todok()
    for r, c in itertools.product(range(h), range(w)):
        for k, (dr, dc, length) in enumerate(STEPS):
            ok = bool(free[r, c]) and can_step(free, r, c, dr, dc)
            assert bool(bits[r, c] >> k & 1) == ok
            if 0 <= r + dr < h and 0 <= c + dc < w:  # (a flat index off the grid is another cell's)
                assert edges.get((r * w + c, (r + dr) * w + c + dc), 0.0) == (length if ok else 0.0)
        assert edges[r * w + c].nnz == bin(bits[r, c]).count("1")


# points on a quarter-cell lattice hit corners, edges and grid lines often; exact in binary
quarter = st.integers(-8, 40).map(lambda k: k / 4)


@settings(max_examples=400, deadline=None)
@given(quarter, quarter, quarter, quarter)
def test_a_segment_touches_exactly_the_cells_its_closed_set_meets(y0, x0, y1, x1):
    a, b = (y0, x0), (y1, x1)
    got = cross(a, b)
    box = [
        (r, c)
        for r in range(math.floor(min(y0, y1)) - 1, math.floor(max(y0, y1)) + 2)
        for c in range(math.floor(min(x0, x1)) - 1, math.floor(max(x0, x1)) + 2)
    ]
    assert set(got.cells) == {cell for cell in box if touches(cell, a, b)}
    assert len(got.cells) == len(set(got.cells))
    assert math.isclose(sum(got.lengths), math.hypot(y1 - y0, x1 - x0), abs_tol=1e-9)
    # the chain steps across edges only, from the start's cell to the end's
    assert got.chain[0] == (math.floor(y0), math.floor(x0))
    assert got.chain[-1] in got.cells
    assert all(abs(p[0] - q[0]) + abs(p[1] - q[1]) == 1 for p, q in zip(got.chain, got.chain[1:], strict=False))


def test_line_of_sight_through_the_corner_of_an_occupied_cell_is_blocked():
    """The segment between the centres of (0, 0) and (1, 1) passes the corner (0, 1) and (1, 0)
    share: an occupied one there blocks it, as the grid's no-corner-cutting rule says (the old
    test, sampling every 0.2 cell, never saw it)."""
    free = np.ones((2, 2), dtype=bool)
    free[0, 1] = False
    assert not line_of_sight(free, (0.5, 0.5), (1.5, 1.5))
    free[0, 1] = True
    assert line_of_sight(free, (0.5, 0.5), (1.5, 1.5))


def test_a_segment_clipping_a_corner_by_less_than_a_sampling_step_collides():
    """A path pulled tight past an obstacle's corner, inside it by 0.05 cell: in collision."""
    free = np.ones((5, 5), dtype=bool)
    free[2, 2] = False  # the obstacle's corner at (2, 2)
    assert not line_of_sight(free, (0.5, 1.05), (4.5, 2.95))  # crosses x = 2 at y = 2.05
    assert line_of_sight(free, (0.5, 0.5), (4.5, 1.9))


def _valid(free: np.ndarray, path, start, goal) -> bool:
    if tuple(path[0]) != tuple(start) or tuple(path[-1]) != tuple(goal) or not free[tuple(path[0])]:
        return False
    steps = itertools.pairwise(path)
    return all(
        max(abs(q[0] - p[0]), abs(q[1] - p[1])) == 1 and can_step(free, p[0], p[1], q[0] - p[0], q[1] - p[1])
        for p, q in steps
    )


def test_every_path_annealing_calls_collision_free_is_valid_by_the_grids_rules():
    """Random grids of 8-64 cells a side and 0-45% obstacles: the old planner's plans broke the
    grid's rules in 20 of 48 (its sampled test missed clipped corners)."""
    rng = np.random.default_rng(0)
    returned = 0
    for _ in range(30):
        n = int(rng.integers(8, 65))
        free = rng.random((n, n)) > rng.uniform(0, 0.45)
        cells = np.argwhere(free)
        s, g = (tuple(int(v) for v in cells[i]) for i in rng.choice(len(cells), 2, replace=False))
        plan = PLANNERS["annealing"](free, s, g, rng=rng, trials=1500)
        if plan.path is not None:
            returned += 1
            assert _valid(free, plan.path, s, g), (n, s, g, plan.path)
    assert returned >= 10


def test_the_raster_keeps_the_free_orthogonal_cell_where_a_diagonal_would_cut_a_corner():
    free = np.ones((3, 3), dtype=bool)
    free[0, 1] = False
    pts = np.array([[0.5, 0.5], [1.5, 0.6], [1.6, 1.5]])  # down, then right: around the free (1, 0)
    path = raster(free, pts)
    assert path == [(0, 0), (1, 0), (1, 1)] and _valid(free, path, (0, 0), (1, 1))
    free[0, 1] = True
    assert raster(free, pts) == [(0, 0), (1, 1)]  # both cells beside it free: one diagonal step


def test_annealing_is_scored_by_its_path_executed_on_the_true_room():
    """path-planning executes annealing's path on the true room as it does every planner's: its
    success and collision rates are those of the executed paths (no collision: the paths are
    valid), and its path ratio is measured."""
    from nrc_cli import runner
    from nrc_cli.spec import load

    from .conftest import ROOT

    [(_, spec)] = load(ROOT / "configs" / "path-planning.yaml", ["evaluate.n_targets=30", "method.sa_trials=800"])
    m = runner.run(spec.model_copy(update={"method": spec.method.model_copy(update={"sa_problems": 6})})).metrics
    assert m["sa_collision_rate"] == 0.0
    assert m["sa_success_rate"] > 0 and m["sa_path_ratio_mean"] >= 1.0 - 1e-9


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_planner_gives_the_same_answer_at_its_endpoints(name):
    free = np.ones((6, 6), dtype=bool)
    free[2, 2] = False
    opts = {"rng": np.random.default_rng(0), "trials": 50} if name == "annealing" else {}
    plan = PLANNERS[name]
    assert plan(free, (2, 2), (5, 5), **opts).path is None  # the start on an obstacle
    assert plan(free, (0, 0), (2, 2), **opts).path is None  # the goal on one
    assert plan(free, (0, 0), (9, 0), **opts).path is None  # the goal off the grid
    assert plan(free, (4, 1), (4, 1), **opts).path == [(4, 1)]  # already there
    assert plan(free, (0, 0), (5, 5), **opts).info.get("blocked", 0.0) == 0.0


def test_relaxation_settles_only_on_a_path_touching_no_occupied_cell():
    free = np.ones((12, 12), dtype=bool)
    free[3:9, 6] = False
    start, goal = (6, 1), (6, 10)
    ref = path_length(PLANNERS["distance-transform"](free, start, goal).path)
    pts, info = relax(free, start, goal, np.random.default_rng(0), ref, trials=3000)
    assert info["collision_free"] == 1.0 and info["settle_11"] > 0 and info["length"] <= 1.1 * ref
    assert all(line_of_sight(free, p, q) for p, q in itertools.pairwise(pts))
