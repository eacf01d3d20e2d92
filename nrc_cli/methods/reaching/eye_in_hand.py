"""``ffn-eye-in-hand``: the real-time learning controller of van der Smagt & Kröse (1991),
section 8.1.1.

One step towards the target, as the book lists it:

1. measure the distance from the current position to the target in the camera domain, x;
2. feed x with the robot's state theta to the network, which gives a joint displacement
   delta_theta;
3. send delta_theta to the manipulator;
4. measure the distance again, x';
5. compute the move made in the visual domain, x - R x', with R the rotation of the second
   camera image with respect to the first;
6. teach the pair ((x - R x', theta), delta_theta).

Online, from the robot's own moves, with no teacher. What a faithful implementation has to get
right, and the choices made here:

- The pair taught is the move actually made, x - R x', not x: the network learns which joint
  displacement produces which visual displacement, which is true whatever delta_theta was.
  (Teaching (x, theta) -> delta_theta would only teach it its own guesses.) The move actually
  made includes the exploration noise below.
- ``features: camera`` (default) measures x as the sphere's position in the camera frame,
  computed from centroid and apparent size with the known radius (Z = f rho / r), less the goal
  depth; it is then linear in the camera's displacement. ``features: raw`` uses
  (u - c_u, v - c_v, r - r_goal) as the book's 6-input pair would on raw image features, where
  depth enters only through the size and the same displacement looks different at every depth.
- A network that starts at zero never moves, and one that never moves learns nothing: early
  moves get an exploration perturbation of ``explore`` rad, annealed with time constant
  ``explore_trials`` trials.
- A network whose output at x = 0 is not zero dithers near the goal: with ``odd`` the output is
  M(x, theta) - M(-x, theta), odd in the visual displacement and exactly zero at the goal.
- Adapting to a changed sensor needs forgetting: the pairs live in a bounded replay buffer
  (``buffer``), oldest out first; each new pair is followed by ``updates`` minibatch steps on it.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.bounds import MAX_SETTING
from nrc_cli.methods.base import Evaluation, collapse_reason
from nrc_cli.methods.reaching.eye_in_hand_base import EyeInHandMethod, Outcome, TrialConfig
from nrc_cli.methods.reaching.ffn_base import Width
from nrc_cli.nets import MLP, Adam
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.sensors.hand_camera import axis_rotation


class EyeInHandConfig(TrialConfig):
    """The learning eye-in-hand controller."""

    kind: Literal["ffn-eye-in-hand"]
    features: Literal["camera", "raw"] = Field(
        "camera", description="What x is: camera-frame position, or raw image features."
    )
    hidden: list[Width] = Field([32], min_length=1, max_length=10, description="Hidden layer widths.")
    odd: bool = Field(True, description="Make the output odd in x (zero at the goal).")
    lr: PositiveFloat = Field(
        0.01, le=MAX_SETTING, description="Adam learning rate (constant: it never stops learning)."
    )
    buffer: int = Field(200, ge=1, le=1_000_000, description="Replay buffer size in pairs (forgetting: oldest out).")
    updates: int = Field(64, ge=1, le=10_000, description="Minibatch updates after each new pair.")
    batch: int = Field(32, ge=1, le=100_000, description="Minibatch size.")
    explore: float = Field(
        0.01, ge=0, le=MAX_SETTING, description="Initial exploration noise on each joint's move, rad."
    )
    explore_trials: PositiveFloat = Field(
        5.0, le=MAX_SETTING, description="Time constant of the exploration's decay, trials."
    )
    max_move: PositiveFloat = Field(
        0.3, le=MAX_SETTING, description="Largest joint move per step, rad (the net's output range)."
    )
    freeze_at: int | None = Field(
        None, ge=0, le=10**9, description="Stop learning after this many trials (a frozen copy)."
    )


class EyeInHand(EyeInHandMethod):
    name = "ffn-eye-in-hand"
    config_model = EyeInHandConfig
    summary = "eye-in-hand learner: teach ((x - R x', theta), delta_theta) from its own moves, online"
    reference = "ch. 8.1.1 (six steps); van der Smagt & Kröse 1991"
    metrics = (*EyeInHandMethod.metrics, "saturated_fraction")
    learns = True
    seeded = "objects, start postures, pixel noise, initial weights, exploration, replay minibatches"

    def setup(self, plant: Workcell, rng: np.random.Generator) -> None:
        cfg, cam = self.config, plant.sensor
        if cfg.features == "camera":
            scale = np.array([0.3, 0.3, 0.3])
        else:
            scale = np.array([cam.width_px / 2, cam.height_px / 2, cam.goal_radius_px])
        arm = plant.arm
        self.net_ = MLP(
            [6, *cfg.hidden, 3],
            rng,
            hidden="tanh",
            output="linear",
            in_range=(np.concatenate([-scale, arm.lower]), np.concatenate([scale, arm.upper])),
            out_range=(np.full(3, -cfg.max_move), np.full(3, cfg.max_move)),
        )
        self.optimizer_ = Adam(self.net_.params)
        self.inputs_ = np.zeros((cfg.buffer, 6))
        self.moves_ = np.zeros((cfg.buffer, 3))
        self.stored_ = 0

    # -- the network ---------------------------------------------------------------------------
    def controller(self, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """delta_theta = N(x, theta) for rows of x (N, 3) and theta (N, 3)."""
        a = np.concatenate([x, theta], axis=1)
        if not self.config.odd:
            return self.net_(a)
        b = np.concatenate([-x, theta], axis=1)
        return self.net_(a) - self.net_(b)

    def teach(self, rng: np.random.Generator) -> None:
        """``updates`` Adam steps on minibatches from the replay buffer."""
        n = min(self.stored_, self.config.buffer)
        for _ in range(self.config.updates):
            idx = rng.integers(0, n, size=min(n, self.config.batch))
            a, target = self.inputs_[idx], self.moves_[idx]
            if self.config.odd:
                b = a.copy()
                b[:, :3] *= -1.0
                ya, ta = self.net_.forward(a)
                yb, tb = self.net_.forward(b)
                g = (ya - yb - target) / len(idx)
                grad_a = self.net_.backward(ta, g)[0][0].copy()
                grad = grad_a - self.net_.backward(tb, g)[0][0]
            else:
                y, tr = self.net_.forward(a)
                grad = self.net_.backward(tr, (y - target) / len(idx))[0][0]
            self.optimizer_.step([grad], self.config.lr)

    def measure(self, cam, s: np.ndarray) -> np.ndarray:
        """x: where the target is relative to the goal, in the camera domain (step 1 / 4)."""
        if self.config.features == "camera":
            return cam.camera_coordinates(s) - np.array([0.0, 0.0, cam.goal_depth])
        return np.array([s[0] - cam.centre[0], s[1] - cam.centre[1], s[2] - cam.goal_radius_px])

    # -- one reach: the six steps, repeated --------------------------------------------------------
    def reach(
        self, plant: Workcell, obj: np.ndarray, theta: np.ndarray, rng: np.random.Generator, trial: int
    ) -> Outcome:
        cfg, cam = self.config, plant.sensor
        learning = cfg.freeze_at is None or trial <= cfg.freeze_at
        sigma = cfg.explore * np.exp(-(trial - 1) / cfg.explore_trials) if learning else 0.0
        s = cam.features(theta, plant.hand(theta), obj, rng)
        for step in range(cfg.max_steps):
            if np.isnan(s).any():
                return self.outcome(plant, obj, theta, s, step, False)
            if self.done(cam, s):
                return self.outcome(plant, obj, theta, s, step, True)
            x = self.measure(cam, s)  # 1. measure x
            d_theta = self.controller(x[None], theta[None])[0]  # 2. the network gives delta_theta
            d_theta = np.clip(d_theta + sigma * rng.normal(size=3), -cfg.max_move, cfg.max_move)
            theta_new = theta + d_theta
            hand = plant.act(theta_new)  # 3. send it to the manipulator
            s_new = cam.features(theta_new, hand, obj, rng)  # 4. measure x'
            if learning and np.isfinite(s_new).all():
                x_new = self.measure(cam, s_new)
                moved = x - self.image_rotation(d_theta[0]) @ x_new  # 5. the move made, x - R x'
                self.inputs_[self.stored_ % cfg.buffer] = np.concatenate([moved, theta])  # 6. teach
                self.moves_[self.stored_ % cfg.buffer] = d_theta
                self.stored_ += 1
                self.teach(rng)
            theta, s = theta_new, s_new
        return self.outcome(plant, obj, theta, s, cfg.max_steps, self.seen_and_done(cam, s))

    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        """The trial record's metrics, and whether the network's hidden units have saturated on
        the pairs it was last taught."""
        out = super().evaluate(plant, rng, n)
        taught = self.inputs_[: min(self.stored_, self.config.buffer)]
        out.metrics["saturated_fraction"] = self.net_.saturated_fraction(taught) if len(taught) else 0.0
        out.collapsed = collapse_reason(saturated=out.metrics["saturated_fraction"])
        return out

    @staticmethod
    def image_rotation(d_theta1: float) -> np.ndarray:
        """R: the second image's frame in the first's, for a base turn of d_theta1. A turn of
        the camera by +d about the vertical is a turn by -d about its (downward) optical axis,
        so a fixed point's image coordinates turn by +d; R undoes that. The size (third
        component) is unchanged."""
        return axis_rotation(-d_theta1)
