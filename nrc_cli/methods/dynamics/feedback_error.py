"""Feedback-error learning of inverse dynamics (Kawato, Furukawa & Suzuki 1987; section 8.2,
figures 8.5-8.7, table 8.1, eqs. 8.10-8.11).

Three neurons, one per joint. Neuron k sums nonlinear subsystems x_lk of the desired
trajectory (theta_d, theta_d_dot, theta_d_ddot), weighted (eq. 8.10):

    T_ik(t) = sum_l w_lk x_lk(t),

and the arm gets T_ik + T_fk, T_f the feedback torque of the PD loop. The feedback torque is the
error signal of the delta rule (eq. 8.11), integrated at every simulation step:

    gamma dw_lk/dt = x_lk T_fk,     w_lk += (dt / gamma) x_lk T_fk.

(The book prints the error as T_fk - T_ik; in Kawato et al. and in figure 8.5 it is T_f alone:
the feedback torque *is* the part of the needed torque the neurons do not yet supply.)

The subsystems (table 8.1, corrected below) are chosen so that the arm's rigid-body dynamics
are exactly a linear combination of them: with the right weights, T_i is the inverse dynamics
of the desired trajectory and T_f falls to zero. ``basis: random-features`` replaces them by
random cosine features of the desired state, to show what the choice of basis buys.

Each subsystem is divided by its RMS over the training trajectory (``scale: rms``), so that one
rate 1/gamma suits them all; the weights are reported in the unscaled units of table 8.1.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.bounds import MAX_SETTING
from nrc_cli.errors import Diverged
from nrc_cli.methods.base import Evaluation
from nrc_cli.methods.dynamics.tracking_base import (
    TRACK_METRICS,
    Controller,
    Step,
    Tracking,
    TrackingConfig,
    TrackingMethod,
    frozen_tests,
    history,
    test_trajectories,
    track,
    tracking_memory,
)
from nrc_cli.plants.arms.arm3_dynamics import DynamicBatch, DynamicWorkcell, Lumped


class Motion:
    """The desired trajectory's quantities the subsystems are made of, over a chunk of time."""

    def __init__(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> None:
        self.v1, self.v2, self.v3 = V.T
        self.a1, self.a2, self.a3 = A.T
        self.s2, self.c2, self.s3, self.c3 = np.sin(Q[:, 1]), np.cos(Q[:, 1]), np.sin(Q[:, 2]), np.cos(Q[:, 2])
        self.s23, self.c23 = self.s2 * self.c3 + self.c2 * self.s3, self.c2 * self.c3 - self.s2 * self.s3
        self.one = np.ones(len(Q))


X = Callable[[Motion], np.ndarray]
W = Callable[[Lumped], float]

# -- table 8.1, corrected ----------------------------------------------------------------------------
# The weights are the true values in terms of the grouped parameters of the closed form
# (nrc_cli.plants.arms.arm3_dynamics.Lumped; l2 the upper arm, g gravity); a test checks that these
# weights times these subsystems are the inverse dynamics to 1e-9 N m.
#
# f_l, joint 1 (the base). Deviations from the printed table:
# - f_3 = th1'' cos^2 th2 and f_5 = th1'' cos^2(th2 + th3) are dropped: cos^2 = 1 - sin^2, so
#   they are f_1 - f_2 and f_1 - f_4 (the weights would not be unique);
# - f_6 = th1'' sin th2 sin(th2 + th3) is th1'' cos th2 cos(th2 + th3): the cross term of the
#   squared horizontal reach (l2 cos th2 + x3 cos(th2 + th3))^2;
# - f_7..f_12 print accelerations (th1'' th2'') where the Coriolis terms have velocities
#   (th1' th2'); f_12 = th1' th3' sin th2 cos(th2 + th3) is th1' th3' cos th2 sin(th2 + th3)
#   (the derivative of cos th2 cos(th2 + th3) along th3);
# - f_13 repeats f_1; its place is taken by th1', the joint's viscous friction.
F_BOOK: list[tuple[str, X, W]] = [
    ("th1''", lambda m: m.a1, lambda p: p.A),
    ("th1'' sin^2 th2", lambda m: m.a1 * m.s2 * m.s2, lambda p: p.B),
    ("th1'' sin^2 th23", lambda m: m.a1 * m.s23 * m.s23, lambda p: p.D),
    ("th1'' cos th2 cos th23", lambda m: m.a1 * m.c2 * m.c23, lambda p: 2 * p.l2 * p.hx),
    ("th1' th2' sin th2 cos th2", lambda m: m.v1 * m.v2 * m.s2 * m.c2, lambda p: 2 * p.B),
    ("th1' th2' sin th23 cos th23", lambda m: m.v1 * m.v2 * m.s23 * m.c23, lambda p: 2 * p.D),
    ("th1' th2' sin th2 cos th23", lambda m: m.v1 * m.v2 * m.s2 * m.c23, lambda p: -2 * p.l2 * p.hx),
    ("th1' th2' cos th2 sin th23", lambda m: m.v1 * m.v2 * m.c2 * m.s23, lambda p: -2 * p.l2 * p.hx),
    ("th1' th3' sin th23 cos th23", lambda m: m.v1 * m.v3 * m.s23 * m.c23, lambda p: 2 * p.D),
    ("th1' th3' cos th2 sin th23", lambda m: m.v1 * m.v3 * m.c2 * m.s23, lambda p: -2 * p.l2 * p.hx),
    ("th1'", lambda m: m.v1, lambda p: p.B1),
]

# g_l, shared by joints 2 and 3 (x_l2 = x_l3 = g_l), with each joint's true weight. Deviations:
# - g_5..g_8 print th1''^2 where the centrifugal terms have th1'^2;
# - g_9 and g_10 print th2''^2 sin th3 twice: they are th2'^2 sin th3 (joint 3) and
#   th3'^2 sin th3 (joint 2); g_11 is th2' th3' sin th3 (velocities, not accelerations);
# - g_12 and g_13 print th2'' and th3'' again: their place is gravity, cos th2 and
#   cos(th2 + th3) (the weights carry g);
# - added: th2' and th3', the viscous friction of joints 2 and 3.
G_BOOK: list[tuple[str, X, W, W]] = [
    ("th2''", lambda m: m.a2, lambda p: p.U + p.W, lambda p: p.W),
    ("th3''", lambda m: m.a3, lambda p: p.W, lambda p: p.W),
    ("th2'' cos th3", lambda m: m.a2 * m.c3, lambda p: 2 * p.l2 * p.hx, lambda p: p.l2 * p.hx),
    ("th3'' cos th3", lambda m: m.a3 * m.c3, lambda p: p.l2 * p.hx, lambda p: 0.0),
    ("th1'^2 sin th2 cos th2", lambda m: m.v1 * m.v1 * m.s2 * m.c2, lambda p: -p.B, lambda p: 0.0),
    ("th1'^2 sin th23 cos th23", lambda m: m.v1 * m.v1 * m.s23 * m.c23, lambda p: -p.D, lambda p: -p.D),
    ("th1'^2 sin th2 cos th23", lambda m: m.v1 * m.v1 * m.s2 * m.c23, lambda p: p.l2 * p.hx, lambda p: 0.0),
    ("th1'^2 cos th2 sin th23", lambda m: m.v1 * m.v1 * m.c2 * m.s23, lambda p: p.l2 * p.hx, lambda p: p.l2 * p.hx),
    ("th2'^2 sin th3", lambda m: m.v2 * m.v2 * m.s3, lambda p: 0.0, lambda p: p.l2 * p.hx),
    ("th3'^2 sin th3", lambda m: m.v3 * m.v3 * m.s3, lambda p: -p.l2 * p.hx, lambda p: 0.0),
    ("th2' th3' sin th3", lambda m: m.v2 * m.v3 * m.s3, lambda p: -2 * p.l2 * p.hx, lambda p: 0.0),
    ("cos th2", lambda m: m.c2, lambda p: p.g * p.X, lambda p: 0.0),
    ("cos th23", lambda m: m.c23, lambda p: p.g * p.hx, lambda p: p.g * p.hx),
    ("th2'", lambda m: m.v2, lambda p: p.B2, lambda p: 0.0),
    ("th3'", lambda m: m.v3, lambda p: 0.0, lambda p: p.B3),
]

# A general mass distribution (centres of mass off the links' x axes, products of inertia)
# needs these as well: the terms of the grouped parameters C2, C3, hy, P, Q, R, S and Z.
F_GENERAL: list[tuple[str, X, W]] = [
    ("th1'' sin 2th2", lambda m: m.a1 * 2 * m.s2 * m.c2, lambda p: p.C2),
    ("th1' th2' cos 2th2", lambda m: m.v1 * m.v2 * (m.c2 * m.c2 - m.s2 * m.s2), lambda p: 2 * p.C2),
    ("th1'' sin 2th23", lambda m: m.a1 * 2 * m.s23 * m.c23, lambda p: p.C3),
    ("th1' th2' cos 2th23", lambda m: m.v1 * m.v2 * (m.c23 * m.c23 - m.s23 * m.s23), lambda p: 2 * p.C3),
    ("th1' th3' cos 2th23", lambda m: m.v1 * m.v3 * (m.c23 * m.c23 - m.s23 * m.s23), lambda p: 2 * p.C3),
    ("th1'' cos th2 sin th23", lambda m: m.a1 * m.c2 * m.s23, lambda p: -2 * p.l2 * p.hy),
    ("th1' th2' sin th2 sin th23", lambda m: m.v1 * m.v2 * m.s2 * m.s23, lambda p: 2 * p.l2 * p.hy),
    ("th1' th2' cos th2 cos th23", lambda m: m.v1 * m.v2 * m.c2 * m.c23, lambda p: -2 * p.l2 * p.hy),
    ("th1' th3' cos th2 cos th23", lambda m: m.v1 * m.v3 * m.c2 * m.c23, lambda p: -2 * p.l2 * p.hy),
    ("th2'' sin th2", lambda m: m.a2 * m.s2, lambda p: p.P),
    ("th2'^2 cos th2", lambda m: m.v2 * m.v2 * m.c2, lambda p: p.P),
    ("th2'' cos th2", lambda m: m.a2 * m.c2, lambda p: p.Q),
    ("th2'^2 sin th2", lambda m: m.v2 * m.v2 * m.s2, lambda p: -p.Q),
    ("th2'' sin th23", lambda m: m.a2 * m.s23, lambda p: p.R),
    ("th3'' sin th23", lambda m: m.a3 * m.s23, lambda p: p.R),
    ("th2'^2 cos th23", lambda m: m.v2 * m.v2 * m.c23, lambda p: p.R),
    ("th2' th3' cos th23", lambda m: m.v2 * m.v3 * m.c23, lambda p: 2 * p.R),
    ("th3'^2 cos th23", lambda m: m.v3 * m.v3 * m.c23, lambda p: p.R),
    ("th2'' cos th23", lambda m: m.a2 * m.c23, lambda p: p.S),
    ("th3'' cos th23", lambda m: m.a3 * m.c23, lambda p: p.S),
    ("th2'^2 sin th23", lambda m: m.v2 * m.v2 * m.s23, lambda p: -p.S),
    ("th2' th3' sin th23", lambda m: m.v2 * m.v3 * m.s23, lambda p: -2 * p.S),
    ("th3'^2 sin th23", lambda m: m.v3 * m.v3 * m.s23, lambda p: -p.S),
]
G_GENERAL: list[tuple[str, X, W, W]] = [
    ("th1'' sin th2", lambda m: m.a1 * m.s2, lambda p: p.P, lambda p: 0.0),
    ("th1'' cos th2", lambda m: m.a1 * m.c2, lambda p: p.Q, lambda p: 0.0),
    ("th1'' sin th23", lambda m: m.a1 * m.s23, lambda p: p.R, lambda p: p.R),
    ("th1'' cos th23", lambda m: m.a1 * m.c23, lambda p: p.S, lambda p: p.S),
    ("th1'^2 cos 2th2", lambda m: m.v1 * m.v1 * (m.c2 * m.c2 - m.s2 * m.s2), lambda p: -p.C2, lambda p: 0.0),
    ("th1'^2 cos 2th23", lambda m: m.v1 * m.v1 * (m.c23 * m.c23 - m.s23 * m.s23), lambda p: -p.C3, lambda p: -p.C3),
    ("th2'' sin th3", lambda m: m.a2 * m.s3, lambda p: -2 * p.l2 * p.hy, lambda p: -p.l2 * p.hy),
    ("th3'' sin th3", lambda m: m.a3 * m.s3, lambda p: -p.l2 * p.hy, lambda p: 0.0),
    ("th1'^2 cos th2 cos th23", lambda m: m.v1 * m.v1 * m.c2 * m.c23, lambda p: p.l2 * p.hy, lambda p: p.l2 * p.hy),
    ("th1'^2 sin th2 sin th23", lambda m: m.v1 * m.v1 * m.s2 * m.s23, lambda p: -p.l2 * p.hy, lambda p: 0.0),
    ("th2'^2 cos th3", lambda m: m.v2 * m.v2 * m.c3, lambda p: 0.0, lambda p: p.l2 * p.hy),
    ("th3'^2 cos th3", lambda m: m.v3 * m.v3 * m.c3, lambda p: -p.l2 * p.hy, lambda p: 0.0),
    ("th2' th3' cos th3", lambda m: m.v2 * m.v3 * m.c3, lambda p: -2 * p.l2 * p.hy, lambda p: 0.0),
    ("sin th2", lambda m: m.s2, lambda p: -p.g * p.Z, lambda p: 0.0),
    ("sin th23", lambda m: m.s23, lambda p: -p.g * p.hy, lambda p: -p.g * p.hy),
]

#: The grouped parameters that are zero when every link's centre of mass lies on its frame's x
#: axis (links 2, 3) and the frames are principal axes: then table 8.1's terms suffice.
GENERAL_ONLY = ("C2", "C3", "hy", "P", "Q", "R", "S", "Z")


class TableBasis:
    """The subsystems of table 8.1 per joint, padded to one width L with zero columns."""

    def __init__(self, general: bool) -> None:
        f = F_BOOK + (F_GENERAL if general else [])
        g = G_BOOK + (G_GENERAL if general else [])
        self.rows: list[list[tuple[str, X, W]]] = [
            list(f),
            [(label, x, w2) for label, x, w2, _ in g],
            [(label, x, w3) for label, x, _, w3 in g],
        ]
        self.size = max(len(r) for r in self.rows)
        self.mask = np.zeros((3, self.size), bool)
        for k, row in enumerate(self.rows):
            self.mask[k, : len(row)] = True
        self.labels = [[label for label, _, _ in row] for row in self.rows]

    def features(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        """x_lk over a chunk of the desired trajectory: (n, 3, L)."""
        m = Motion(Q, V, A)
        out = np.zeros((len(Q), 3, self.size))
        for k, row in enumerate(self.rows):
            for j, (_, x, _) in enumerate(row):
                out[:, k, j] = x(m)
        return out

    def true_weights(self, p: Lumped) -> np.ndarray:
        """w*_lk of an arm with grouped parameters p: (3, L), zero in the padding."""
        out = np.zeros((3, self.size))
        for k, row in enumerate(self.rows):
            for j, (_, _, w) in enumerate(row):
                out[k, j] = w(p)
        return out


class RandomFeatures:
    """A generic basis: cos(u . omega_l + b_l) of the desired state u = (theta_d, theta_d_dot,
    theta_d_ddot), standardised over the training trajectory, omega_l ~ N(0, I / length^2),
    b_l ~ U(0, 2 pi) (Rahimi & Recht 2007); the same L features feed all three neurons."""

    def __init__(self, n: int, length: float, centre: np.ndarray, spread: np.ndarray, rng: np.random.Generator):
        self.size = n
        self.centre, self.spread = centre, spread
        self.omega = rng.normal(size=(9, n)) / length
        self.b = rng.uniform(0, 2 * np.pi, n)
        self.mask = np.ones((3, n), bool)

    def features(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        u = (np.hstack([Q, V, A]) - self.centre) / self.spread
        x = np.sqrt(2.0 / self.size) * np.cos(u @ self.omega + self.b)
        return np.repeat(x[:, None, :], 3, axis=1)


class FeedbackErrorConfig(TrackingConfig):
    """Kawato et al.'s feedback-error learning: neurons over nonlinear subsystems of the desired
    trajectory, trained by the delta rule with the feedback torque as the error."""

    kind: Literal["feedback-error"]
    basis: Literal["auto", "book", "general", "random-features"] = Field(
        "auto",
        description="The subsystems: 'book' (table 8.1, corrected), 'general' (also the terms of centres of mass "
        "off the link axes and products of inertia), 'auto' (book when the arm's links need no more, else "
        "general), or 'random-features' (a generic basis).",
    )
    lr: PositiveFloat = Field(
        0.3,
        le=MAX_SETTING,
        description="1/gamma of eq. 8.11, per second, for subsystems scaled to RMS 1 (the step grows with their "
        "number: with L random features, about 0.3 x 13 / L).",
    )
    scale: Literal["rms", "whiten", "none"] = Field(
        "rms",
        description="What the subsystems go through first: 'rms' divides each by its RMS over the training "
        "trajectory; 'whiten' also decorrelates them there; 'none' leaves the raw table.",
    )
    features: int = Field(300, ge=1, le=10_000, description="random-features: the number of features.")
    length: PositiveFloat = Field(
        2.0, le=MAX_SETTING, description="random-features: the length scale in standardised units."
    )


#: Contribution (|w*| times the subsystem's RMS over the training trajectory, against the joint's
#: RMS torque) below which a weight counts as barely excited and is left out of the comparison.
EXCITED = 0.01

WEIGHT_METRICS = (
    "weight_err_max_pct",
    "weight_err_median_pct",
    "weights_compared",
    "weights_unexcited",
    "spurious_max_pct",
)
MODEL_METRICS = ("train_model_err_pct", "fast_model_err_pct", "moves_model_err_pct")
FEEDBACK_ERROR_METRICS = TRACK_METRICS + MODEL_METRICS
#: Seconds over which the share is taken when timing the recovery from a payload (about a period
#: of joint 1 in the default pattern).
RECOVERY_WINDOW = 5
PAYLOAD_METRICS = ("payload_share_peak", "payload_recover_s", "payload_recovered")


def neurons(W: np.ndarray, x: np.ndarray) -> np.ndarray:
    """eq. 8.10: T_ik = sum_l w_lk x_lk, per joint k; W (..., 3, L) for one arm or a batch, x
    (3, L) the subsystems at this instant. Returns (..., 3)."""
    return np.einsum("...kl,kl->...k", W, x)


def delta_rule(W: np.ndarray, x: np.ndarray, T_f: np.ndarray, eta: float) -> None:
    """eq. 8.11 over one step, in place: w_lk += (dt / gamma) x_lk T_fk (eta = dt / gamma);
    T_f (..., 3) the feedback torque of one arm or of a batch."""
    W += (eta * T_f)[..., None] * x


class Frozen(Controller):
    """Feedback-error neurons with learning off: the feedforward torque of the weights as they
    are (eq. 8.10 alone), for the frozen tests."""

    def __init__(self, method: FeedbackError) -> None:
        self.method = method

    def chunk(self, Qd: np.ndarray, Vd: np.ndarray, Ad: np.ndarray) -> Step:
        T = np.einsum("nkl,kl->nk", self.method.features(Qd, Vd, Ad), self.method.W_).tolist()

        def frozen(i, q1, q2, q3, v1, v2, v3, f1, f2, f3):
            a, b, c = T[i]
            return a + f1, b + f2, c + f3, f1, f2, f3

        return frozen


class FeedbackError(TrackingMethod, Controller):
    """fit: learn online along the training trajectory for ``trials`` simulated seconds;
    evaluate: frozen runs on the three test trajectories and the learned weights."""

    name = "feedback-error"
    config_model = FeedbackErrorConfig
    summary = "neurons over nonlinear subsystems of theta_d, trained online by the feedback torque (delta rule)"
    reference = "ch. 8.2, figs. 8.5-8.7, table 8.1, eqs. 8.10-8.11; Kawato, Furukawa & Suzuki 1987"
    metrics = FEEDBACK_ERROR_METRICS
    perturb_metrics = PAYLOAD_METRICS
    learns = True
    default_trials = 1200
    quick_trials = 20
    figures = ("learning_curve", "joint_patterns")

    @classmethod
    def draws_more(cls, config: FeedbackErrorConfig) -> bool:
        return config.basis == "random-features"  # the features' frequencies and phases

    @classmethod
    def config_metrics(cls, config: FeedbackErrorConfig) -> tuple[str, ...]:
        """The weight comparison exists only for the hand-chosen subsystems."""
        return () if config.basis == "random-features" else WEIGHT_METRICS

    @classmethod
    def memory(cls, spec) -> list[tuple[float, str]]:
        """The tracking loop's record, plus the subsystems of the first 120 s of training at 5 ms
        (for their scaling) and of each test trajectory, all at once."""
        cfg = spec.method
        size = cfg.features if cfg.basis == "random-features" else 34
        sample = min(spec.budget.trials, 120) / 0.005 * 3 * size * 8.0 * 3
        return [*tracking_memory(spec, size), (sample, f"the subsystems of the training sample ({size} per joint)")]

    def _prepare(self, plant: DynamicWorkcell, seconds: int, rng: np.random.Generator):
        """The training trajectory, and from up to its first 120 s (at 5 ms) the basis and the
        subsystems' transform; returns the trajectory."""
        traj = self.config.trajectory.build(seconds, rng)
        self.sample_ = traj(np.arange(0.0, min(seconds, 120), 0.005))
        self.basis_ = self._basis(plant, self.sample_, rng)
        self.transform_, self.rms_ = self._transform(self.basis_.features(*self.sample_))
        return traj

    def fit(self, plant: DynamicWorkcell, rng: np.random.Generator, trials: int, progress=None) -> FeedbackError:
        cfg = self.config
        seconds = max(int(trials), 1)
        traj = self._prepare(plant, seconds, rng)
        self.W_ = np.zeros((3, self.basis_.size))
        self.dt_ = plant.dt
        start = time.perf_counter()
        try:
            run = track(plant, traj, seconds, self, cfg, progress=progress)
        except Diverged as exc:
            raise Diverged(
                f"feedback-error learning diverged with lr = {cfg.lr:g} (1/gamma): {exc}; "
                "the rate is too large for this excitation, lower method.lr"
            ) from None
        self.real_time_factor_ = seconds / (time.perf_counter() - start)
        self.online_ = run.window(max(0, seconds - cfg.window_s), seconds)
        self.curve_ = history(run)
        rec = run.record  # theta_d and theta every 20 ms: keep the first and the last 10 s for the plot
        self.record_ = rec[(rec[:, 0] < 10.0) | (rec[:, 0] > seconds - 10.0)]
        self.payload_ = self._payload(run, plant)
        return self

    def _basis(self, plant: DynamicWorkcell, sample, rng: np.random.Generator):
        cfg = self.config
        if cfg.basis == "random-features":
            u = np.hstack(sample)
            return RandomFeatures(cfg.features, cfg.length, u.mean(axis=0), u.std(axis=0) + 1e-9, rng)
        general = cfg.basis == "general" or (
            cfg.basis == "auto" and any(abs(getattr(plant.dyn.p, name)) > 1e-12 for name in GENERAL_ONLY)
        )
        return TableBasis(general)

    def _transform(self, raw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The matrices (3, L, L) the subsystems go through before the neurons see them, from their
        values on the training trajectory ``raw`` (n, 3, L); and the subsystems' RMS there.

        ``rms``: each divided by its RMS; ``whiten``: decorrelated as well (x~ = L^-1 x with
        L L^T their second-moment matrix, a small ridge added), so that the delta rule moves
        every direction of weight space at the same pace; ``none``: as they are. A subsystem that
        is identically zero on the training trajectory is switched off."""
        rms = np.sqrt(np.mean(raw**2, axis=0))
        usable = self.basis_.mask & (rms > 1e-9 * rms.max())
        out = np.zeros((3, self.basis_.size, self.basis_.size))
        for k in range(3):
            u = np.flatnonzero(usable[k])
            if self.config.scale == "none":
                block = np.eye(len(u))
            elif self.config.scale == "rms":
                block = np.diag(1.0 / rms[k, u])
            else:
                C = raw[:, k, u].T @ raw[:, k, u] / len(raw)
                C += 1e-8 * np.diag(np.diag(C))
                block = np.linalg.inv(np.linalg.cholesky(C))
            out[k][np.ix_(u, u)] = block
        return out, rms

    def features(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
        """What the neurons see: the subsystems through the transform, (n, 3, L)."""
        raw = self.basis_.features(Q, V, A)
        if self.config.scale != "whiten":  # a diagonal transform: scale, do not multiply matrices
            return raw * np.diagonal(self.transform_, axis1=1, axis2=2)
        return np.einsum("kij,nkj->nki", self.transform_, raw)

    def chunk(self, Qd: np.ndarray, Vd: np.ndarray, Ad: np.ndarray) -> Step:
        """The learning controller of a chunk: eq. 8.10 feeds forward, eq. 8.11 learns, at every
        step (``Frozen`` is the same neurons with learning off)."""
        X = self.features(Qd, Vd, Ad)
        W = self.W_
        eta = self.config.lr * self.dt_

        def learning(i, q1, q2, q3, v1, v2, v3, f1, f2, f3):
            x = X[i]
            a, b, c = neurons(W, x).tolist()
            delta_rule(W, x, np.array((f1, f2, f3)), eta)
            return a + f1, b + f2, c + f3, f1, f2, f3

        return learning

    def _payload(self, run, plant: DynamicWorkcell) -> dict[str, float]:
        """After a payload is grabbed at second s0: the largest per-second share (max over
        joints) in the ten seconds after, and how long until the share over a RECOVERY_WINDOW
        lying wholly after the grab is below 5% on every joint (so the smallest time it can
        report is the window itself)."""
        grabs = [clock for clock, event in plant.happened if getattr(event, "kind", "") == "payload"]
        if not grabs or grabs[0] >= len(run.e2):
            return dict.fromkeys(PAYLOAD_METRICS, 0.0)
        s0 = grabs[0]
        per_second = run.rolling_share(1).max(axis=1)
        rolling = run.rolling_share(RECOVERY_WINDOW).max(axis=1)
        ends = np.arange(1, len(rolling) + 1)
        ok = np.flatnonzero((ends >= s0 + RECOVERY_WINDOW) & (rolling < 0.05))
        back = float(ends[ok[0]] - s0) if ok.size else float(len(rolling) - s0)
        return {
            "payload_share_peak": float(per_second[s0 : s0 + 10].max()),
            "payload_recover_s": back,
            "payload_recovered": float(ok.size > 0),
        }

    def fit_lockstep(self, plants: list[DynamicWorkcell], trials: int) -> list[dict[str, float]]:
        """Learn on many arms at once, for sweeps: the same trajectory and settings, each arm its
        own dynamics (masses, payload) and its own neurons, advanced together as a
        :class:`DynamicBatch` (no wear and tear, no kv_rule). The same rules as :meth:`fit`
        (:func:`neurons`, :func:`delta_rule`) on arrays over the arms; a test holds it to the
        single runs. Returns each arm's online metrics (the last window); an arm whose tracking
        error passes ``diverge_rad`` stops learning and is let go (no torque), and is reported with
        ``diverged`` 1."""
        cfg = self.config
        if cfg.kv_rule:
            raise ValueError("fit_lockstep takes no kv_rule")
        batch = DynamicBatch(plants)
        seconds, dt, n = max(int(trials), 1), batch.dt, batch.steps_per_second
        traj = self._prepare(plants[0], seconds, np.random.default_rng(0))
        W = np.zeros((len(batch), 3, self.basis_.size))
        eta = cfg.lr * dt
        kp, kv = np.array(cfg.kp), np.array(cfg.kv)
        q0, v0, _ = traj(0.0)
        x = [np.full(len(batch), v) for v in (*q0[0], *v0[0])]
        alive = np.ones(len(batch), bool)
        sums = np.zeros((seconds, 9, len(batch)))
        for s in range(seconds):
            Qd, Vd, Ad = traj((s * n + np.arange(n)) * dt)
            X = self.features(Qd, Vd, Ad)

            def law(i, q1, q2, q3, v1, v2, v3, s=s, Qd=Qd, Vd=Vd, X=X):
                q, v = np.stack((q1, q2, q3), axis=1), np.stack((v1, v2, v3), axis=1)
                e = Qd[i] - q
                alive[:] &= np.sum(e * e, axis=1) < cfg.diverge_rad**2
                f = np.where(alive[:, None], kp * e + kv * (Vd[i] - v), 0.0)
                tau = neurons(W, X[i]) + f
                delta_rule(W, X[i], f, eta)
                sums[s] += np.concatenate([(e * e).T, (f * f).T, (tau * tau).T])
                return tuple(np.where(alive, tau.T, 0.0))  # a diverged arm is let go

            x = batch.act(x, law)
        out = []
        for k in range(len(batch)):
            run = Tracking(sums[:, 0:3, k], sums[:, 3:6, k], sums[:, 6:9, k], n)
            out.append(run.window(max(0, seconds - cfg.window_s), seconds) | {"diverged": float(not alive[k])})
        return out

    def evaluate(self, plant: DynamicWorkcell, rng: np.random.Generator, n: int) -> Evaluation:
        cfg = self.config
        out = dict(self.online_)
        tests = test_trajectories(cfg, rng)
        out |= frozen_tests(plant, Frozen(self), cfg, tests)
        out |= self._model_errors(plant, tests)
        arrays = {"record_t_qd_q": self.record_}
        if isinstance(self.basis_, TableBasis):
            weights, arrays["weights_learned"], arrays["weights_true"], arrays["weights_contribution"] = self._weights(
                plant
            )
            out |= weights
        if plant.pending or plant.happened:
            out |= self.payload_
        timings = {"learning_real_time_factor": self.real_time_factor_}
        return Evaluation(out, history=self.curve_, arrays=arrays, timings=timings)

    def learned_weights(self) -> np.ndarray:
        """w_lk in the units of table 8.1 (the transform undone): (3, L)."""
        return np.einsum("kij,ki->kj", self.transform_, self.W_)

    def _model_errors(self, plant: DynamicWorkcell, tests) -> dict[str, float]:
        """How far the frozen neurons' torque on each test trajectory (at 5 ms samples) is from the
        arm's inverse dynamics along it: RMS difference / RMS torque, worst joint, %."""
        out = {}
        for name, traj in tests:
            Q, V, A = traj(np.arange(1.0, self.config.test_s, 0.005))
            tau = plant.dyn.inverse_dynamics(Q, V, A)
            net = np.einsum("nkl,kl->nk", self.features(Q, V, A), self.W_)
            err = np.sqrt(np.mean((net - tau) ** 2, axis=0) / np.mean(tau**2, axis=0))
            out[f"{name}_model_err_pct"] = float(100 * err.max())
        return out

    def _weights(self, plant: DynamicWorkcell) -> tuple[dict[str, float], np.ndarray, np.ndarray, np.ndarray]:
        """Learned against true weights (of the arm as it ends, payload included). A weight is
        compared if it is non-zero and its term contributes at least EXCITED of its joint's RMS
        torque on the training trajectory (the stretch the subsystems were scaled on); a term
        whose true weight is zero is scored by the torque its learned weight adds (spurious).
        Returns the metrics and the learned, true weights and contributions (3, L)."""
        true = self.basis_.true_weights(plant.dyn.p)
        learned = self.learned_weights()
        tau_rms = np.sqrt(np.mean(plant.dyn.inverse_dynamics(*self.sample_) ** 2, axis=0))[:, None]
        contribution = np.abs(true) * self.rms_ / tau_rms
        nonzero = self.basis_.mask & (np.abs(true) > 1e-12)
        compared = nonzero & (contribution >= EXCITED)
        err = 100 * np.abs(learned - true)[compared] / np.abs(true)[compared]
        spurious = 100 * (np.abs(learned) * self.rms_ / tau_rms)[self.basis_.mask & ~nonzero]
        metrics = {
            "weight_err_max_pct": float(err.max()) if err.size else 0.0,
            "weight_err_median_pct": float(np.median(err)) if err.size else 0.0,
            "weights_compared": float(compared.sum()),
            "weights_unexcited": float((nonzero & ~compared).sum()),
            "spurious_max_pct": float(spurious.max()) if spurious.size else 0.0,
        }
        return metrics, learned, true, contribution
