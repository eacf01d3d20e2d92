"""What the room-map methods share (section 8.3.1, Jorgensen 1987): the stored maps, the
trial, and its report.

``fit`` builds the stored map of each of the K rooms as Jorgensen did (``budget.trials`` sonar
scans from poses spread over the room, fused, unknown stored as occupied) and hands the maps to
the method's memory. ``evaluate`` makes ``evaluate.n_targets`` trials: the robot enters a random
room, scans once from just inside the door, the memory turns the scan into a map of the room
(``recall``), the room is identified as the stored map with the largest overlap, a goal is
drawn from the room's free cells, the planner plans from the door on the recalled map, and the
path is executed open loop on the true room (a collision, no path, or stopping short is a
failure). With ``anticipatory``, the robot also follows its path, scans again every ``every``
cells, clamps all it has seen so far, recalls, and re-plans: the chapter's third way.
"""

from __future__ import annotations

import math
import time
from typing import ClassVar

import numpy as np
from pydantic import Field

from nrc_cli.methods.base import Evaluation, Method
from nrc_cli.planning import PLANNERS
from nrc_cli.planning.grid import grid_optimum, path_length
from nrc_cli.plants.mobile.rooms import GridIndex, Layout, Rooms, door_of
from nrc_cli.registry import Config
from nrc_cli.sensors.sonar import fuse

#: The book's recall time on an IBM AT: "more than 2.5 hours" (Jorgensen 1987).
BOOK_RECALL_S = 2.5 * 3600

PLAN_METRICS = (
    "plan_success_rate",
    "collision_rate",
    "no_path_rate",
    "path_ratio_mean",
)
RECALL_METRICS = (
    "identification_rate",
    "unknown_overlap",
    "accuracy_true",
    "exact_recall_rate",
    "spurious_rate",
)
WORLD_METRICS = ("stored_map_accuracy", "scan_seen_fraction", "memory_bytes")
ANTICIPATORY_METRICS = ("anticipatory_success_rate", "anticipatory_scans_mean")


class MapMethodConfig(Config):
    """The settings every room-map method shares: the planner and the trial."""

    retired: ClassVar[dict[str, str]] = {
        "baselines": "the baselines are methods of their own (nearest-map, scan-only, stored-map), and a run of "
        "each meets the same scans and goals; configs/hopfield-map-baselines.yaml runs them beside the rule"
    }

    planner: str = Field("distance-transform", description=f"The planner: {', '.join(PLANNERS)}.")
    anticipatory: bool = Field(False, description="Also follow the path, rescan, recall and re-plan on the way.")
    every: int = Field(5, ge=1, le=1000, description="Anticipatory: cells between scans on the way.")
    min_goal_cells: int = Field(8, ge=1, le=1000, description="Goals at least this far from the door (chessboard).")
    goal: tuple[GridIndex, GridIndex] | None = Field(
        None, description="A fixed goal cell (row, column) instead of drawn ones."
    )


def check_goal(plant_config, config) -> str | None:
    """A fixed goal must be a free cell of every room: inside the grid, off the outer walls, and
    free in every room read from a file (a drawn room is checked when it is drawn)."""
    goal = getattr(config, "goal", None)
    if goal is None:
        return None
    given = plant_config.read()
    h, w = given[0].shape[1:] if given else (plant_config.height, plant_config.width)
    r, c = goal
    if not (0 < r < h - 1 and 0 < c < w - 1):
        return (
            f"method.goal: {list(goal)} is outside the room or in its outer wall (rows 1..{h - 2}, columns 1..{w - 2})"
        )
    entry = given[1].entry if given else Layout(h, w, door_of(w)).entry
    if tuple(goal) == tuple(entry):
        return f"method.goal: {list(goal)} is the cell inside the door, where the robot starts: nothing to plan"
    if given is not None:
        for name, room in zip(plant_config.files, given[0], strict=True):
            if room[r, c]:
                return f"method.goal: {list(goal)} is inside a wall or furniture of {name}"
    return None


def check_planner(plant_config, config) -> str | None:
    if config.planner not in PLANNERS:
        from nrc_cli.errors import did_you_mean

        return f"method.planner: unknown planner {config.planner!r}{did_you_mean(config.planner, PLANNERS)}"
    return check_goal(plant_config, config)


def trial_goal(plant: Rooms, room: int, config, rng: np.random.Generator) -> tuple[int, int]:
    """The trial's goal: the fixed one (which must be free in this room), or one drawn."""
    if config.goal is not None:
        if plant.rooms[room][tuple(config.goal)]:
            from nrc_cli.errors import Stalled

            raise Stalled(f"method.goal {list(config.goal)} is inside an obstacle of drawn room {room}: choose another")
        return tuple(config.goal)
    return tuple(int(v) for v in plant.goals(room, 1, rng, config.min_goal_cells)[0])


