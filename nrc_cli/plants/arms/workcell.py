"""A workcell: the arm as it really is, the sensor that sees its targets, and the region the
targets come from. This is the runtime object a spec's ``plant`` block builds for the arm kinds.

It is also where the cost of learning on a real robot is counted: every posture sent with
:meth:`Workcell.act` is a plant call (the arm physically moving and the sensor looking), however
it is batched; :class:`WorkcellBatch` acts on many alike workcells at once (lock-step training).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np

from nrc_cli.plants.base import Arm, Command, Perturbation, Traits, WearAndTear


class Sensor(Protocol):
    dim_obs: int

    def observe(self, X: np.ndarray, rng: np.random.Generator) -> np.ndarray: ...
    def in_view(self, X: np.ndarray) -> np.ndarray: ...
    def locate(self, obs: np.ndarray) -> np.ndarray: ...


class Workspace(Protocol):
    def sample(self, n: int, rng: np.random.Generator, arm: Arm) -> np.ndarray: ...


@dataclass
class JointBox:
    """Targets are fk of postures drawn uniformly in a joint box (all reachable)."""

    lower: np.ndarray
    upper: np.ndarray

    def sample(self, n: int, rng: np.random.Generator, arm: Arm) -> np.ndarray:
        return arm.fk(rng.uniform(self.lower, self.upper, size=(n, arm.dof)))


@dataclass
class CartesianBox:
    """Targets are drawn uniformly in an axis-aligned box of positions (some may be unreachable)."""

    lo: np.ndarray
    hi: np.ndarray

    def sample(self, n: int, rng: np.random.Generator, arm: Arm) -> np.ndarray:
        return rng.uniform(self.lo, self.hi, size=(n, self.lo.size))


@dataclass
class Ring:
    """Targets drawn uniformly over the area of a ring sector of a planar arm's plane."""

    r: tuple[float, float]
    angle: tuple[float, float]

    def sample(self, n: int, rng: np.random.Generator, arm: Arm) -> np.ndarray:
        r = np.sqrt(rng.uniform(self.r[0] ** 2, self.r[1] ** 2, size=n))
        phi = rng.uniform(*self.angle, size=n)
        return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1)


@dataclass
class Workcell(WearAndTear):
    """The arm as it really is, its sensor, the target region, and the wear still to come (a
    :class:`~nrc_cli.plants.base.Plant` commanded with joint angles).

    ``act`` is the robot moving (counted in ``moves``, the plant's ``cost`` in plant calls; the
    wear whose ``at`` the count has reached is met before the move, whatever the method does);
    ``hand`` is the experimenter measuring where a posture puts the hand (not counted: it is how
    nrc scores a method, not something a method may use to learn). ``offset`` is a joint-angle
    offset the real arm has acquired.
    """

    cost_unit = "plant calls"
    traits: ClassVar[Traits] = Traits(arm=True)

    arm: Arm
    sensor: Sensor
    workspace: Workspace
    moves: int = 0
    offset: np.ndarray | None = None
    pending: list[Perturbation] = field(default_factory=list)
    happened: list[tuple[int, Perturbation]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.pending = sorted(self.pending, key=lambda e: e.at)
        if self.offset is None:
            self.offset = np.zeros(self.arm.dof)
        self._start = copy.deepcopy(vars(self))  # the plant as built, for reset

    @property
    def kind(self) -> str:
        return self.arm.kind

    @property
    def command(self) -> Command:
        """Joint angles, rad, within the arm's limits."""
        return Command("joint angles", "rad", self.arm.dof, self.arm.lower, self.arm.upper)

    @property
    def cost(self) -> int:
        return self.moves

    def reset(self, rng: np.random.Generator | None = None) -> Workcell:
        """The plant as it was built: no plant call made, no wear met (an arm draws nothing
        at random to start, so ``rng`` is unused)."""
        other = copy.copy(self)
        vars(other).update(copy.deepcopy(self._start))
        return other

    def targets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n target positions from the workspace, (n, dim) in m."""
        return self.workspace.sample(n, rng, self.arm)

    def hand(self, q: np.ndarray) -> np.ndarray:
        """Where posture(s) q put the real hand. Not counted as a plant call."""
        return self.arm.fk(np.asarray(q, dtype=float) + self.offset)

    def act(self, q: np.ndarray) -> np.ndarray:
        """Send the arm to posture(s) q and return where the hand really is. Counted."""
        if self.pending:
            self.apply_due()
        q = np.asarray(q, dtype=float)
        self.moves += 1 if q.ndim == 1 else q.shape[0]
        return self.hand(q)

    def look(self, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Where the sensor says points x are, in world coordinates (NaN if unseen)."""
        return self.sensor.locate(self.sensor.observe(x, rng))


class WorkcellBatch:
    """Many alike workcells (one arm, one sensor) acted on together, for lock-step training over
    seeds: a posture each, the hands computed at once, each cell that acts counted. No wear and
    tear: the cells must have none pending and no joint offset."""

    def __init__(self, cells: Sequence[Workcell]) -> None:
        if any(c.pending or np.any(c.offset) for c in cells):
            raise ValueError("a batch of workcells meets no wear and tear; run a cell with perturb on its own")
        self.cells = list(cells)
        self.arm = cells[0].arm

    def act(self, q: np.ndarray, acting: np.ndarray) -> np.ndarray:
        """Postures q (S, dof), one a cell; where each hand is (S, dim). The cells ``acting``
        (a mask over them) are counted a plant call each; the others' rows are computed and
        not counted (their answer is not used)."""
        for i in np.flatnonzero(acting):
            self.cells[i].moves += 1
        return self.arm.fk(q)
