"""The n-link planar arm: Psaltis et al.'s 2-D positioning task (section 8.1.1, Approach 1).

Joint i turns link i about an axis normal to the plane; angles are relative, so with the
absolute link angles ``phi_i = q_1 + ... + q_i`` the hand is at

    x = sum_i l_i cos(phi_i),    y = sum_i l_i sin(phi_i).

Closed-form inverse kinematics exists for two links (elbow up and elbow down); an arm with
more links is redundant for a 2-D position and is solved iteratively (``dls-ik``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.arrays import as_batch, assemble_solutions, cos_sin, unbatch
from nrc_cli.bounds import Metres, Radians
from nrc_cli.errors import NoClosedForm
from nrc_cli.plants.arms.configs import (
    JOINT_BOX,
    PerturbConfig,
    PlanarWorkspaceConfig,
    _check_limits,
    _check_workspace,
    workspace_problems,
)
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.registry import Config
from nrc_cli.sensors.camera import DirectSensorConfig


class PlanarArm:
    """An n-link planar arm with revolute joints and per-joint limits (SI units: m, rad)."""

    kind = "planar-arm"
    #: Which closed-form solutions (indices into ik's second axis) make up each elbow branch.
    #: Index of the elbow joint (q_2), whose sign picks the elbow branch.
    ELBOW = 1
    BRANCHES: ClassVar[dict[str, tuple[int, ...]]] = {"elbow-up": (0,), "elbow-down": (1,)}

    def __init__(
        self,
        lengths: Sequence[float] = (0.5, 0.5),
        lower: Sequence[float] | None = None,
        upper: Sequence[float] | None = None,
    ) -> None:
        self.lengths = np.asarray(lengths, dtype=float)
        if self.lengths.ndim != 1 or self.lengths.size < 1 or np.any(self.lengths <= 0):
            raise ValueError(f"lengths must be a non-empty list of positive numbers, got {lengths}")
        self.dof = self.lengths.size
        self.dim = 2
        self.lower = np.full(self.dof, -np.pi) if lower is None else np.asarray(lower, dtype=float)
        self.upper = np.full(self.dof, np.pi) if upper is None else np.asarray(upper, dtype=float)
        if self.lower.shape != (self.dof,) or self.upper.shape != (self.dof,):
            raise ValueError(f"joint limits must have {self.dof} entries, one per joint")
        if np.any(self.lower >= self.upper):
            raise ValueError("every lower joint limit must be below its upper limit")

    # -- geometry ------------------------------------------------------------------------------
    @property
    def reach(self) -> float:
        """Largest distance from the base the hand can reach, in m."""
        return float(self.lengths.sum())

    @property
    def origin(self) -> np.ndarray:
        """The base, at the origin of the plane."""
        return np.zeros(2)

    @property
    def has_closed_form_ik(self) -> bool:
        return self.dof == 2

    @property
    def n_solutions(self) -> int:
        """Number of closed-form IK solutions per target (elbow up, elbow down)."""
        return 2

    def home(self) -> np.ndarray:
        """A posture away from the stretched-out singularity: the elbow(s) bent by a quarter
        turn in all, then moved inside the joint limits."""
        q = np.zeros(self.dof)
        if self.dof > 1:
            q[1:] = 0.5 * np.pi / (self.dof - 1)
        return np.clip(q, self.lower, self.upper)

    def copy(self) -> PlanarArm:
        return PlanarArm(self.lengths.copy(), self.lower.copy(), self.upper.copy())

    def with_link_scaled(self, link: int, scale: float) -> PlanarArm:
        """A copy with link ``link`` (1-based, l_1 at the base) ``scale`` times as long."""
        lengths = self.lengths.copy()
        lengths[link - 1] *= scale
        return PlanarArm(lengths, self.lower.copy(), self.upper.copy())

    def elbow_up(self, q: np.ndarray) -> np.ndarray:
        """Whether each posture is on the elbow-up branch (q_2 <= 0, solution 0 of ``ik``)."""
        return np.asarray(q)[..., 1] <= 0.0

    # -- forward kinematics ----------------------------------------------------------------------
    def fk(self, q: np.ndarray) -> np.ndarray:
        """Hand position(s): q (N, dof) or (dof,) -> x (N, 2) or (2,): with the absolute link
        angles phi_i = q_1 + ... + q_i, x = sum_i l_i (cos phi_i, sin phi_i)."""
        if np.ndim(q) == 1 and len(q) == self.dof:  # one posture: plain floats beat a dozen numpy calls
            x = y = phi = 0.0  # summed in order, as numpy sums a batch of one (to the last bit)
            for l_i, q_i in zip(self.lengths.tolist(), np.asarray(q, dtype=float).tolist(), strict=True):
                phi += q_i
                c, s = cos_sin(phi)
                x, y = x + c * l_i, y + s * l_i
            return np.array([x, y])
        q, single = as_batch(q, self.dof, "q")
        c, s = cos_sin(np.cumsum(q, axis=1))
        x = np.empty((q.shape[0], 2))
        x[:, 0] = c @ self.lengths
        x[:, 1] = s @ self.lengths
        return unbatch(x, single)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Analytic Jacobian dx/dq (eq. 8.5): (N, 2, dof) or (2, dof).

        Joint j moves every link from j on, so column j sums the links i >= j:
        dx/dq_j = -sum_{i>=j} l_i sin(phi_i),  dy/dq_j = sum_{i>=j} l_i cos(phi_i).
        """
        q, single = as_batch(q, self.dof, "q")
        c, s = cos_sin(np.cumsum(q, axis=1))
        lx, ly = self.lengths * c, self.lengths * s
        J = np.empty((q.shape[0], 2, self.dof))
        J[:, 0, :] = -np.cumsum(ly[:, ::-1], axis=1)[:, ::-1]
        J[:, 1, :] = np.cumsum(lx[:, ::-1], axis=1)[:, ::-1]
        return unbatch(J, single)

    def link_positions(self, q: np.ndarray) -> np.ndarray:
        """Base, every joint and the hand: (N, dof + 1, 2), for drawing the arm."""
        q, single = as_batch(q, self.dof, "q")
        phi = np.cumsum(q, axis=1)
        pts = np.zeros((q.shape[0], self.dof + 1, 2))
        pts[:, 1:, 0] = np.cumsum(self.lengths * np.cos(phi), axis=1)
        pts[:, 1:, 1] = np.cumsum(self.lengths * np.sin(phi), axis=1)
        return unbatch(pts, single)

    # -- inverse kinematics ----------------------------------------------------------------------
    def ik(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All closed-form solutions of the 2-link arm: (solutions (N, 2, 2), valid (N, 2)).

        Solution 0 is elbow up (q_2 <= 0), solution 1 elbow down (q_2 >= 0). With
        ``c_2 = (x^2 + y^2 - l_1^2 - l_2^2) / (2 l_1 l_2)`` a target is reachable iff
        ``|c_2| <= 1``; then ``q_2 = atan2(+-sqrt(1 - c_2^2), c_2)`` and
        ``q_1 = atan2(y, x) - atan2(l_2 sin q_2, l_1 + l_2 cos q_2)``. A solution is valid when the
        target is reachable and both joints are within their limits; an unreachable target's
        solutions are NaN, never a wrong posture.
        """
        if not self.has_closed_form_ik:
            raise NoClosedForm(
                f"a {self.dof}-link planar arm is redundant for a 2-D target and has no "
                "closed-form inverse kinematics; use method dls-ik"
            )
        x, single = as_batch(x, 2, "x")
        l1, l2 = self.lengths
        c2 = (x[:, 0] ** 2 + x[:, 1] ** 2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        reachable = np.abs(c2) <= 1.0 + 1e-12
        c2 = np.clip(c2, -1.0, 1.0)
        s2 = np.sqrt(1.0 - c2 * c2)[:, None] * np.array([-1.0, 1.0])  # (N, 2): elbow up, elbow down
        c2 = c2[:, None]
        q1 = np.arctan2(x[:, 1], x[:, 0])[:, None] - np.arctan2(l2 * s2, l1 + l2 * c2)
        sol, within = assemble_solutions([q1, np.arctan2(s2, c2)], self.lower, self.upper)
        valid = reachable[:, None] & within
        sol[~reachable] = np.nan
        return unbatch(sol, single), unbatch(valid, single)

    def reachable(self, x: np.ndarray) -> np.ndarray:
        """Whether each target can be reached: by closed-form IK (with the joint limits) for
        two links; for more links by the annulus of radii the links span (limits ignored)."""
        if self.has_closed_form_ik:
            _, valid = self.ik(x)
            return np.any(valid, axis=-1)
        x, single = as_batch(x, 2, "x")
        r = np.hypot(x[:, 0], x[:, 1])
        inner = max(0.0, 2.0 * self.lengths.max() - self.lengths.sum())
        return unbatch((r >= inner) & (r <= self.reach), single)

    def sample_joints(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n postures drawn uniformly within the joint limits: (n, dof)."""
        return rng.uniform(self.lower, self.upper, size=(n, self.dof))

    def sample_workspace(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n reachable hand positions: the image under fk of uniformly drawn postures."""
        return self.fk(self.sample_joints(n, rng))


# -- the spec section of this plant kind ---------------------------------------------------------
class PlanarArmConfig(Config):
    """An n-link planar arm positioning its hand in 2-D (Psaltis et al. 1988)."""

    name: ClassVar[str] = "planar-arm"
    summary: ClassVar[str] = "n-link planar arm (default 2 x 0.5 m), 2-D hand positioning"
    reference: ClassVar[str] = "ch. 8.1.1 Approach 1; Psaltis, Sideris & Yamamura 1988"
    #: A perturbation this kind accepts (without ``at``), for the conformance suite's wear check.
    example_wear: ClassVar[dict | None] = {"kind": "link-length", "link": 2, "scale": 1.05}

    kind: Literal["planar-arm"]
    lengths: list[Metres] = Field([0.5, 0.5], min_length=1, max_length=20, description="Link lengths l_i, m.")
    lower: list[Radians] | None = Field(None, description="Lower joint limits, rad; default -pi each.")
    upper: list[Radians] | None = Field(None, description="Upper joint limits, rad; default +pi each.")
    sensor: DirectSensorConfig = Field(DirectSensorConfig(kind="direct"), description="How the target is observed.")
    workspace: PlanarWorkspaceConfig = Field(JOINT_BOX, description="Where targets come from.")

    @model_validator(mode="after")
    def _consistent(self) -> PlanarArmConfig:
        lo, hi = _check_limits(self.lower, self.upper, len(self.lengths))
        _check_workspace(self.workspace, len(self.lengths), 2, lo, hi)
        return self

    @property
    def dof(self) -> int:
        return len(self.lengths)

    @property
    def closed_form_ik(self) -> bool:
        """Two links have one (elbow up, elbow down); more are redundant for a 2-D target."""
        return self.dof == 2

    def problems(self) -> list[str]:
        return workspace_problems(self)

    def build(self, perturb: Sequence[PerturbConfig] = (), rng: np.random.Generator | None = None) -> Workcell:
        """The runtime plant (an arm draws nothing at random to be built: ``rng`` is unused)."""
        arm = PlanarArm(self.lengths, self.lower, self.upper)
        return Workcell(arm, self.sensor.build(2), self.workspace.build(arm), pending=list(perturb))
