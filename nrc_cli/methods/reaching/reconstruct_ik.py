"""``reconstruct-ik``: reconstruct the object's position, then solve the inverse kinematics.

The "traditional" pipeline of section 8.1 applied to the camera in the hand: from the sphere's
image position and apparent size, with the nominal focal length and the camera's nominal pose
at the current posture, compute where the sphere is in the world; put the hand at the goal
depth above it with the factory model's closed-form IK (front, elbow up); move; look again and
repeat until the image says it is there. With exact models it gets there in one move; with a
knocked camera its reconstruction is wrong in a way that looking again does not fix.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from nrc_cli.methods.reaching.eye_in_hand_base import EyeInHandMethod, Outcome, TrialConfig
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.sensors.hand_camera import base_rotation


class ReconstructIKConfig(TrialConfig):
    """Reconstruct the object's position from the nominal camera model, then closed-form IK."""

    kind: Literal["reconstruct-ik"]


class ReconstructIK(EyeInHandMethod):
    trial_s = 0.01  # measured from the suite: 200 reaches in about 1 s
    name = "reconstruct-ik"
    config_model = ReconstructIKConfig
    summary = "reconstruct the object from the nominal hand-camera model, then closed-form IK"
    reference = "ch. 8.1 (the traditional pipeline); Craig 1989"

    def reach(
        self, plant: Workcell, obj: np.ndarray, theta: np.ndarray, rng: np.random.Generator, trial: int
    ) -> Outcome:
        return self.servo(plant, obj, theta, rng, self.next_posture)

    def next_posture(self, cam, s: np.ndarray, theta: np.ndarray) -> np.ndarray | None:
        """Where the nominal models say the hand should go: the reconstructed sphere, raised by
        the goal depth, through closed-form IK (front, elbow up); None if out of reach."""
        hand = self.model_.fk(theta)  # where the model says the hand (and camera) is
        seen = hand + base_rotation(theta[0]).T @ cam.camera_coordinates(s)  # the sphere, reconstructed
        sols, valid = self.model_.ik(seen + np.array([0.0, 0.0, cam.goal_depth]))
        return sols[0] if valid[0] else None
