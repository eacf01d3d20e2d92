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

from nrc_cli.methods.eye_in_hand_base import EyeInHandMethod, Outcome, TrialConfig
from nrc_cli.plants.workcell import Workcell
from nrc_cli.sensors.hand_camera import base_rotation


class ReconstructIKConfig(TrialConfig):
    """Reconstruct the object's position from the nominal camera model, then closed-form IK."""

    kind: Literal["reconstruct-ik"]


class ReconstructIK(EyeInHandMethod):
    def reach(
        self, plant: Workcell, obj: np.ndarray, theta: np.ndarray, rng: np.random.Generator, trial: int
    ) -> Outcome:
        cfg, cam = self.config, plant.sensor
        s = cam.features(theta, plant.hand(theta), obj, rng)
        for step in range(cfg.max_steps):
            if np.isnan(s).any() or self.done(cam, s):
                return self.outcome(plant, obj, theta, s, step, not np.isnan(s).any())
            hand = self.model_.fk(theta)  # where the model says the hand (and camera) is
            seen = hand + base_rotation(theta[0]).T @ cam.camera_coordinates(s)  # the object, reconstructed
            sols, valid = self.model_.ik(seen + np.array([0.0, 0.0, cam.goal_depth]))
            if not valid[0]:
                return self.outcome(plant, obj, theta, s, step, False)
            theta = sols[0]
            s = cam.features(theta, plant.move(theta), obj, rng)
        return self.outcome(plant, obj, theta, s, cfg.max_steps, bool(np.isfinite(s).all() and self.done(cam, s)))
