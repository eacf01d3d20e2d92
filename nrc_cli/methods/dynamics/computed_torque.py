"""Computed-torque control, the classical model-based baseline (Craig 1989, ch. 10), with a model
M^, h^ of the arm (h = c + g + B qd), in one of two forms:

- ``classic``: tau = M^(theta) (theta_d'' + K_p e + K_v e') + h^(theta, theta'); with an exact
  model every joint's error obeys e'' + K_v e' + K_p e = 0, so the gains act as accelerations
  (1/s^2, 1/s) and the loop is as stiff as M^ times them. The feedback part is M^ (K_p e + K_v e').
- ``feedforward``: tau = M^(theta_d) theta_d'' + h^(theta_d, theta_d') + K_p e + K_v e': the
  model's inverse dynamics of the desired trajectory plus the same PD loop as figure 8.5, i.e.
  feedback-error learning's structure with the neurons replaced by the model (what the neurons
  converge to when the model is exact). The feedback part is the PD torque.

``model_error`` puts the model's parameters that far off: each grouped parameter of the closed
form times 1 +/- model_error, the signs drawn from the seed, as a model identified once and then
worn away from would be."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from nrc_cli.methods.base import Evaluation
from nrc_cli.methods.dynamics.pd_feedback import steady_and_tests
from nrc_cli.methods.dynamics.tracking_base import Controller, Step, TrackingConfig, TrackingMethod
from nrc_cli.plants.arms.arm3_dynamics import DynamicWorkcell, Lumped, bias_entries, mass_entries, torques

#: The grouped parameters a model can get wrong (not the upper-arm length or gravity).
MODEL_PARAMETERS = tuple(name for name in Lumped._fields if name not in ("l2", "g"))


class ComputedTorqueConfig(TrackingConfig):
    """Computed-torque control with an exact or a deliberately wrong model."""

    kind: Literal["computed-torque"]
    model_error: float = Field(
        0.0, ge=0, lt=1, description="Relative error of every model parameter (0.2: each 20% too high or too low)."
    )
    form: Literal["classic", "feedforward"] = Field(
        "classic",
        description="classic: M^(theta)(theta_d'' + K_p e + K_v e') + h^ (gains as accelerations); feedforward: "
        "the model's inverse dynamics of theta_d plus the PD torque (the gains as in figure 8.5).",
    )


class ComputedTorque(TrackingMethod, Controller):
    name = "computed-torque"
    config_model = ComputedTorqueConfig
    summary = "computed-torque control with the exact model or one whose parameters are off"
    reference = "ch. 8 introduction (dynamics); Craig 1989, ch. 10"
    seeded = f"the signs of the model's errors; {TrackingMethod.seeded}"

    @classmethod
    def draws_more(cls, config) -> bool:
        return config.model_error != 0  # the signs of the model's errors

    def fit(self, plant: DynamicWorkcell, rng: np.random.Generator, trials: int, progress=None) -> ComputedTorque:
        p = plant.dyn.p
        signs = rng.choice([-1.0, 1.0], size=len(MODEL_PARAMETERS))
        e = self.config.model_error
        self.model_ = p._replace(
            **{n: getattr(p, n) * (1 + e * s) for n, s in zip(MODEL_PARAMETERS, signs, strict=True)}
        )
        return self

    def chunk(self, Qd: np.ndarray, Vd: np.ndarray, Ad: np.ndarray) -> Step:
        if self.config.form == "feedforward":
            T = torques(self.model_, Qd, Vd, Ad).tolist()

            def feedforward(i, q1, q2, q3, v1, v2, v3, f1, f2, f3):
                a, b, c = T[i]
                return a + f1, b + f2, c + f3, f1, f2, f3

            return feedforward
        A1, A2, A3 = Ad.T.tolist()
        p = self.model_
        sin, cos = math.sin, math.cos

        def step(i, q1, q2, q3, v1, v2, v3, f1, f2, f3):
            s2, c2, s3, c3 = sin(q2), cos(q2), sin(q3), cos(q3)
            s23, c23 = s2 * c3 + c2 * s3, c2 * c3 - s2 * s3
            m11, m12, m13, m22, m23, m33 = mass_entries(p, s2, c2, s3, c3, s23, c23)
            h1, h2, h3 = bias_entries(p, s2, c2, s3, c3, s23, c23, v1, v2, v3)
            b1 = m11 * f1 + m12 * f2 + m13 * f3
            b2 = m12 * f1 + m22 * f2 + m23 * f3
            b3 = m13 * f1 + m23 * f2 + m33 * f3
            a1, a2, a3 = A1[i], A2[i], A3[i]
            t1 = m11 * a1 + m12 * a2 + m13 * a3 + b1 + h1
            t2 = m12 * a1 + m22 * a2 + m23 * a3 + b2 + h2
            t3 = m13 * a1 + m23 * a2 + m33 * a3 + b3 + h3
            return t1, t2, t3, b1, b2, b3

        return step

    def evaluate(self, plant: DynamicWorkcell, rng: np.random.Generator, n: int) -> Evaluation:
        return Evaluation(steady_and_tests(plant, self, self.config, rng))
