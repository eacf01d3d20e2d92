"""``analytic-ik``: the "fictitious perfect controller" R of eq. 8.2, made real.

Section 8.1 lists what an accurate robot does without learning: (1) determine the target's
coordinates from fixed cameras and a predetermined coordinate transformation, (2) with the
manufacturer's model of the arm compute the joint angles (closed-form inverse kinematics),
(3) move. This is that controller, theta_0 = R(x_target), and the baseline every learning
method is measured against on the same plant.

It keeps the model it was given at ``fit`` (the factory model): if the arm or the cameras
later drift, R does not notice, which is the chapter's reason to learn at all.
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.bounds import MAX_SETTING
from nrc_cli.methods.base import Evaluation, Progress
from nrc_cli.methods.reaching.base import (
    POSITIONING_METRICS,
    IKMethod,
    drawn_arms,
    needs_closed_form,
    positioning_metrics,
)
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.registry import Config


class AnalyticIKConfig(Config):
    """Closed-form inverse kinematics on the nominal model, targets seen by the plant's sensor."""

    kind: Literal["analytic-ik"]
    branch: Literal["first-valid", "elbow-up", "elbow-down"] = Field(
        "first-valid",
        description="Which solution to move to: the first valid one in the plant's order "
        "(elbow up before elbow down, front before back), or only the given elbow branch.",
    )
    tolerance_mm: PositiveFloat = Field(
        1.0, le=MAX_SETTING, description="A target counts as reached within this distance, mm."
    )


def choose_solution(solutions: np.ndarray, valid: np.ndarray, allowed: tuple[int, ...] | None) -> np.ndarray:
    """One posture per target from the IK solutions: the first valid allowed one, else NaN.

    solutions (N, k, dof), valid (N, k) -> (N, dof); ``allowed`` restricts and orders the
    solution indices (None: all, in the plant's order).
    """
    order = np.arange(valid.shape[1]) if allowed is None else np.asarray(allowed)
    ok = valid[:, order]
    first = np.argmax(ok, axis=1)
    q = solutions[np.arange(len(solutions)), order[first]].copy()
    q[~ok.any(axis=1)] = np.nan
    return q


class AnalyticIK(IKMethod):
    name = "analytic-ik"
    config_model = AnalyticIKConfig
    summary = "the perfect controller R: locate the target, closed-form IK on the factory model, move"
    reference = "ch. 8.1, eq. 8.2; Craig 1989"
    metrics = (*POSITIONING_METRICS, "target_est_err_mean_mm")
    check = staticmethod(needs_closed_form)

    def fit(
        self, plant: Workcell, rng: np.random.Generator, trials: int, progress: Progress | None = None
    ) -> AnalyticIK:
        """Nothing to learn: take the factory model of the arm (a copy, so later drift of the
        real arm does not reach it)."""
        self.model_ = plant.arm.copy()
        return self

    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        targets = plant.targets(n, rng)
        observed = plant.sensor.observe(targets, rng)  # step 1: the cameras look ...
        start = time.perf_counter()
        x_hat = plant.sensor.locate(observed)  # ... and the fixed transformation locates
        solutions, valid = self.model_.ik(x_hat)  # step 2: closed-form IK on the model
        allowed = None if self.config.branch == "first-valid" else self.model_.BRANCHES[self.config.branch]
        q = choose_solution(solutions, valid, allowed)
        elapsed = time.perf_counter() - start
        moved = ~np.isnan(q).any(axis=1)
        reached = np.full_like(targets, np.nan)
        reached[moved] = plant.act(q[moved])  # step 3: move, and see where the hand went
        arrays = {
            "targets": targets,
            "estimated_targets": x_hat,
            "postures": q,
            "reached": reached,
            "arms": drawn_arms(plant, q),
        }
        metrics = positioning_metrics(plant, targets, reached, self.config.tolerance_mm)
        metrics["target_est_err_mean_mm"] = float(1000.0 * np.mean(np.linalg.norm(x_hat - targets, axis=1)))
        return Evaluation(
            metrics, arrays=arrays, timings={"solves_per_s": n / elapsed if elapsed > 0 else float("inf")}
        )
