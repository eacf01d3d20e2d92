"""``visual-servo``: image-based visual servoing with the analytic interaction matrix, the
classical answer to the eye-in-hand task (Espiau, Chaumette & Rives 1992; Hutchinson, Hager &
Corke 1996), as the baseline for van der Smagt & Kröse's learner.

Features s = (x, y, a): the sphere's centre in normalised image coordinates x = (u - c_u)/f,
y = (v - c_v)/f, and its apparent radius a = r/f = rho/Z. For a camera moving with linear
velocity v and angular velocity omega_z about its optical axis (the only turn this camera makes):

    x' = -v_x/Z + x v_z/Z + y omega_z,   y' = -v_y/Z + y v_z/Z - x omega_z,   a' = a v_z / Z,

the interaction matrix L (3 x 4), with the depth Z = rho/a from the size. The camera's twist
follows from the joint velocities through the arm's Jacobian: v = R J theta', and
omega_z = -theta_1' (turning about the upward vertical is turning about the downward axis the
other way). So s' = M theta' with M = L [R J; (-1, 0, 0)], and each step moves
delta_theta = -gain M^-1 (s - s*). Everything comes from the nominal models: the factory arm and
the camera as mounted when new, which is what a knocked camera costs it.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.bounds import MAX_SETTING
from nrc_cli.methods.reaching.eye_in_hand_base import EyeInHandMethod, Outcome, TrialConfig
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.sensors.hand_camera import base_rotation


class VisualServoConfig(TrialConfig):
    """Image-based visual servoing on the nominal camera and arm models."""

    kind: Literal["visual-servo"]
    gain: PositiveFloat = Field(
        1.0, le=MAX_SETTING, description="Servo gain: the fraction of the error removed per step."
    )
    max_move: PositiveFloat = Field(0.3, le=MAX_SETTING, description="Largest joint move per step, rad.")


class VisualServo(EyeInHandMethod):
    trial_s = 0.01  # measured from the suite: 200 reaches in about 2 s
    name = "visual-servo"
    config_model = VisualServoConfig
    summary = "image-based visual servoing with the analytic interaction matrix (nominal models)"
    reference = "Espiau, Chaumette & Rives 1992; Hutchinson, Hager & Corke 1996"

    def step(self, cam, s: np.ndarray, theta: np.ndarray) -> np.ndarray:
        f, rho = cam.focal_px, cam.object_radius  # nominal: the focal length as calibrated
        x, y, a = (s[0] - cam.centre[0]) / f, (s[1] - cam.centre[1]) / f, s[2] / f
        Z = rho / a
        L = np.array([[-1 / Z, 0.0, x / Z, y], [0.0, -1 / Z, y / Z, -x], [0.0, 0.0, a / Z, 0.0]])
        twist = np.vstack([base_rotation(theta[0]) @ self.model_.jacobian(theta), [-1.0, 0.0, 0.0]])
        M = L @ twist
        error = np.array([x, y, a - cam.goal_radius_px / f])
        return -self.config.gain * np.linalg.solve(M, error)

    def reach(
        self, plant: Workcell, obj: np.ndarray, theta: np.ndarray, rng: np.random.Generator, trial: int
    ) -> Outcome:
        move = self.config.max_move
        return self.servo(plant, obj, theta, rng, lambda cam, s, th: th + np.clip(self.step(cam, s, th), -move, move))