#: What the room maps' runs cost (measured here with the suite running beside, so generous): a
#: sonar ray traced (twice: for its echo and for the cells it frees), a weight of the network
#: read in a recall step, a cell of the grid in a plan (the distance transform's, A*'s or the
#: potential field's: 0.15-0.6 ms on a 32 x 32 room, under load; benchmarks/bench_hopfield.py).
RAY_S, WEIGHT_S, PLAN_CELL_S = 180e-6, 1e-9, 6e-7
#: A trial of annealing's path relaxation (two segments traced, a Metropolis step).
ANNEALING_S = 30e-6


def scans_work(spec, scans: int) -> tuple[float, str]:
    """``scans`` sonar scans of the plant's sonar."""
    sonar = spec.plant.sensor
    rays = sonar.beams * sonar.sub_rays
    return scans * rays * RAY_S, f"{scans:,} sonar scans of {rays:,} rays"


class MapMethod(Method):
    """A memory of room maps on the rooms plant; subclasses say how a scan becomes a map
    (``recall``) and what they store (``store``)."""

    plants = ("rooms",)
    sensors = ("sonar",)
    learns = True
    budget_unit = "sonar scans per stored map"
    default_trials = 8
    quick_trials = 4
    quick_targets = 60  # door-scan trials of a smoke run
    seeded = "the rooms (the plant's stream), stored-map poses, sonar noise, trial rooms and goals"
    figures: ClassVar[tuple[str, ...]] = ("rooms",)
    check = staticmethod(check_planner)
    #: Whether the memory identifies the room (the scan-only baselines do not).
    identifies: ClassVar[bool] = True

    @classmethod
    def config_metrics(cls, config) -> tuple[str, ...]:
        return ANTICIPATORY_METRICS if config.anticipatory else ()

    @classmethod
    def memory(cls, spec) -> list[tuple[float, str]]:
        n = spec.plant.cells
        return [(4.0 * n * n * 3, f"{n:,} x {n:,} weights and their workspace")]

    @classmethod
    def work(cls, spec) -> list[tuple[float, str]]:
        """The stored maps' scans, a door scan a trial (more on the way, anticipatory), a recall
        a trial (a network's: up to max_iterations steps over its N^2 weights), and a plan a
        trial (annealing's cost as path-planning's)."""
        c, n, trials = spec.method, spec.plant.cells, spec.evaluate.n_targets
        rooms = len(spec.plant.files) if spec.plant.files else spec.plant.count
        scans = rooms * max(1, spec.budget.trials or 0) + trials * (1 + 10 * c.anticipatory)
        steps = getattr(c, "max_iterations", 1) if cls.name == "hopfield-map" else 0
        plans = trials * (1 + 10 * c.anticipatory)
        plan_s = ANNEALING_S * 5000 if c.planner == "annealing" else n * PLAN_CELL_S
        return [
            scans_work(spec, scans),
            (trials * steps * n * n * WEIGHT_S, f"{trials:,} recalls of {n * n:,} weights"),
            (plans * plan_s, f"{plans:,} plans with {c.planner}"),
        ]

    # -- learning ---------------------------------------------------------------------------------
    def fit(self, plant: Rooms, rng: np.random.Generator, trials: int, progress=None) -> MapMethod:
        k = len(plant.rooms)
        maps = []
        for room in range(k):
            maps.append(plant.stored_map(room, rng, positions=max(1, int(trials))))
            if progress:
                progress(room + 1, k)
        self.maps_ = np.stack(maps)
        self.store(self.maps_)
        return self

    def store(self, maps: np.ndarray) -> None:
        """Build the memory from the stored maps (K, N) in {+1, -1}."""

    def recall(
        self, x: np.ndarray, observed: np.ndarray, rng: np.random.Generator, room: int | None = None
    ) -> tuple[np.ndarray, dict]:
        """A map (N,) in {+1, -1} of the room from the observation x (N,) in {+1, -1, 0}
        (``room``, the true one, is for the ceiling baseline alone: a memory must not look)."""
        raise NotImplementedError

    def memory_bytes(self) -> int:
        return int(self.maps_.astype(np.int8).nbytes)

    # -- measurement -----------------------------------------------------------------------------------
    def evaluate(self, plant: Rooms, rng: np.random.Generator, n: int) -> Evaluation:
        cfg = self.config
        k, shape = len(plant.rooms), plant.rooms.shape[1:]
        pose = plant.layout.entry_pose
        start = plant.layout.entry
        planner = PLANNERS[cfg.planner]
        keys = ("ident", "unk", "acc", "exact", "spur", "outcome", "ratio", "seen", "iters", "cycles", "ms")
        rec: dict[str, list] = {key: [] for key in keys}
        anticip, scans_used = [], []
        # the planner's and the recall's own draws (annealing's; an asynchronous or random-start
        # recall's): every method and planner on the same seed meets the same rooms, scans and goals
        plan_rng, recall_rng = rng.spawn(2)
        first = None
        for _ in range(n):
            room = int(rng.integers(k))
            x = plant.scan(room, pose, rng)
            observed = x != 0
            t0 = time.perf_counter()
            m, info = self.recall(x, observed, recall_rng, room)
            rec["ms"].append(1e3 * (time.perf_counter() - t0))
            rec["iters"].append(info.get("iterations", 0))
            rec["cycles"].append(bool(info.get("cycle", False)))
            overlaps = self.maps_.astype(np.float32) @ m.astype(np.float32) / m.size
            rec["ident"].append(int(np.argmax(overlaps)) == room)
            unknown = ~observed
            stored = self.maps_[room]
            unk = float(np.mean(m[unknown] == stored[unknown])) if unknown.any() else 1.0
            rec["unk"].append(unk)
            rec["acc"].append(float(np.mean(m == plant.truth(room))))
            rec["exact"].append(unk >= 0.99)
            rec["spur"].append(float(overlaps.max()) < 0.9)  # near no stored map: a mixture or a spurious state
            rec["seen"].append(float(observed.mean()))
            goal = trial_goal(plant, room, cfg, rng)
            free = (m == -1).reshape(shape).copy()
            free[start] = free[goal] = True
            plan = planner(free, start, goal, rng=plan_rng)
            outcome = plant.act(room, plan.path, goal)
            rec["outcome"].append(outcome)
            if outcome == "reached":
                rec["ratio"].append(path_length(plan.path) / grid_optimum(~plant.rooms[room], start, goal))
            if first is None:
                first = {"room": room, "scan": x.reshape(shape), "recalled": m.reshape(shape), "goal": goal,
                         "path": np.array(plan.path if plan.path else [start]), "outcome": outcome}  # fmt: skip
            if cfg.anticipatory:
                ok, used = self._anticipate(plant, room, x, start, goal, rng, plan_rng, recall_rng)
                anticip.append(ok)
                scans_used.append(used)
        out = rec["outcome"]
        metrics = {
            "plan_success_rate": float(np.mean([o == "reached" for o in out])),
            "collision_rate": float(np.mean([o == "collided" for o in out])),
            "no_path_rate": float(np.mean([o == "no path" for o in out])),
            "path_ratio_mean": float(np.mean(rec["ratio"])) if rec["ratio"] else math.nan,
            "stored_map_accuracy": float(np.mean([np.mean(self.maps_[r] == plant.truth(r)) for r in range(k)])),
            "scan_seen_fraction": float(np.mean(rec["seen"])),
            "memory_bytes": float(self.memory_bytes()),
        }
        if self.identifies:
            metrics |= {
                "identification_rate": float(np.mean(rec["ident"])),
                "unknown_overlap": float(np.mean(rec["unk"])),
                "accuracy_true": float(np.mean(rec["acc"])),
                "exact_recall_rate": float(np.mean(rec["exact"])),
                "spurious_rate": float(np.mean(rec["spur"])),
            }
        metrics |= self.extra_metrics(rec)
        if cfg.anticipatory:
            metrics["anticipatory_success_rate"] = float(np.mean(anticip))
            metrics["anticipatory_scans_mean"] = float(np.mean(scans_used))
        ms = float(np.median(rec["ms"]))
        timings = {"recall_ms_median": ms, "recall_speedup_vs_book": BOOK_RECALL_S / max(ms / 1e3, 1e-12)}
        arrays = {"rooms": plant.rooms.astype(np.int8), "stored": self.maps_.reshape(k, *shape)}
        if first:
            arrays |= {
                "scan": first["scan"],
                "recalled": first["recalled"],
                "path": first["path"],
                "trial": np.array([first["room"], *first["goal"]]),
            }
        # a memory whose maps let no path through has no path ratio: say why, not "diverged"
        collapsed = (
            None
            if rec["ratio"]
            else f"no planned path reached its goal in {n} trials (every map it recalled blocked or misled)"
        )
        return Evaluation(metrics, arrays=arrays, timings=timings, collapsed=collapsed)

    def extra_metrics(self, rec: dict) -> dict[str, float]:
        return {}

    def _anticipate(
        self, plant: Rooms, room: int, x: np.ndarray, start, goal, rng, plan_rng, recall_rng
    ) -> tuple[bool, int]:
        """Follow the plan, scanning every ``every`` cells from where the robot is (facing the
        next cell), all scans fused and clamped; re-plan after each. Success: the goal reached
        with no collision on the true room."""
        cfg = self.config
        shape = plant.rooms.shape[1:]
        counts = np.zeros((2, x.size), dtype=np.int32)
        counts[0, x == 1] += 1
        counts[1, x == -1] += 1
        here, scans = tuple(start), 1
        planner = PLANNERS[cfg.planner]
        for _ in range(200):
            obs = fuse(counts)
            m, _ = self.recall(obs, obs != 0, recall_rng, room)
            free = (m == -1).reshape(shape).copy()
            free[here] = free[goal] = True
            plan = planner(free, here, goal, rng=plan_rng)
            if plan.path is None:
                return False, scans
            leg = plan.path[: cfg.every + 1]
            if plant.act(room, leg, leg[-1]) != "reached":
                return False, scans
            here = tuple(leg[-1])
            if here == tuple(goal):
                return True, scans
            ahead = plan.path[min(len(plan.path) - 1, cfg.every + 1)]
            heading = math.atan2(ahead[0] - here[0], ahead[1] - here[1])
            counts += plant.scan_counts(room, (here[0] + 0.5, here[1] + 0.5, heading), rng)
            scans += 1
        return False, scans
