"""``ffn-general``: general learning (Psaltis, Sideris & Yamamura 1988; section 8.1.1).

"Very much like supervised learning, but here the plant input theta must be provided by the
user": postures theta are drawn from a distribution the user chooses, the arm moves there, the
cameras see the hand at x, and N is trained on the pairs (x, theta) to minimise |theta - N(x)|.
Its success "depends on the interpolation capabilities of the network. Correct choice of theta
may pose a problem", in two ways nrc shows:

- a sampling box that just covers the inverse of the operating region spends every sample
  where it matters; the arm's real joint ranges put most samples outside the region;
- a box holding both elbow branches gives the network two answers for one x; least squares
  learns their average, a nearly straight arm pointing at the target (Jordan & Rumelhart 1992).
  ``averaged_branches_err_mean_mm`` is the error of exactly that averaged arm, and
  ``elbow_bend_ratio`` (mean |elbow angle| of the controller over that of the true inverse)
  falls towards 0 as the arm straightens.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.bounds import Radians
from nrc_cli.errors import SpecError
from nrc_cli.methods.base import Evaluation
from nrc_cli.methods.reaching.ffn_base import FFNConfig, FFNMethod
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.registry import Config


class Sampling(Config):
    """Where general learning draws its postures."""

    sample_lower: list[Radians] | None = Field(
        None, description="Lower corner of the posture box sampled, rad; default the controller's joint box."
    )
    sample_upper: list[Radians] | None = Field(
        None, description="Upper corner of the posture box sampled, rad; default the controller's joint box."
    )

    @model_validator(mode="after")
    def _both(self) -> Sampling:
        if (self.sample_lower is None) != (self.sample_upper is None):
            raise ValueError("give both sample_lower and sample_upper, or neither")
        return self


class FFNGeneralConfig(FFNConfig, Sampling):
    """General learning: supervised on (x, theta) from postures the user chooses."""

    kind: Literal["ffn-general"]


class FFNGeneral(FFNMethod):
    name = "ffn-general"
    config_model = FFNGeneralConfig
    summary = "general learning: supervised on (x, theta) from postures theta the user chooses to sample"
    reference = "ch. 8.1.1 Approach 1; Psaltis, Sideris & Yamamura 1988; Jordan & Rumelhart 1992"
    metrics = (*FFNMethod.metrics, "averaged_branches_err_mean_mm")

    def setup(self, plant: Workcell, rng: np.random.Generator, trials: int) -> None:
        super().setup(plant, rng, trials)
        self.sample_box_ = sample_box(self, plant)

    def learn(self, plant: Workcell, rng: np.random.Generator, n: int, lr: float) -> None:
        general_step(self, plant, rng, n, lr)

    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        out = super().evaluate(plant, rng, n)
        out.metrics["averaged_branches_err_mean_mm"] = averaged_branches_error(plant, out.arrays["targets"])
        return out


def sample_box(method: FFNMethod, plant: Workcell) -> tuple[np.ndarray, np.ndarray]:
    cfg = method.config
    if cfg.sample_lower is None:
        return method.box_
    lo, hi = np.asarray(cfg.sample_lower, float), np.asarray(cfg.sample_upper, float)
    if lo.shape != (plant.arm.dof,) or hi.shape != (plant.arm.dof,) or np.any(hi <= lo):
        raise SpecError([f"method.sample_lower/sample_upper: need {plant.arm.dof} values each, lower < upper"])
    return lo, hi


def general_step(method: FFNMethod, plant: Workcell, rng: np.random.Generator, n: int, lr: float) -> None:
    """One update of general learning from n postures of the user's choosing."""
    lo, hi = method.sample_box_
    theta = rng.uniform(lo, hi, size=(n, plant.arm.dof))  # the plant input, supplied by the user
    x_obs = plant.look(plant.act(theta), rng)  # the arm moves; the cameras see the hand
    seen = np.isfinite(x_obs).all(axis=1)
    theta_net, trace = method.net_.forward(x_obs[seen])
    method.step(trace, theta_net - theta[seen], lr)  # minimise |theta - N(x)|^2 / 2


def averaged_branches_error(plant: Workcell, targets: np.ndarray) -> float:
    """Mean positioning error (mm) of the arm at the average of the elbow-up and elbow-down
    solutions (in front, for arm3): what least squares learns from both branches."""
    sols, _ = plant.arm.ik(targets)  # joint limits aside: this is geometry, not a posture to use
    up, down = plant.arm.BRANCHES["elbow-up"][0], plant.arm.BRANCHES["elbow-down"][0]
    both = ~np.isnan(sols[:, up]).any(axis=1)
    mean = np.angle(np.exp(1j * sols[both, up]) + np.exp(1j * sols[both, down]))  # circular mean
    return float(1000.0 * np.mean(np.linalg.norm(plant.hand(mean) - targets[both], axis=1)))
