"""``nominal-model``: the non-adaptive controller of the rubber-muscle arm (the chapter's
"non-adaptive algorithms" of section 8.2's closing remark), the baseline of the map on it.

For each target: triangulate it from the two cameras, solve the arm's closed-form inverse
kinematics (the solution nearest the muscles' neutral posture theta_n, elbow up), and invert the
nominal static muscle model for the pressure differences that hold that posture
(``static_inverse``: frictionless, at the nominal temperature, with whatever datasheet error
``plant.nominal`` gives it); send them. With ``correction``, look once more: triangulate where
the hand came to rest, take its posture by the same inverse kinematics, and add the difference
of the two model inversions, dP' = dP + [inv(target) - inv(observed)]. Each reach starts from
where the last one left the arm (hysteresis lives in that history).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from nrc_cli.methods.base import Evaluation, Method
from nrc_cli.plants.arms.soft_arm import SoftArm, static_inverse
from nrc_cli.registry import Config

NOMINAL_METRICS = (
    "pos_err_mean_mm",
    "pos_err_p95_mm",
    "pos_err_max_mm",
    "unreached_fraction",
    "clipped_fraction",
    "loop_width_deg",
    "temperature_c",
)
CORRECTION_METRICS = ("first_err_mean_mm", "correction_ratio")


class NominalModelConfig(Config):
    """Triangulate, closed-form IK, invert the nominal static muscle model; optionally correct once."""

    kind: Literal["nominal-model"]
    correction: bool = Field(False, description="One corrective move from the observed hand position.")


class NominalModel(Method):
    name = "nominal-model"
    config_model = NominalModelConfig
    summary = "rubber-muscle arm without learning: triangulate, closed-form IK, invert the nominal static model"
    reference = "ch. 8.2 (closing remark: non-adaptive algorithms); Chou & Hannaford 1996"
    plants = ("soft-arm",)
    sensors = ("stereo",)
    metrics = NOMINAL_METRICS
    quick_targets = 200
    target_s = 4e-3  # measured from the suite: a target's inverse and its reach (settled), twice with the correction
    figures = ("reach", "hysteresis")
    seeded = "the targets and the cameras' pixel noise"

    @classmethod
    def config_metrics(cls, config) -> tuple[str, ...]:
        return CORRECTION_METRICS if config.correction else ()

    def fit(self, plant: SoftArm, rng: np.random.Generator, trials: int, progress=None) -> NominalModel:
        return self  # its model is the datasheet's: nothing to learn

    def command_for(self, plant: SoftArm, x: np.ndarray) -> np.ndarray | None:
        """dP (bar) the nominal model says holds the hand at x, or None if x is out of reach."""
        theta = plant.posture_for(x)
        return None if theta is None else static_inverse(plant.model, plant.arm, plant.theta_n, theta)

    def evaluate(self, plant: SoftArm, rng: np.random.Generator, n: int) -> Evaluation:
        lo, hi = plant.command.lower, plant.command.upper
        targets = plant.targets(n, rng)
        first, final, clipped, missed = [], [], 0, 0
        reached = np.zeros_like(targets)
        for i, x in enumerate(targets):
            dp = self.command_for(plant, plant.look(x[None], rng)[0])
            if dp is None:
                missed += 1
                dp = np.zeros(3)
            clipped += int(np.any((dp < lo) | (dp > hi)))
            hand = plant.act(np.clip(dp, lo, hi))
            first.append(np.linalg.norm(hand - x))
            if self.config.correction:
                seen = self.command_for(plant, plant.look(hand[None], rng)[0])
                if seen is not None:  # dP' = dP + [inv(target) - inv(observed)], inv(target) being dP
                    hand = plant.act(np.clip(2 * dp - seen, lo, hi))
            final.append(np.linalg.norm(hand - x))
            reached[i] = hand
        err = 1000.0 * np.array(final)
        loop = plant.loop(2)
        metrics = {
            "pos_err_mean_mm": float(err.mean()),
            "pos_err_p95_mm": float(np.percentile(err, 95)),
            "pos_err_max_mm": float(err.max()),
            "unreached_fraction": missed / n,
            "clipped_fraction": clipped / n,
            "loop_width_deg": float(np.max(np.abs(loop[:, 1] - loop[:, 2]))),
            "temperature_c": float(plant.temperature),
        }
        if self.config.correction:
            metrics["first_err_mean_mm"] = float(1000.0 * np.mean(first))
            metrics["correction_ratio"] = metrics["first_err_mean_mm"] / max(metrics["pos_err_mean_mm"], 1e-12)
        return Evaluation(metrics, arrays={"targets": targets, "reached": reached, "hysteresis_loop": loop})
