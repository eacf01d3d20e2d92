"""``dls-ik``: damped-least-squares (Levenberg-Marquardt) iterative inverse kinematics.

The classical numerical answer to the inverse-kinematics problem of the chapter's
introduction when no closed form is at hand (any planar arm, any arm with a changed model).
From a start posture theta, with e = x_target - P(theta) and the Jacobian J of eq. 8.5, each
iteration takes the damped Gauss-Newton step

    delta_theta = J^T (J J^T + lambda^2 I)^-1 e,

accepted only if it lowers |e|. The damping lambda (in metres, like e) is halved after an
accepted step and quadrupled after a rejected one, so the step tends to Newton's far from a
singularity and to a short gradient step near one. Joints with a full turn of range wrap;
others are clipped to their limits. Targets that have not converged after ``max_iter``
iterations (or whose damping exploded, a local minimum) restart from a random posture, up to
``restarts`` times. A target that never converges is reported unsolved and the arm is not
sent anywhere: an unreachable target never gets a wrong posture.

All targets are solved together, each with its own lambda; converged ones drop out.
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.arrays import project_into_limits
from nrc_cli.bounds import MAX_SETTING
from nrc_cli.methods.base import Evaluation, Progress
from nrc_cli.methods.reaching.base import POSITIONING_METRICS, IKMethod, drawn_arms, positioning_metrics
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.registry import Config

LAMBDA_MIN, LAMBDA_STALL = 1e-9, 1e3


class DLSIKConfig(Config):
    """Levenberg-Marquardt iterative IK on the nominal model, vectorised over targets."""

    kind: Literal["dls-ik"]
    damping: PositiveFloat = Field(0.01, le=MAX_SETTING, description="Initial damping lambda, m (adapted per target).")
    tol_mm: PositiveFloat = Field(
        1e-3, le=MAX_SETTING, description="Converged when the model's residual |e| is below this, mm."
    )
    max_iter: int = Field(100, ge=1, le=100_000, description="Iterations per attempt.")
    restarts: int = Field(5, ge=0, le=1000, description="Random restarts for targets not converged.")
    start: Literal["home", "random"] = Field(
        "home", description="First start posture: the arm's bent home posture, or random within limits."
    )
    max_step: PositiveFloat = Field(0.5, le=MAX_SETTING, description="Largest joint step per iteration (2-norm), rad.")
    tolerance_mm: PositiveFloat = Field(
        1.0, le=MAX_SETTING, description="A target counts as reached within this distance, mm."
    )


class DLSIK(IKMethod):
    name = "dls-ik"
    config_model = DLSIKConfig
    summary = "damped-least-squares (Levenberg-Marquardt) iterative IK with random restarts"
    reference = "ch. 8 introduction (inverse kinematics), eq. 8.5; Wampler 1986, Nakamura & Hanafusa 1986"
    metrics = (*POSITIONING_METRICS, "iterations_mean", "iterations_max")
    seeded = "targets, sensor noise, restart postures"

    def fit(self, plant: Workcell, rng: np.random.Generator, trials: int, progress: Progress | None = None) -> DLSIK:
        """Nothing to learn: take the factory model of the arm."""
        self.model_ = plant.arm.copy()
        return self

    # -- the solver ------------------------------------------------------------------------------
    def _project(self, q: np.ndarray) -> np.ndarray:
        return project_into_limits(q, self.model_.lower, self.model_.upper)

    def solve(
        self, x: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Postures for targets x (N, dim): (q (N, dof), converged (N,), iterations (N,), curve),
        the curve the fraction converged and the median residual after each iteration (counted
        over all attempts).
        """
        model, cfg = self.model_, self.config
        n, tol = len(x), cfg.tol_mm / 1000.0
        start = np.broadcast_to(model.home(), (n, model.dof)) if cfg.start == "home" else model.sample_joints(n, rng)
        q = np.array(start, dtype=float)
        err = x - model.fk(q)
        res = np.linalg.norm(err, axis=1)
        iterations = np.zeros(n, dtype=int)
        converged = res < tol
        seen = np.isfinite(x).all(axis=1)  # a target the sensor did not see is not attempted
        curve_conv, curve_res = [], []
        eye = np.eye(model.dim)
        for attempt in range(cfg.restarts + 1):
            if attempt > 0:  # restart every target still unsolved from a random posture
                todo = np.flatnonzero(~converged & seen)
                if todo.size == 0:
                    break
                q[todo] = model.sample_joints(todo.size, rng)
                err[todo] = x[todo] - model.fk(q[todo])
                res[todo] = np.linalg.norm(err[todo], axis=1)
            lam = np.full(n, cfg.damping)
            for _ in range(cfg.max_iter):
                active = np.flatnonzero(~converged & seen & (lam < LAMBDA_STALL))
                if active.size == 0:
                    break
                J = model.jacobian(q[active])
                Jt = np.swapaxes(J, 1, 2)
                A = J @ Jt + (lam[active] ** 2)[:, None, None] * eye
                dq = (Jt @ np.linalg.solve(A, err[active][..., None]))[..., 0]
                norm = np.linalg.norm(dq, axis=1)
                dq *= np.minimum(1.0, cfg.max_step / np.maximum(norm, 1e-300))[:, None]
                q_new = self._project(q[active] + dq)
                err_new = x[active] - model.fk(q_new)
                res_new = np.linalg.norm(err_new, axis=1)
                better = res_new < res[active]
                take = active[better]
                q[take], err[take], res[take] = q_new[better], err_new[better], res_new[better]
                lam[active] = np.where(better, np.maximum(lam[active] * 0.5, LAMBDA_MIN), lam[active] * 4.0)
                iterations[active] += 1
                converged[active] = res[active] < tol
                curve_conv.append(converged.mean())
                curve_res.append(np.median(res) * 1000.0)
        curve = {
            "iteration": np.arange(1, len(curve_conv) + 1),
            "converged_fraction": np.asarray(curve_conv),
            "residual_median_mm": np.asarray(curve_res),
        }
        return q, converged, iterations, curve

    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        targets = plant.targets(n, rng)
        x_hat = plant.sensor.locate(plant.sensor.observe(targets, rng))
        start = time.perf_counter()
        q, converged, iterations, curve = self.solve(x_hat, rng)
        elapsed = time.perf_counter() - start
        reached = np.full_like(targets, np.nan)
        reached[converged] = plant.act(q[converged])
        q[~converged] = np.nan
        arrays = {
            "targets": targets,
            "estimated_targets": x_hat,
            "postures": q,
            "reached": reached,
            "iterations": iterations,
            "arms": drawn_arms(plant, q),
        }
        timings = {"solves_per_s": n / elapsed if elapsed > 0 else float("inf"), "us_per_solve": 1e6 * elapsed / n}
        metrics = positioning_metrics(plant, targets, reached, self.config.tolerance_mm)
        solved = iterations[converged]
        metrics["iterations_mean"] = float(solved.mean()) if solved.size else float("nan")
        metrics["iterations_max"] = float(solved.max()) if solved.size else float("nan")
        return Evaluation(metrics, history=curve, arrays=arrays, timings=timings)
