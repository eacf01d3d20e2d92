"""The feedback loop alone (figure 8.5 without the neurons): T = T_f = K_p e + K_v e_dot.

The baseline every dynamic controller is measured against: with the book's gains the arm
follows, but lags, sags under gravity and overshoots, because the loop only pushes once an
error exists."""

from __future__ import annotations

from typing import Literal

import numpy as np

from nrc_cli.methods.base import Evaluation
from nrc_cli.methods.dynamics.tracking_base import (
    Controller,
    PDOnly,
    TrackingConfig,
    TrackingMethod,
    frozen_tests,
    test_trajectories,
    track,
)
from nrc_cli.plants.arms.arm3_dynamics import DynamicWorkcell


class PDFeedbackConfig(TrackingConfig):
    """PD feedback alone, with the book's gains by default."""

    kind: Literal["pd-feedback"]


def steady_and_tests(
    plant: DynamicWorkcell, controller: Controller, config: TrackingConfig, rng: np.random.Generator
) -> dict[str, float]:
    """A controller that does not learn: its 'online' metrics are over ``window_s`` seconds of
    the training trajectory after a first second, then the frozen tests (built first, so their
    moves are those of any other method run with the same seed)."""
    tests = test_trajectories(config, rng)
    seconds = config.window_s + 1
    run = track(plant, config.trajectory.build(seconds, rng), seconds, controller, config)
    return run.window(1, seconds) | frozen_tests(plant, controller, config, tests)


class PDFeedback(TrackingMethod):
    name = "pd-feedback"
    config_model = PDFeedbackConfig
    summary = "the PD feedback loop of fig. 8.5 alone (the book's gains), no feedforward"
    reference = "ch. 8.2, fig. 8.5; Kawato, Furukawa & Suzuki 1987"

    def fit(self, plant: DynamicWorkcell, rng: np.random.Generator, trials: int, progress=None) -> PDFeedback:
        return self

    def evaluate(self, plant: DynamicWorkcell, rng: np.random.Generator, n: int) -> Evaluation:
        return Evaluation(steady_and_tests(plant, PDOnly(), self.config, rng))
