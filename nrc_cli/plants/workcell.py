"""A workcell: the arm as it really is, the sensor that sees its targets, and the region the
targets come from. This is the runtime object a spec's ``plant`` block builds for the arm kinds.

It is also where the cost of learning on a real robot is counted: every call of :meth:`move`
is a plant call (the arm physically moving and the sensor looking), however it is batched.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from nrc_cli.plants.arm3 import Arm3
from nrc_cli.plants.planar_arm import PlanarArm


class Sensor(Protocol):
    dim_obs: int

    def observe(self, X: np.ndarray, rng: np.random.Generator) -> np.ndarray: ...
    def in_view(self, X: np.ndarray) -> np.ndarray: ...
    def locate(self, obs: np.ndarray) -> np.ndarray: ...


class Workspace(Protocol):
    def sample(self, n: int, rng: np.random.Generator, arm: PlanarArm | Arm3) -> np.ndarray: ...


@dataclass
class JointBox:
    """Targets are fk of postures drawn uniformly in a joint box (all reachable)."""

    lower: np.ndarray
    upper: np.ndarray

    def sample(self, n: int, rng: np.random.Generator, arm: PlanarArm | Arm3) -> np.ndarray:
        return arm.fk(rng.uniform(self.lower, self.upper, size=(n, arm.dof)))


@dataclass
class CartesianBox:
    """Targets are drawn uniformly in an axis-aligned box of positions (some may be unreachable)."""

    lo: np.ndarray
    hi: np.ndarray

    def sample(self, n: int, rng: np.random.Generator, arm: PlanarArm | Arm3) -> np.ndarray:
        return rng.uniform(self.lo, self.hi, size=(n, self.lo.size))

    @property
    def linear_size(self) -> float:
        """The largest side of the box, in m (the "linear size of the workspace")."""
        return float(np.max(self.hi - self.lo))


@dataclass
class Workcell:
    arm: PlanarArm | Arm3
    sensor: Sensor
    workspace: Workspace
    moves: int = 0

    @property
    def kind(self) -> str:
        return self.arm.kind

    def targets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n target positions from the workspace, (n, dim) in m."""
        return self.workspace.sample(n, rng, self.arm)

    def move(self, q: np.ndarray) -> np.ndarray:
        """Send the arm to posture(s) q and return where the hand really is. Counted."""
        q = np.asarray(q, dtype=float)
        self.moves += 1 if q.ndim == 1 else q.shape[0]
        return self.arm.fk(q)
