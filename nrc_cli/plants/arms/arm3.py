"""The elbow manipulator of figure 8.1 without its wrist (the arm of Ritter et al.'s experiment).

Base rotation theta_1 about the vertical z axis, shoulder elevation theta_2, elbow theta_3; in
standard Denavit-Hartenberg terms d_1 = l_1, alpha_1 = +90 deg, a_2 = l_2, a_3 = l_3. With
rho = l_2 cos theta_2 + l_3 cos(theta_2 + theta_3), the distance of the hand from the z axis:

    x = cos theta_1 * rho,   y = sin theta_1 * rho,
    z = l_1 + l_2 sin theta_2 + l_3 sin(theta_2 + theta_3).

Every reachable target off the z axis has four closed-form solutions: shoulder front or back
(theta_1 or theta_1 + pi) times elbow up or down.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.arrays import as_batch, assemble_solutions, cos_sin, unbatch
from nrc_cli.bounds import MAX_METRES, Metres, Radians
from nrc_cli.plants.arms.configs import (
    JOINT_BOX,
    PerturbConfig,
    WorkspaceConfig,
    _check_limits,
    _check_workspace,
    workspace_problems,
)
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.registry import Config
from nrc_cli.sensors.camera import DirectSensorConfig, StereoConfig
from nrc_cli.sensors.hand_camera import HandCameraConfig

#: Order of the solutions returned by :meth:`Arm3.ik`.
SOLUTION_NAMES = ("front-elbow-up", "front-elbow-down", "back-elbow-up", "back-elbow-down")


class Arm3:
    """Three-joint elbow manipulator (SI units: m, rad)."""

    kind = "arm3"
    dof = 3
    dim = 3
    #: Which closed-form solutions (indices into ik's second axis) make up each elbow branch.
    #: Index of the elbow joint (theta_3), whose sign picks the elbow branch.
    ELBOW = 2
    BRANCHES: ClassVar[dict[str, tuple[int, ...]]] = {"elbow-up": (0, 2), "elbow-down": (1, 3)}

    def __init__(
        self,
        l1: float = 0.5,
        l2: float = 0.5,
        l3: float = 0.5,
        lower: Sequence[float] | None = None,
        upper: Sequence[float] | None = None,
    ) -> None:
        if min(l2, l3) <= 0 or l1 < 0:
            raise ValueError(f"link lengths must be positive (l1 may be 0), got {l1}, {l2}, {l3}")
        self.l1, self.l2, self.l3 = float(l1), float(l2), float(l3)
        self.lower = np.full(3, -np.pi) if lower is None else np.asarray(lower, dtype=float)
        self.upper = np.full(3, np.pi) if upper is None else np.asarray(upper, dtype=float)
        if self.lower.shape != (3,) or self.upper.shape != (3,):
            raise ValueError("joint limits must have 3 entries, one per joint")
        if np.any(self.lower >= self.upper):
            raise ValueError("every lower joint limit must be below its upper limit")

    @property
    def reach(self) -> float:
        """Largest distance from the shoulder the hand can reach, in m."""
        return self.l2 + self.l3

    @property
    def origin(self) -> np.ndarray:
        """The shoulder, l_1 above the base: the centre of the hand's reach."""
        return np.array([0.0, 0.0, self.l1])

    has_closed_form_ik = True
    n_solutions = 4

    def home(self) -> np.ndarray:
        """A posture away from the singularities (hand off the z axis, elbow bent), moved
        inside the joint limits."""
        return np.clip(np.array([0.0, 0.25 * np.pi, -0.5 * np.pi]), self.lower, self.upper)

    def copy(self) -> Arm3:
        return Arm3(self.l1, self.l2, self.l3, self.lower.copy(), self.upper.copy())

    def with_link_scaled(self, link: int, scale: float) -> Arm3:
        """A copy with l_link (1: shoulder height, 2: upper arm, 3: forearm) scaled."""
        lengths = [self.l1, self.l2, self.l3]
        lengths[link - 1] *= scale
        return Arm3(*lengths, self.lower.copy(), self.upper.copy())

    def elbow_up(self, q: np.ndarray) -> np.ndarray:
        """Whether each posture has its elbow above the shoulder-hand line: theta_3 <= 0 when the
        hand is in front of the base's plane (rho > 0), theta_3 >= 0 when reaching over behind."""
        q = np.asarray(q, dtype=float)
        rho = self.l2 * np.cos(q[..., 1]) + self.l3 * np.cos(q[..., 1] + q[..., 2])
        return np.where(rho >= 0, q[..., 2] <= 0.0, q[..., 2] >= 0.0)

    # -- forward kinematics ----------------------------------------------------------------------
    def fk(self, q: np.ndarray) -> np.ndarray:
        """Hand position(s): q (N, 3) or (3,) -> x (N, 3) or (3,)."""
        if np.ndim(q) == 1 and len(q) == 3:  # one posture: plain floats beat a dozen numpy calls
            t1, t2, t3 = np.asarray(q, dtype=float).tolist()
            rho = self.l2 * math.cos(t2) + self.l3 * math.cos(t2 + t3)
            z = self.l1 + self.l2 * math.sin(t2) + self.l3 * math.sin(t2 + t3)
            return np.array([math.cos(t1) * rho, math.sin(t1) * rho, z])
        q, single = as_batch(q, 3, "q")
        (c1, s1), (c2, s2), (c23, s23) = cos_sin(q[:, 0]), cos_sin(q[:, 1]), cos_sin(q[:, 1] + q[:, 2])
        rho = self.l2 * c2 + self.l3 * c23
        x = np.empty((q.shape[0], 3))
        x[:, 0] = c1 * rho
        x[:, 1] = s1 * rho
        x[:, 2] = self.l1 + self.l2 * s2 + self.l3 * s23
        return unbatch(x, single)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Analytic Jacobian dx/dtheta (eq. 8.5): (N, 3, 3) or (3, 3).

        With rho as above and z' = z - l_1:
        column 1 = (-sin t1 rho, cos t1 rho, 0); column 2 = (cos t1 drho2, sin t1 drho2, rho);
        column 3 = (cos t1 drho3, sin t1 drho3, l_3 cos t23), where drho2 = -z', drho3 = -l_3 sin t23.
        """
        q, single = as_batch(q, 3, "q")
        (c1, s1), (c2, s2), (c23, s23) = cos_sin(q[:, 0]), cos_sin(q[:, 1]), cos_sin(q[:, 1] + q[:, 2])
        l3c23, l3s23 = self.l3 * c23, self.l3 * s23
        rho = self.l2 * c2 + l3c23
        drho2 = -(self.l2 * s2 + l3s23)
        J = np.empty((q.shape[0], 3, 3))
        J[:, 0, 0] = -s1 * rho
        J[:, 1, 0] = c1 * rho
        J[:, 2, 0] = 0.0
        J[:, 0, 1] = c1 * drho2
        J[:, 1, 1] = s1 * drho2
        J[:, 2, 1] = rho
        J[:, 0, 2] = -c1 * l3s23
        J[:, 1, 2] = -s1 * l3s23
        J[:, 2, 2] = l3c23
        return unbatch(J, single)

    def link_positions(self, q: np.ndarray) -> np.ndarray:
        """Base, shoulder, elbow and hand: (N, 4, 3), for drawing the arm."""
        q, single = as_batch(q, 3, "q")
        t1, t2 = q[:, 0], q[:, 1]
        pts = np.zeros((q.shape[0], 4, 3))
        pts[:, 1, 2] = self.l1
        pts[:, 2, 0] = np.cos(t1) * self.l2 * np.cos(t2)
        pts[:, 2, 1] = np.sin(t1) * self.l2 * np.cos(t2)
        pts[:, 2, 2] = self.l1 + self.l2 * np.sin(t2)
        pts[:, 3] = self.fk(q)
        return unbatch(pts, single)

    # -- inverse kinematics ----------------------------------------------------------------------
    def ik(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All four closed-form solutions: (solutions (N, 4, 3), valid (N, 4)).

        Order: front elbow up, front elbow down, back elbow up, back elbow down
        (:data:`SOLUTION_NAMES`). "Front" points the arm's plane at the target
        (theta_1 = atan2(y, x)); "back" turns it half round (theta_1 + pi) and reaches over.
        "Elbow up" puts the elbow above the shoulder-hand line: theta_3 <= 0 in front,
        theta_3 >= 0 at the back.

        In the arm's plane the target sits at (rho, z') = (+-r, z - l_1) with
        r = sqrt(x^2 + y^2); the two-link solution is
        cos theta_3 = (rho^2 + z'^2 - l_2^2 - l_3^2) / (2 l_2 l_3),
        theta_2 = atan2(z', rho) - atan2(l_3 sin theta_3, l_2 + l_3 cos theta_3).
        A target outside the shell l_2 - l_3 <= |(r, z')| <= l_2 + l_3 gets NaN solutions and
        valid = False. On the z axis (r = 0) theta_1 is arbitrary; 0 is returned.
        """
        x, single = as_batch(x, 3, "x")
        r = np.sqrt(x[:, 0] ** 2 + x[:, 1] ** 2)
        zp = x[:, 2] - self.l1
        l2, l3 = self.l2, self.l3
        c3 = (r * r + zp * zp - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)
        reachable = np.abs(c3) <= 1.0 + 1e-12
        c3 = np.clip(c3, -1.0, 1.0)
        t3 = np.arccos(c3)  # the elbow angle with sin theta_3 >= 0
        phi = np.arctan2(x[:, 1], x[:, 0])  # direction of the target seen from above
        a = np.arctan2(zp, r)  # elevation of the target seen from the shoulder, in front
        b = np.arctan2(l3 * np.sqrt(1.0 - c3 * c3), l2 + l3 * c3)  # shoulder-hand vs upper arm
        # Columns: front elbow up, front elbow down, back elbow up, back elbow down. Behind,
        # rho = -r, whose elevation atan2(z', -r) is pi - a (mod 2 pi); in each case
        # theta_2 = elevation - atan2(l_3 sin theta_3, l_2 + l_3 cos theta_3).
        theta1 = np.stack([phi, phi, phi + np.pi, phi + np.pi], axis=1)
        theta2 = np.stack([a + b, a - b, np.pi - a - b, np.pi - a + b], axis=1)
        theta3 = np.stack([-t3, t3, t3, -t3], axis=1)
        sol, within = assemble_solutions([theta1, theta2, theta3], self.lower, self.upper)
        valid = reachable[:, None] & within
        sol[~reachable] = np.nan
        return unbatch(sol, single), unbatch(valid, single)

    def reachable(self, x: np.ndarray) -> np.ndarray:
        """Whether each target has at least one valid IK solution within the joint limits."""
        _, valid = self.ik(x)
        return np.any(valid, axis=-1)

    def sample_joints(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n postures drawn uniformly within the joint limits: (n, 3)."""
        return rng.uniform(self.lower, self.upper, size=(n, 3))

    def sample_workspace(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n reachable hand positions: the image under fk of uniformly drawn postures."""
        return self.fk(self.sample_joints(n, rng))


# -- the spec section of this plant kind ---------------------------------------------------------
#: arm3 seen by the two fixed cameras, its targets a block in front of it, reachable elbow up:
#: the topology-conserving map's set-up (section 8.1.1, figure 8.4), its example plant.
ARM3_STEREO = {
    "sensor": {"kind": "stereo"},
    "workspace": {"kind": "box", "lo": [0.3, -0.4, 0.2], "hi": [0.8, 0.4, 0.8]},
}


class Arm3Config(Config):
    """The elbow manipulator of figure 8.1 without its wrist (base, shoulder, elbow)."""

    name: ClassVar[str] = "arm3"
    summary: ClassVar[str] = "elbow manipulator of fig. 8.1 without wrist (base, shoulder, elbow), 3-D positioning"
    reference: ClassVar[str] = "ch. 8 introduction, fig. 8.1; Ritter, Martinetz & Schulten 1989"
    #: A perturbation this kind accepts (without ``at``), for the conformance suite's wear check.
    example_wear: ClassVar[dict | None] = {"kind": "link-length", "link": 3, "scale": 1.05}
    dof: ClassVar[int] = 3
    closed_form_ik: ClassVar[bool] = True

    kind: Literal["arm3"]
    l1: float = Field(0.5, ge=0, le=MAX_METRES, description="Shoulder height above the base, m.")
    l2: Metres = Field(0.5, description="Upper-arm length, m.")
    l3: Metres = Field(0.5, description="Forearm length, m.")
    lower: list[Radians] | None = Field(None, description="Lower joint limits (theta_1..3), rad; default -pi each.")
    upper: list[Radians] | None = Field(None, description="Upper joint limits (theta_1..3), rad; default +pi each.")
    sensor: Annotated[DirectSensorConfig | StereoConfig | HandCameraConfig, Field(discriminator="kind")] = Field(
        DirectSensorConfig(kind="direct"),
        description="How the target is observed: direct, the fixed stereo pair, or a camera in the hand.",
    )
    workspace: WorkspaceConfig = Field(JOINT_BOX, description="Where targets come from.")

    @model_validator(mode="after")
    def _consistent(self) -> Arm3Config:
        lo, hi = _check_limits(self.lower, self.upper, 3)
        _check_workspace(self.workspace, 3, 3, lo, hi)
        return self

    def problems(self) -> list[str]:
        return workspace_problems(self)

    def build(self, perturb: Sequence[PerturbConfig] = (), rng: np.random.Generator | None = None) -> Workcell:
        """The runtime plant (an arm draws nothing at random to be built: ``rng`` is unused)."""
        arm = Arm3(self.l1, self.l2, self.l3, self.lower, self.upper)
        return Workcell(arm, self.sensor.build(3), self.workspace.build(arm), pending=list(perturb))
