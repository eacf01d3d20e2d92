"""``ffn-hybrid``: general learning first, then specialised (Psaltis, Sideris & Yamamura 1988).

Psaltis et al. suggest combining the two: general learning cheaply puts the network near the
inverse over the region, and specialised learning then refines it where it matters, on the
positioning error itself. The switch is where it can go wrong: specialised gradients are of
another kind and scale, and an optimiser carrying general learning's momentum and step sizes
can throw away what general learning found. So at the switch the optimiser starts afresh, its
rate (``switch_lr``) ramped up from zero over ``warmup`` plant calls again and then decaying
over the rest of the budget. General learning pays off early: at 100,000 plant calls the hybrid
is ahead of specialised learning alone (see the suite), at 500,000 it is not.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.bounds import MAX_SETTING
from nrc_cli.methods.base import Progress
from nrc_cli.methods.reaching.ffn_general import Sampling, general_step, sample_box
from nrc_cli.methods.reaching.ffn_specialised import FFNSpecialised, FFNSpecialisedConfig
from nrc_cli.nets import make_optimizer
from nrc_cli.plants.arms.workcell import Workcell


class FFNHybridConfig(FFNSpecialisedConfig, Sampling):
    """General learning for a share of the budget, then specialised learning."""

    kind: Literal["ffn-hybrid"]
    general_share: float = Field(0.1, gt=0, lt=1, description="Share of the plant calls spent on general learning.")
    switch_lr: PositiveFloat = Field(
        5e-3, le=MAX_SETTING, description="Learning rate specialised learning starts from."
    )


class FFNHybrid(FFNSpecialised):
    name = "ffn-hybrid"
    config_model = FFNHybridConfig
    summary = "general learning first, then specialised, with a fresh optimiser warming up at the switch"
    reference = "ch. 8.1.1 Approach 1; Psaltis, Sideris & Yamamura 1988"

    """Specialised learning (its ``learn`` and plant-call cost) after a general-learning start."""

    def fit(
        self, plant: Workcell, rng: np.random.Generator, trials: int, progress: Progress | None = None
    ) -> FFNHybrid:
        cfg = self.config
        self.setup(plant, rng, trials)
        self.sample_box_ = sample_box(self, plant)
        switch = int(cfg.general_share * trials)
        # 1. general learning on postures of the user's choosing
        self.train(
            plant,
            rng,
            switch,
            progress,
            learn=lambda p, r, n, lr: general_step(self, p, r, n, lr),
            schedule=lambda calls: self.lr_at(calls, 0, switch),
            per_sample=1,
        )
        # 2. specialised learning, with a fresh optimiser warming up from zero
        self.optimizer_ = make_optimizer(cfg.optimizer, self.net_.params, cfg.momentum)
        self.switch_ = plant.moves

        self.train(
            plant,
            rng,
            trials,
            progress,
            schedule=lambda calls: self.lr_at(calls, self.switch_, trials, cfg.switch_lr),
        )
        return self
