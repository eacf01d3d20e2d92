"""``ffn-specialised``: specialised learning (Psaltis, Sideris & Yamamura 1988; section 8.1.1,
figure 8.3).

The goal is to minimise the error at the plant's output, eps = x - x'. Targets x from the
operating region go into the network N, which gives theta; the arm moves there and the
cameras see the hand at x'. The error is back-propagated through the plant, treated as one more
and unmodifiable layer: with the Jacobian J_ij = dP_i/dtheta_j (eq. 8.5) the deltas at N's
output are delta_j = sum_i delta_i J_ij with delta_i = x_i - x'_i, and from there eq. 4.14
carries them back through N.

The Jacobian is the factory model's analytic one, or measured from the plant itself by moving
each joint a little (eq. 8.6): J[:, j] = (P(theta + h e_j) - P(theta)) / h, which costs ``dof``
extra plant calls per sample. (The book prints the step as h*theta_j*e_j over h, a relative
step divided by an absolute one; nrc uses the absolute step h, in rad.) The measured Jacobian
keeps up with a changed arm; the model's does not, but the error it multiplies is real.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.bounds import MAX_SETTING
from nrc_cli.methods.reaching.ffn_base import FFNConfig, FFNMethod
from nrc_cli.plants.arms.workcell import Workcell


class FFNSpecialisedConfig(FFNConfig):
    """Specialised learning: back-propagate the positioning error through the plant."""

    kind: Literal["ffn-specialised"]
    jacobian: Literal["analytic", "finite-difference"] = Field(
        "analytic", description="The plant Jacobian: the factory model's, or measured by moving the arm (eq. 8.6)."
    )
    h: PositiveFloat = Field(1e-4, le=MAX_SETTING, description="Finite-difference step, rad.")
    through: Literal["transpose", "damped-inverse"] = Field(
        "transpose",
        description="How eps crosses the plant layer: J^T eps (the gradient, as the book), or the damped "
        "least-squares joint correction J^T (J J^T + damping^2 I)^-1 eps.",
    )
    damping: PositiveFloat = Field(0.01, le=MAX_SETTING, description="Damping of the damped inverse, m.")
    max_step: PositiveFloat = Field(
        0.05,
        le=MAX_SETTING,
        description="damped-inverse: the largest joint correction sent back per sample (2-norm), rad; it bounds "
        "what an unreachable target (for which no correction removes eps) can ask of the network.",
    )


class FFNSpecialised(FFNMethod):
    name = "ffn-specialised"
    config_model = FFNSpecialisedConfig
    summary = "specialised learning: back-propagate x - x' through the plant Jacobian (analytic or measured)"
    reference = "ch. 8.1.1 Approach 1, fig. 8.3, eqs. 8.5-8.6; Psaltis, Sideris & Yamamura 1988"

    def calls_per_sample(self, plant: Workcell) -> int:
        return 1 + (plant.arm.dof if self.config.jacobian == "finite-difference" else 0)

    def learn(self, plant: Workcell, rng: np.random.Generator, n: int, lr: float) -> None:
        specialised_step(self, plant, rng, n, lr)


def specialised_step(method: FFNMethod, plant: Workcell, rng: np.random.Generator, n: int, lr: float) -> None:
    """One update of specialised learning from n targets (figure 8.3)."""
    cfg = method.config
    x = plant.targets(n, rng)
    x_obs = plant.look(x, rng)  # where the cameras see the target
    seen = np.isfinite(x_obs).all(axis=1)
    x_obs = x_obs[seen]
    theta, trace = method.net_.forward(x_obs)  # theta = N(x)
    x_hand = plant.look(plant.act(theta), rng)  # the arm moves; the cameras see the hand: x'
    eps = x_obs - x_hand  # eps = x - x'
    if cfg.jacobian == "analytic":
        J = method.model_.jacobian(theta)  # eq. 8.5 on the factory model
    else:
        J = measured_jacobian(plant, rng, theta, x_hand, cfg.h)
    ok = np.isfinite(eps).all(axis=1) & np.isfinite(J).all(axis=(1, 2))
    dL_dtheta = np.zeros_like(theta)
    dL_dtheta[ok] = error_through_plant(J[ok], eps[ok], cfg.through, cfg.damping, cfg.max_step)
    method.step(trace, dL_dtheta, lr)


def error_through_plant(
    J: np.ndarray, eps: np.ndarray, through: str, damping: float, max_step: float = np.inf
) -> np.ndarray:
    """dL/dtheta at the plant's input for the error eps at its output, (N, dof).

    ``transpose``: the book's rule, the plant as one more layer of the network: with
    L = |eps|^2 / 2, dL/dtheta_j = -sum_i eps_i J_ij (eq. 8.5 in eq. 4.14's delta rule).
    ``damped-inverse``: nrc's variant: send back the joint correction that would remove eps,
    -J^T (J J^T + damping^2 I)^-1 eps (damped least squares, as ``dls-ik``). It is no longer
    the gradient of |eps|^2 but of |theta - (theta + delta_theta)|^2 / 2 for the corrective move
    delta_theta; it weighs the workspace evenly where J^T eps is weak (near the base, where a
    joint turn moves the hand little). Near a singularity the damping bounds it by
    |eps| / (2 damping), which for a target the arm cannot reach (inside its inner radius, where it
    folds up singular) is several radians: the network is pushed to the corner of its joint box
    and its tanh outputs saturate for good. So each sample's correction is also clipped to
    ``max_step`` rad (as dls-ik clips its steps); for a reachable target near the end of
    learning it is far below that.
    """
    if through == "transpose":
        return -np.einsum("nij,ni->nj", J, eps)
    A = J @ np.swapaxes(J, 1, 2) + damping**2 * np.eye(J.shape[1])
    step = np.einsum("nij,ni->nj", J, np.linalg.solve(A, eps[..., None])[..., 0])
    norm = np.linalg.norm(step, axis=1, keepdims=True)
    return -step * np.minimum(1.0, max_step / np.maximum(norm, 1e-300))


def measured_jacobian(
    plant: Workcell, rng: np.random.Generator, theta: np.ndarray, x_hand: np.ndarray, h: float
) -> np.ndarray:
    """eq. 8.6: move each joint by h from theta and look where the hand goes; dof plant calls
    per posture. Returns (N, dim, dof)."""
    n, dof = theta.shape
    J = np.empty((n, x_hand.shape[1], dof))
    for j in range(dof):
        nudged = theta.copy()
        nudged[:, j] += h
        J[:, :, j] = (plant.look(plant.act(nudged), rng) - x_hand) / h
    return J
