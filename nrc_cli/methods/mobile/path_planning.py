"""Path planning on a known map (section 8.3.1, Jorgensen's second question: is a network fast
enough for path relaxation?): the planners of ``nrc_cli/planning`` side by side on the same
door-start problems of the true rooms.

Each problem: a random room, the robot just inside the door, a goal drawn from the room's free
cells at least ``min_goal_cells`` away. Every planner plans on the true room and its path is
executed there; lengths are compared with the grid optimum from ``scipy.sparse.csgraph``
(8-connected, diagonal steps sqrt 2, no corner cutting) and with the any-angle Euclidean one.
Annealing runs on the first ``sa_problems`` problems without line of sight from the door (the
others it solves at trial 0), and reports its settling trials: the first at which its path is
free of collisions and within 1.1x and 1.0x of the distance transform's length (a problem it
never settles on counts as ``sa_trials + 1``, and ``sa_settled_fraction`` says how many did).
"""

from __future__ import annotations

import math
import time
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, PositiveFloat, model_validator

from nrc_cli.errors import Stalled
from nrc_cli.methods.base import Evaluation, Method
from nrc_cli.methods.mobile.base import ANNEALING_S, PLAN_CELL_S, check_goal, trial_goal
from nrc_cli.planning import PLANNERS
from nrc_cli.planning.a_star import euclidean_optimum
from nrc_cli.planning.grid import grid_optimum, line_of_sight, path_length
from nrc_cli.plants.mobile.rooms import GridIndex, Rooms
from nrc_cli.registry import Config

PLANNING_METRICS = (
    "dt_success_rate",
    "dt_optimal_fraction",
    "dt_path_ratio_mean",
    "dt_ratio_euclidean_mean",
    "astar_success_rate",
    "astar_optimal_fraction",
    "astar_path_ratio_mean",
    "pf_success_rate",
    "pf_collision_rate",
    "pf_path_ratio_mean",
    "pf_local_minimum_rate",
    "pf_local_minimum_rate_no_sight",
    "line_of_sight_fraction",
)
#: Annealing's, when it runs (``sa_problems`` > 0).
ANNEALING_METRICS = (
    "sa_success_rate",
    "sa_collision_rate",
    "sa_path_ratio_mean",
    "sa_settle_11_median",
    "sa_settle_10_median",
    "sa_settle_10_p90",
    "sa_settled_fraction",
)


class PathPlanningConfig(Config):
    """The planners on the true rooms, and their settings."""

    kind: Literal["path-planning"]
    min_goal_cells: int = Field(8, ge=1, le=1000, description="Goals at least this far from the door (chessboard).")
    pf_eta: PositiveFloat = Field(25.0, le=1e6, description="Potential field: the repulsion's gain eta.")
    pf_rho0: PositiveFloat = Field(2.0, le=1e3, description="Potential field: the repulsion's reach rho_0, cells.")
    sa_trials: int = Field(
        5000, ge=100, le=10**7, description="Annealing: the schedule's length in trials (100 at least)."
    )
    sa_t0: PositiveFloat = Field(5.0, le=1e3, description="Annealing: the starting temperature T0 (energy in cells).")
    sa_t1: PositiveFloat = Field(0.02, le=1e3, description="Annealing: the final temperature, below T0.")
    sa_via: int = Field(8, ge=1, le=100, description="Annealing: movable via-points of the polyline.")
    sa_penalty: float = Field(
        20.0, ge=1, le=1e6, description="Annealing: energy per cell of path in collision (1 at least: a cell's length)."
    )
    sa_problems: int = Field(30, ge=0, le=100_000, description="Annealing: at most this many problems without sight.")
    goal: tuple[GridIndex, GridIndex] | None = Field(
        None, description="A fixed goal cell (row, column) instead of drawn ones."
    )

    @model_validator(mode="after")
    def _cools(self) -> PathPlanningConfig:
        if self.sa_t1 >= self.sa_t0:
            raise ValueError(f"sa_t1: {self.sa_t1:g} is not below sa_t0 ({self.sa_t0:g}): the schedule must cool")
        return self


