"""What the feed-forward controllers of Psaltis, Sideris & Yamamura (1988) share.

The controller is a network N: observed target x -> joint angles theta (eq. 8.1 with the hand
not needed as an input, since the arm is commanded in absolute angles). The learning methods
differ only in where their training signal comes from (figures 8.2 and 8.3); the network, the
optimiser, the learning-rate schedule, the budget loop, the wear and tear and the measurements
are here, so that each method's file holds just its learning rule.

Counting. A plant call is one move of the real arm: each training sample costs one, a
finite-difference Jacobian ``dof`` more. The learning curve is measured by the experimenter on
a fixed set of held-out targets with the hand's true position, and does not count: it is how nrc
scores the learner, not something the learner sees.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, PositiveFloat, PositiveInt, model_validator

from nrc_cli.bounds import MAX_SETTING, Radians
from nrc_cli.errors import Diverged, SpecError, Stalled
from nrc_cli.methods.base import Evaluation, Method, Progress, collapse_reason, targets_memory
from nrc_cli.methods.reaching.base import (
    PERTURB_METRICS,
    POSITIONING_METRICS,
    drawn_arms,
    floor_work,
    needs_closed_form,
    positioning_metrics,
    recovery_metrics,
)
from nrc_cli.nets import MLP, make_optimizer
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.registry import Config

#: Updates in a row without a single plant call after which training is stopped as stalled.
STALL_UPDATES = 1000

#: A hidden layer's width: no experiment of the chapter needs more than a few hundred units.
Width = Annotated[int, Field(ge=1, le=4096)]

#: Metrics every feed-forward controller reports.
FFN_METRICS = (
    *POSITIONING_METRICS,
    "plant_calls",
    "elbow_up_fraction",
    "collapse_spread_ratio",
    "saturated_fraction",
    "elbow_bend_ratio",
)


class FFNConfig(Config):
    """Network, optimiser and measurement settings shared by the feed-forward controllers."""

    hidden: list[Width] = Field(
        [64, 64], min_length=1, max_length=10, description="Hidden layer widths (one entry per layer)."
    )
    activation: Literal["tanh", "sigmoid"] = Field("tanh", description="Hidden units' nonlinearity.")
    output: Literal["tanh", "linear"] = Field(
        "tanh", description="Output units: tanh keeps every answer inside the joint box; linear does not."
    )
    branch: Literal["elbow-up", "elbow-down", "free"] = Field(
        "elbow-up",
        description="Elbow branch the joint box holds: its elbow range is cut to that half (free: the whole range).",
    )
    joint_lower: list[Radians] | None = Field(None, description="Joint box the outputs span, rad; default the limits.")
    joint_upper: list[Radians] | None = Field(None, description="Joint box the outputs span, rad; default the limits.")
    init_gain: PositiveFloat = Field(
        1.0, le=MAX_SETTING, description="Scale of the output layer's initial weights (small: near-constant)."
    )
    optimizer: Literal["adam", "sgd"] = Field("adam", description="Adam, or SGD with momentum.")
    lr: PositiveFloat = Field(5e-3, le=MAX_SETTING, description="Initial learning rate.")
    lr_final: PositiveFloat = Field(5e-5, le=MAX_SETTING, description="Learning rate at the end of the budget.")
    decay: Literal["exponential", "cosine"] = Field(
        "exponential", description="How the rate falls from lr to lr_final over the budget."
    )
    warmup: int = Field(
        5000, ge=0, le=10**9, description="Plant calls over which the rate ramps up from 0 at the start."
    )
    momentum: float = Field(0.9, ge=0, lt=1, description="SGD momentum.")
    batch: int = Field(
        8, ge=1, le=100_000, description="Samples (plant moves) per weight update; 1 is online learning."
    )
    average: float = Field(
        0.999,
        ge=0,
        lt=1,
        description="Polyak averaging: the controller measured is an exponential moving average of the "
        "weights with this decay (0: the raw weights). Training moves always use the raw weights.",
    )
    eval_every: PositiveInt | None = Field(
        None, le=10**9, description="Plant calls between learning-curve points; default 1/200 of the budget."
    )
    curve_targets: int = Field(500, ge=1, le=100_000, description="Held-out targets the learning curve is measured on.")
    tolerance_mm: PositiveFloat = Field(
        1.0, le=MAX_SETTING, description="A target counts as reached within this distance, mm."
    )

    @model_validator(mode="after")
    def _box(self) -> FFNConfig:
        if (self.joint_lower is None) != (self.joint_upper is None):
            raise ValueError("give both joint_lower and joint_upper, or neither")
        if self.joint_lower is not None and any(
            a >= b for a, b in zip(self.joint_lower, self.joint_upper, strict=False)
        ):
            raise ValueError("joint_lower must be below joint_upper, joint by joint")
        return self


class FFNMethod(Method):
    """The training loop and the measurements; subclasses define ``learn(plant, rng, n, lr)``:
    one weight update from ``n`` samples, returning the plant calls it made."""

    #: measured from the suite: 2,000,000 plant calls in about 500 s
    trial_s = 250e-6
    target_s = 50e-6

    plants = ("planar-arm", "arm3")
    metrics = FFN_METRICS
    perturb_metrics = PERTURB_METRICS
    learns = True
    budget_unit = "plant calls"
    default_trials = 500_000
    quick_trials = 4_000
    seeded = "targets, initial weights, training samples, sensor noise"
    figures = ("reach", "learning_curve")

    @classmethod
    def work(cls, spec) -> list[tuple[float, str]]:
        return super().work(spec) + floor_work(spec)

    @classmethod
    def check(cls, plant_config, config) -> str | None:
        """Closed-form IK for the measurements, and joint boxes with one value per joint."""
        if why := needs_closed_form(plant_config, config):
            return why
        n = plant_config.dof
        for name in ("joint_lower", "joint_upper", "sample_lower", "sample_upper"):
            value = getattr(config, name, None)
            if value is not None and len(value) != n:
                return f"method.{name}: needs {n} values, one per joint, got {len(value)}"
        return None

    @classmethod
    def memory(cls, spec) -> list[tuple[float, str]]:
        """The held-out evaluation pushes every target through the network at once (each
        layer's activations kept for the trace), and the learning curve keeps a point per
        eval_every."""
        cfg = spec.method
        width = 3 + sum(cfg.hidden) + 3
        every = cfg.eval_every or max(1, spec.budget.trials // 200)
        points = spec.budget.trials // every + 2
        return [
            *targets_memory(spec, 8.0 * (2.2 * width + 60)),
            (cfg.curve_targets * 8.0 * 3 * width, f"method.curve_targets = {cfg.curve_targets:,}"),
            (points * 4 * 40.0, f"a learning curve of {points:,} points (method.eval_every)"),
        ]

    #: Plant calls one training sample costs (the finite-difference Jacobian raises it).
    def calls_per_sample(self, plant: Workcell) -> int:
        return 1

    # -- set-up --------------------------------------------------------------------------------
    def joint_box(self, plant: Workcell) -> tuple[np.ndarray, np.ndarray]:
        """The box the network's outputs span: the configured box or the joint limits, with the
        elbow's range halved to the chosen branch."""
        arm, cfg = plant.arm, self.config
        lo = np.array(arm.lower if cfg.joint_lower is None else cfg.joint_lower, dtype=float)  # lengths: check()
        hi = np.array(arm.upper if cfg.joint_upper is None else cfg.joint_upper, dtype=float)
        e = arm.ELBOW
        if cfg.branch == "elbow-up":
            hi[e] = min(hi[e], 0.0)
        elif cfg.branch == "elbow-down":
            lo[e] = max(lo[e], 0.0)
        if np.any(hi <= lo):
            raise SpecError([f"method.branch: the joint box for {cfg.branch} is empty (lower {lo}, upper {hi})"])
        return lo, hi

    def setup(self, plant: Workcell, rng: np.random.Generator, trials: int) -> None:
        """The network, scaled to the region's targets and the joint box; the optimiser; the
        fixed held-out set of the learning curve."""
        cfg = self.config
        self.model_ = plant.arm.copy()  # the factory model (for an analytic Jacobian)
        self.box_ = self.joint_box(plant)
        sample = plant.targets(4096, rng)
        pad = 0.05 * (sample.max(axis=0) - sample.min(axis=0)) + 1e-6
        self.net_ = MLP(
            [plant.arm.dim, *cfg.hidden, plant.arm.dof],
            rng,
            hidden=cfg.activation,
            output=cfg.output,
            init_gain=cfg.init_gain,
            in_range=(sample.min(axis=0) - pad, sample.max(axis=0) + pad),
            out_range=self.box_,
        )
        self.optimizer_ = make_optimizer(cfg.optimizer, self.net_.params, cfg.momentum)
        self.controller_ = self.net_.copy()  # the averaged weights: what is measured
        self.trials_ = trials
        self.curve_rng_ = np.random.default_rng(rng.integers(2**63))
        self.curve_x_ = plant.targets(cfg.curve_targets, self.curve_rng_)
        self.curve_: dict[str, list[float]] = {
            "plant_calls": [],
            "pos_err_mean_mm": [],
            "pos_err_p95_mm": [],
            "elbow_up_fraction": [],
        }
        self.events_: list[tuple[int, int]] = []  # (curve index just before, just after) each perturbation

    def lr_at(self, calls: int, start: int = 0, end: int | None = None, lr0: float | None = None) -> float:
        """The learning rate after ``calls`` plant calls: a linear ramp from 0 over ``warmup``
        calls from ``start`` (Adam's first steps move every weight by about the full rate at
        once, which can drive tanh units into saturation for good), then a decay (exponential or
        cosine, ``decay``) from ``lr0`` (default ``lr``) to ``lr_final`` at ``end`` (default the
        budget)."""
        cfg = self.config
        lr0 = cfg.lr if lr0 is None else lr0
        end = self.trials_ if end is None else end
        ramp = min(1.0, (calls - start + 1) / max(1, cfg.warmup))
        frac = min(1.0, max(0.0, (calls - start) / max(1, end - start)))
        if cfg.decay == "cosine":
            return ramp * (cfg.lr_final + 0.5 * (lr0 - cfg.lr_final) * (1.0 + np.cos(np.pi * frac)))
        return ramp * lr0 * (cfg.lr_final / lr0) ** frac

    # -- the loop ------------------------------------------------------------------------------
    def fit(
        self, plant: Workcell, rng: np.random.Generator, trials: int, progress: Progress | None = None
    ) -> FFNMethod:
        self.setup(plant, rng, trials)
        self.train(plant, rng, trials, progress)
        return self

    def train(
        self,
        plant: Workcell,
        rng: np.random.Generator,
        until: int,
        progress: Progress | None = None,
        learn=None,
        schedule=None,
        per_sample: int | None = None,
    ) -> None:
        """Learn until ``until`` plant calls have been made, meeting any wear and tear on the
        way and recording the learning curve. ``learn(plant, rng, n, lr)`` is one update from n
        samples (default the method's own rule); ``schedule(calls)`` the learning rate (default
        :meth:`lr_at`); ``per_sample`` the plant calls a sample costs."""
        learn = learn or self.learn
        schedule = schedule or self.lr_at
        cfg = self.config
        every = cfg.eval_every or max(1, self.trials_ // 200)
        next_eval = plant.moves if not self.curve_["plant_calls"] else plant.moves + every
        per = per_sample or self.calls_per_sample(plant)
        idle = 0  # updates in a row that moved the arm not once
        met = len(plant.happened)  # the plant meets its wear on its own clock, plant calls
        while plant.moves + per <= until:
            if plant.due():  # look at the network just before the plant changes, and just after
                before = self.record(plant)
                plant.apply_due()
                self.events_.append((before, self.record(plant)))
            elif len(plant.happened) > met:  # met during the last update's moves: after it, then
                self.events_.append((len(self.curve_["plant_calls"]) - 1, self.record(plant)))
            met = len(plant.happened)
            if plant.moves >= next_eval:
                self.record(plant)
                next_eval += every
                if progress:
                    progress(plant.moves, self.trials_)
            n = min(cfg.batch, (until - plant.moves) // per)
            before = plant.moves
            learn(plant, rng, n, schedule(plant.moves))
            idle = idle + 1 if plant.moves == before else 0
            if idle >= STALL_UPDATES:
                raise Stalled(
                    f"no plant call in {STALL_UPDATES} updates in a row at plant call {plant.moves}: the sensor sees "
                    "none of the targets drawn (check plant.sensor and plant.workspace)"
                )
        self.record(plant)

    def record(self, plant: Workcell) -> int:
        """Add a learning-curve point (held-out error now) and check the weights are sane;
        returns the point's index."""
        w = self.net_.weight_norm()
        if not np.isfinite(w) or w > 1e6:
            raise Diverged(f"network weights exploded (max |w| = {w:.3g}) by plant call {plant.moves}; lower method.lr")
        x_obs = plant.look(self.curve_x_, self.curve_rng_)
        theta = self.controller_(x_obs)
        reached = plant.hand(theta)
        err = 1000.0 * np.linalg.norm(reached - self.curve_x_, axis=1)
        err = err[np.isfinite(err) & np.asarray(plant.arm.reachable(self.curve_x_))]  # as positioning_metrics
        c = self.curve_
        c["plant_calls"].append(plant.moves)
        c["pos_err_mean_mm"].append(float(err.mean()) if err.size else np.nan)
        c["pos_err_p95_mm"].append(float(np.percentile(err, 95)) if err.size else np.nan)
        c["elbow_up_fraction"].append(float(np.mean(plant.arm.elbow_up(theta))))
        return len(c["plant_calls"]) - 1

    def learn(self, plant: Workcell, rng: np.random.Generator, n: int, lr: float) -> None:
        raise NotImplementedError

    def step(self, trace, dL_dtheta: np.ndarray, lr: float) -> None:
        """One optimiser update from an output-side error (averaged over the batch)."""
        grads, _ = self.net_.backward(trace, dL_dtheta / max(1, len(dL_dtheta)))
        self.optimizer_.step(grads, lr)
        a = self.config.average
        avg = self.controller_.flat
        if a > 0:
            avg += (1.0 - a) * (self.net_.flat - avg)
        else:
            avg[...] = self.net_.flat

    # -- measurement ---------------------------------------------------------------------------
    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        calls = plant.moves  # spent learning (the plant is a copy: evaluating spends none of it)
        targets = plant.targets(n, rng)
        x_obs = plant.look(targets, rng)
        seen = np.isfinite(x_obs).all(axis=1)
        theta = np.full((n, plant.arm.dof), np.nan)
        theta[seen] = self.controller_(x_obs[seen])
        reached = np.full_like(targets, np.nan)
        reached[seen] = plant.act(theta[seen])
        metrics = positioning_metrics(plant, targets, reached, self.config.tolerance_mm)
        metrics["plant_calls"] = float(calls)
        metrics["elbow_up_fraction"] = float(np.mean(plant.arm.elbow_up(theta[seen])))
        true = true_inverse(plant, targets[seen], self.config.branch)
        metrics["collapse_spread_ratio"] = collapse_spread_ratio(theta[seen], true)
        metrics["saturated_fraction"] = self.controller_.saturated_fraction(x_obs[seen])
        e = plant.arm.ELBOW
        ok = np.isfinite(true).all(axis=1)
        metrics["elbow_bend_ratio"] = float(np.mean(np.abs(theta[seen][ok, e])) / np.mean(np.abs(true[ok, e])))
        metrics.update(self.recovery())
        arrays = {
            "targets": targets,
            "estimated_targets": x_obs,
            "postures": theta,
            "reached": reached,
            "arms": drawn_arms(plant, theta),
            **{f"W{k}": W.copy() for k, W in enumerate(self.controller_.W)},
        }
        return Evaluation(
            metrics,
            history={k: np.asarray(v, dtype=float) for k, v in self.curve_.items()},
            arrays=arrays,
            collapsed=collapse_reason(metrics["collapse_spread_ratio"], metrics["saturated_fraction"]),
        )

    def recovery(self) -> dict[str, float]:
        """Recovery from the first perturbation, read off the learning curve."""
        if not self.events_:
            return {}
        return recovery_metrics(self.curve_["plant_calls"], self.curve_["pos_err_mean_mm"], *self.events_[0])


def true_inverse(plant: Workcell, targets: np.ndarray, branch: str) -> np.ndarray:
    """The exact inverse on the controller's branch (elbow up for ``free``); NaN rows where the
    branch has no valid solution."""
    sols, valid = plant.arm.ik(targets)
    idx = np.asarray(plant.arm.BRANCHES["elbow-down" if branch == "elbow-down" else "elbow-up"])
    ok = valid[:, idx]
    true = sols[np.arange(len(targets)), idx[np.argmax(ok, axis=1)]]
    true[~ok.any(axis=1)] = np.nan
    return true


def collapse_spread_ratio(theta: np.ndarray, true: np.ndarray) -> float:
    """How far the controller's postures have collapsed: the smallest principal spread (the
    square root of the smallest eigenvalue of their covariance) of theta over the targets,
    divided by that of the true inverse. About 1 for a healthy controller, near 0 when all
    targets map onto a point or a curve in joint space (a per-coordinate spread would miss the
    curve)."""
    keep = np.isfinite(true).all(axis=1)
    if keep.sum() < theta.shape[1] + 1:
        return float("nan")

    def spread(q: np.ndarray) -> float:
        centre = np.angle(np.mean(np.exp(1j * q), axis=0))  # circular mean: no trouble at +-pi
        q = np.angle(np.exp(1j * (q - centre)))
        return float(np.sqrt(max(np.linalg.eigvalsh(np.cov(q.T)).min(), 0.0)))

    return spread(theta[keep]) / spread(true[keep])
