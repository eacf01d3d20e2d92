"""The monocular camera in the robot's hand (van der Smagt & Kröse 1991; section 8.1.1).

The camera sits at arm3's hand looking straight down and turns with the base rotation theta_1
only (a wrist that keeps it vertical): the simplest faithful set-up for a three-joint arm, in
which the rotation R of step 5 between two images is a rotation about the optical axis by the
change of theta_1. It sees a sphere of known radius rho as the image position of its centre
(u, v) and its apparent radius r, all in pixels:

    X_c = R(theta_1) (X_object - X_hand),   u = f X_c,x / X_c,z + c_u,   v = f X_c,y / X_c,z + c_v,
    r = f rho / X_c,z.

Its mounting can be knocked (wear and tear): a roll about the optical axis, a tilt about the
image's horizontal axis, a changed focal length.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from nrc_cli.bounds import Metres, Noise
from nrc_cli.registry import Config


def base_rotation(theta1: float) -> np.ndarray:
    """World -> camera rotation of a camera looking straight down, image x along the arm's
    horizontal direction (cos t1, sin t1, 0), optical axis along -z."""
    c, s = np.cos(theta1), np.sin(theta1)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


def axis_rotation(angle: float) -> np.ndarray:
    """Rotation of camera coordinates by ``angle`` about the optical (z) axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class HandCamera:
    """Pinhole camera at the hand; ``roll``, ``tilt`` (rad) and ``focal_scale`` are the mounting
    as it really is (0, 0, 1 when new)."""

    def __init__(
        self,
        focal_px: float = 500.0,
        width_px: int = 640,
        height_px: int = 480,
        noise_px: float = 0.0,
        object_radius: float = 0.02,
        goal_depth: float = 0.2,
    ) -> None:
        self.focal_px, self.width_px, self.height_px = float(focal_px), int(width_px), int(height_px)
        self.noise_px = float(noise_px)
        self.object_radius, self.goal_depth = float(object_radius), float(goal_depth)
        self.roll, self.tilt, self.focal_scale = 0.0, 0.0, 1.0

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.width_px / 2.0, self.height_px / 2.0])

    @property
    def goal_radius_px(self) -> float:
        """The predetermined apparent size: the object's radius seen from the goal depth."""
        return self.focal_px * self.object_radius / self.goal_depth

    def rotation(self, theta1: float) -> np.ndarray:
        """World -> camera rotation at base angle theta_1, with the mounting's roll and tilt."""
        ct, st = np.cos(self.tilt), np.sin(self.tilt)
        tilt = np.array([[1.0, 0.0, 0.0], [0.0, ct, -st], [0.0, st, ct]])
        return axis_rotation(self.roll).T @ tilt.T @ base_rotation(theta1)

    def features(self, theta: np.ndarray, hand: np.ndarray, obj: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """(u, v, r) in pixels of the sphere at ``obj`` seen from the hand at ``hand`` (posture
        ``theta``), with Gaussian pixel noise; NaN when it is behind the camera or outside the
        image."""
        Xc = self.rotation(theta[0]) @ (obj - hand)
        f = self.focal_px * self.focal_scale
        if Xc[2] <= self.object_radius:
            return np.full(3, np.nan)
        s = np.array([f * Xc[0] / Xc[2], f * Xc[1] / Xc[2], f * self.object_radius / Xc[2]])
        s[:2] += self.centre
        if self.noise_px > 0:
            s = s + rng.normal(size=3) * self.noise_px
        inside = 0 <= s[0] <= self.width_px and 0 <= s[1] <= self.height_px
        return s if inside else np.full(3, np.nan)

    def camera_coordinates(self, s: np.ndarray) -> np.ndarray:
        """The object's position in the camera frame from its features, using the nominal focal
        length and the known radius: Z = f rho / r, X = (u - c_u) Z / f, Y = (v - c_v) Z / f."""
        Z = self.focal_px * self.object_radius / s[2]
        return np.array([(s[0] - self.centre[0]) * Z / self.focal_px, (s[1] - self.centre[1]) * Z / self.focal_px, Z])


# -- the spec section ------------------------------------------------------------------------------
class HandCameraConfig(Config):
    """A camera in the hand looking straight down, turning with theta_1, seeing a sphere of known
    radius (van der Smagt & Kröse 1991); the task puts the sphere at the image centre at the
    apparent size it has from ``goal_depth``."""

    kind: Literal["hand-camera"]
    focal_px: float = Field(500.0, gt=0, le=1e6, description="Focal length in pixels.")
    width_px: int = Field(640, gt=0, le=100_000, description="Image width in pixels.")
    height_px: int = Field(480, gt=0, le=100_000, description="Image height in pixels.")
    noise_px: Noise = Field(0.0, description="Standard deviation of Gaussian noise on u, v and r, pixels.")
    object_radius: Metres = Field(0.02, description="Radius of the sphere, m.")
    goal_depth: Metres = Field(0.2, description="Distance from camera to sphere at the goal, m.")

    def build(self, dim: int) -> HandCamera:
        return HandCamera(
            self.focal_px, self.width_px, self.height_px, self.noise_px, self.object_radius, self.goal_depth
        )
