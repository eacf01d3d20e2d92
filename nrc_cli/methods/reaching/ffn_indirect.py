"""``ffn-indirect``: indirect learning (Psaltis, Sideris & Yamamura 1988; section 8.1.1,
figure 8.2).

A target x is fed into the network, which gives theta; the arm moves there and the cameras see
the hand at x'. x' is fed into the network again, giving theta', and the network is trained on
eps_1 = theta - theta' (the first pass is the controller, the second the learner: theta is
the target for N(x')). "However, minimisation of eps_1 does not guarantee minimisation of the
overall error eps = x - x'": any N that maps every x onto one theta_0 has eps_1 = 0 (x' is always
P(theta_0), and N(x') = theta_0), and so has any N whose outputs lie on a curve through joint
space that it inverts correctly along the curve's image. A network whose outputs start
(nearly) constant - small ``init_gain`` - sees only x' near one point and stays there or grows
along a curve; one whose outputs start spread over the joint box sees x' all over the region and
learns the inverse. ``collapse_spread_ratio`` (smallest principal spread of the outputs over that
of the true inverse) tells the two apart.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from nrc_cli.methods.reaching.ffn_base import FFNConfig, FFNMethod
from nrc_cli.plants.arms.workcell import Workcell


class FFNIndirectConfig(FFNConfig):
    """Indirect learning: train N(x') towards theta, where x' is where N(x) = theta took the hand."""

    kind: Literal["ffn-indirect"]


class FFNIndirect(FFNMethod):
    name = "ffn-indirect"
    config_model = FFNIndirectConfig
    summary = "indirect learning: train N(x') towards theta = N(x); can collapse onto a point or a curve"
    reference = "ch. 8.1.1 Approach 1, fig. 8.2; Psaltis, Sideris & Yamamura 1988"
    default_trials = 200_000

    def learn(self, plant: Workcell, rng: np.random.Generator, n: int, lr: float) -> None:
        x_obs = plant.look(plant.targets(n, rng), rng)  # a target, seen by the cameras
        x_obs = x_obs[np.isfinite(x_obs).all(axis=1)]
        theta = self.net_(x_obs)  # forward step: theta = N(x)
        x_hand = plant.look(plant.act(theta), rng)  # the arm moves: x'
        seen = np.isfinite(x_hand).all(axis=1)
        theta_prime, trace = self.net_.forward(x_hand[seen])  # theta' = N(x')
        self.step(trace, theta_prime - theta[seen], lr)  # minimise |eps_1|^2 / 2, eps_1 = theta - theta'