class PathPlanning(Method):
    name = "path-planning"
    config_model = PathPlanningConfig
    summary = "distance transform, A*, potential field and annealing path relaxation on the true rooms"
    reference = "ch. 8.3.1; Jorgensen 1987; Khatib 1986; Kirkpatrick et al. 1983; Hart, Nilsson & Raphael 1968"
    plants = ("rooms",)
    sensors = ("sonar",)
    metrics = PLANNING_METRICS
    learns = False
    budget_unit = "-"
    quick_targets = 30  # problems of a smoke run
    quick_caps: ClassVar[dict[str, int]] = {"sa_trials": 1000, "sa_problems": 5}
    seeded = "the rooms (the plant's stream), the problems' rooms and goals, annealing's moves"
    check = staticmethod(check_goal)

    @classmethod
    def config_metrics(cls, config: PathPlanningConfig) -> tuple[str, ...]:
        return ANNEALING_METRICS if config.sa_problems > 0 else ()

    @classmethod
    def work(cls, spec) -> list[tuple[float, str]]:
        """Per problem the grid optimum, the distance transform, A* (twice: once for the
        any-angle optimum) and the potential field, each a plan over the grid; annealing's
        schedule on up to sa_problems."""
        c, n, problems = spec.method, spec.plant.cells, spec.evaluate.n_targets
        annealed = min(c.sa_problems, problems)
        return [
            (problems * 5 * n * PLAN_CELL_S, f"{problems:,} problems for four planners"),
            (annealed * c.sa_trials * ANNEALING_S, f"{annealed:,} annealing schedules of {c.sa_trials:,} trials"),
        ]

    def fit(self, plant: Rooms, rng: np.random.Generator, trials: int, progress=None) -> PathPlanning:
        return self

    def evaluate(self, plant: Rooms, rng: np.random.Generator, n: int) -> Evaluation:
        cfg = self.config
        start = plant.layout.entry
        rec: dict[str, list] = {k: [] for k in ("dt_ok", "dt_opt", "dt_euc", "as_ok", "as_opt", "pf_ok", "pf_min",
                                                  "pf_min_ns", "sa_ok", "s11", "s10", "los", "dt_ratio", "as_ratio",
                                                  "pf_ratio", "pf_hit", "sa_hit", "sa_ratio")}  # fmt: skip
        ms: dict[str, list] = {k: [] for k in PLANNERS}
        sa_done = 0
        plan_rng = rng.spawn(1)[0]  # annealing's own draws: the problems do not depend on its settings
        for _ in range(n):
            room = int(rng.integers(len(plant.rooms)))
            goal = trial_goal(plant, room, cfg, rng)
            free = ~plant.rooms[room]
            opt = grid_optimum(free, start, goal)
            sight = line_of_sight(free, (start[0] + 0.5, start[1] + 0.5), (goal[0] + 0.5, goal[1] + 0.5))
            rec["los"].append(sight)

            def timed(name, free=free, goal=goal, **opts):
                t0 = time.perf_counter()
                p = PLANNERS[name](free, start, goal, rng=plan_rng, **opts)
                ms[name].append(1e3 * (time.perf_counter() - t0))
                return p

            dt = timed("distance-transform")
            ok = plant.act(room, dt.path, goal) == "reached"
            rec["dt_ok"].append(ok)
            rec["dt_opt"].append(ok and abs(path_length(dt.path) - opt) < 1e-9)
            if ok:
                rec["dt_euc"].append(path_length(dt.path) / euclidean_optimum(free, start, goal))
                rec["dt_ratio"].append(path_length(dt.path) / opt)
            a = timed("a-star")
            ok = plant.act(room, a.path, goal) == "reached"
            rec["as_ok"].append(ok)
            rec["as_opt"].append(ok and abs(path_length(a.path) - opt) < 1e-9)
            if ok:
                rec["as_ratio"].append(path_length(a.path) / opt)
            pf = timed("potential-field", eta=cfg.pf_eta, rho0=cfg.pf_rho0)
            outcome = plant.act(room, pf.path, goal)
            rec["pf_ok"].append(outcome == "reached")
            rec["pf_hit"].append(outcome == "collided")
            if outcome == "reached":
                rec["pf_ratio"].append(path_length(pf.path) / opt)
            rec["pf_min"].append(pf.info.get("local_minimum", 0.0) > 0)
            if not sight:
                rec["pf_min_ns"].append(pf.info.get("local_minimum", 0.0) > 0)
            if not sight and sa_done < cfg.sa_problems:
                sa_done += 1
                reference = path_length(dt.path) if dt.path else opt
                sa = timed("annealing", reference=reference, trials=cfg.sa_trials, via=cfg.sa_via,
                           penalty=cfg.sa_penalty, t0=cfg.sa_t0, t1=cfg.sa_t1)  # fmt: skip
                outcome = plant.act(room, sa.path, goal)  # scored as every planner is: on the true room
                rec["sa_ok"].append(outcome == "reached")
                rec["sa_hit"].append(outcome == "collided")
                if outcome == "reached":
                    rec["sa_ratio"].append(path_length(sa.path) / opt)
                rec["s11"].append(sa.info["settle_11"])
                rec["s10"].append(sa.info["settle_10"])

        if not rec["pf_min_ns"] or (cfg.sa_problems > 0 and not rec["sa_ok"]):
            raise Stalled(
                f"none of the {n} problems had its goal out of sight from the door: the potential field's and "
                "annealing's figures need such problems; raise evaluate.n_targets"
            )

        def rate(key):
            return float(np.mean(rec[key])) if rec[key] else math.nan

        def mean(key):  # over the problems the planner solved (its path over the grid optimum)
            return float(np.mean(rec[key])) if rec[key] else math.nan

        def settled(key, q):
            v = np.array(rec[key], float)
            v = np.where(v < 0, cfg.sa_trials + 1, v)  # never settled: counted as one past the schedule
            return float(np.percentile(v, q)) if v.size else math.nan

        metrics = {
            "dt_success_rate": rate("dt_ok"),
            "dt_optimal_fraction": rate("dt_opt"),
            "dt_ratio_euclidean_mean": float(np.mean(rec["dt_euc"])) if rec["dt_euc"] else math.nan,
            "astar_success_rate": rate("as_ok"),
            "astar_optimal_fraction": rate("as_opt"),
            "pf_success_rate": rate("pf_ok"),
            "pf_local_minimum_rate": rate("pf_min"),
            "pf_local_minimum_rate_no_sight": rate("pf_min_ns"),
            "line_of_sight_fraction": rate("los"),
            "dt_path_ratio_mean": mean("dt_ratio"),
            "astar_path_ratio_mean": mean("as_ratio"),
            "pf_path_ratio_mean": mean("pf_ratio"),
            "pf_collision_rate": rate("pf_hit"),
        }
        if cfg.sa_problems > 0:
            metrics |= {
                "sa_success_rate": rate("sa_ok"),
                "sa_collision_rate": rate("sa_hit"),
                "sa_path_ratio_mean": mean("sa_ratio"),
                "sa_settle_11_median": settled("s11", 50),
                "sa_settle_10_median": settled("s10", 50),
                "sa_settle_10_p90": settled("s10", 90),
                "sa_settled_fraction": float(np.mean(np.array(rec["s10"]) >= 0)) if rec["s10"] else math.nan,
            }
        timings = {f"{name}_ms_median": float(np.median(v)) for name, v in ms.items() if v}
        # a planner that reached none of its goals has no path ratio: say so, not "diverged"
        planners = {"the distance transform": "dt_ratio", "A*": "as_ratio", "the potential field": "pf_ratio"}
        planners |= {"annealing": "sa_ratio"} if cfg.sa_problems > 0 else {}
        none = [name for name, key in planners.items() if not rec[key]]
        collapsed = f"{' and '.join(none)} reached no goal of its problems: no path ratio to report" if none else None
        return Evaluation(metrics, timings=timings, collapsed=collapsed)
