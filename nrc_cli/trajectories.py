"""Trajectory generation (the chapter's introduction): joint motions as smooth functions of time.

Each generator is a callable ``traj(t) -> (theta_d, theta_dot_d, theta_ddot_d)``, vectorised over
an array of times (results (len(t), dof)), and says to which order it is continuous:

- :class:`MinimumJerk` (quintic): rest to rest, continuous in acceleration (C2), jerk bounded;
- :class:`Trapezoid`: accelerate from rest, glide at constant velocity, decelerate to a stop (the
  book's example), continuous in velocity (C1; the acceleration jumps);
- :class:`ViaPoints`: minimum-jerk segments through via points, stopping at each (C2);
- :class:`Sinusoids`: theta_j(t) = offset_j + sum_k a_jk sin(omega_jk t + phi_jk), C-infinity;
  :func:`kawato_pattern` is the book's repetitive pattern with omega_1 : omega_2 : omega_3 =
  1 : sqrt 2 : sqrt 3.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, PositiveFloat, model_validator

from nrc_cli.bounds import MAX_SETTING, Setting, Vec3
from nrc_cli.registry import Config


def _times(t) -> np.ndarray:
    return np.atleast_1d(np.asarray(t, dtype=float))


@dataclass
class MinimumJerk:
    """theta(t) = q0 + (q1 - q0) s(t/T), s(u) = 10u^3 - 15u^4 + 6u^5 (Flash & Hogan 1985);
    at rest before 0 and after T."""

    q0: np.ndarray
    q1: np.ndarray
    duration: float
    order = 2

    def __call__(self, t):
        u = np.clip(_times(t) / self.duration, 0.0, 1.0)[:, None]
        d = np.asarray(self.q1, float) - np.asarray(self.q0, float)
        s = u**3 * (10 - 15 * u + 6 * u**2)
        sd = 30 * u**2 * (1 - u) ** 2 / self.duration
        sdd = 60 * u * (1 - u) * (1 - 2 * u) / self.duration**2
        return np.asarray(self.q0, float) + d * s, d * sd, d * sdd


@dataclass
class Trapezoid:
    """Rest to rest with a trapezoidal velocity profile shared by all joints (they start and stop
    together): acceleration ``accel`` (rad/s^2) up to ``speed`` (rad/s) for the joint that moves
    farthest, glide, decelerate. Too short a move never reaches ``speed``: a triangle."""

    q0: np.ndarray
    q1: np.ndarray
    speed: float
    accel: float
    order = 1

    def __post_init__(self) -> None:
        dist = float(np.max(np.abs(np.asarray(self.q1, float) - np.asarray(self.q0, float))))
        self.distance = dist
        v = min(self.speed, np.sqrt(dist * self.accel)) if dist > 0 else self.speed
        self.peak = v
        self.ramp = v / self.accel
        self.duration = 2 * self.ramp + (dist - v * self.ramp) / v if dist > 0 else 0.0

    def __call__(self, t):
        t = np.clip(_times(t), 0.0, self.duration)
        a, v, tr, T = self.accel, self.peak, self.ramp, self.duration
        s = np.where(
            t < tr,
            0.5 * a * t**2,
            np.where(t < T - tr, v * tr / 2 + v * (t - tr), self.distance - 0.5 * a * (T - t) ** 2),
        )
        sd = np.where(t < tr, a * t, np.where(t < T - tr, v, a * (T - t)))
        sdd = np.where(t < tr, a, np.where(t < T - tr, 0.0, -a))
        scale = (np.asarray(self.q1, float) - np.asarray(self.q0, float)) / (self.distance or 1.0)
        return np.asarray(self.q0, float) + s[:, None] * scale, sd[:, None] * scale, sdd[:, None] * scale

    def goal(self, t) -> np.ndarray:
        """The objective point: the end of the move, at every time."""
        return np.tile(np.asarray(self.q1, float), (len(_times(t)), 1))


@dataclass
class ViaPoints:
    """Minimum-jerk segments from each via point to the next, each taking its own duration."""

    points: Sequence[Sequence[float]]
    durations: Sequence[float]
    order = 2

    def __post_init__(self) -> None:
        if len(self.durations) != len(self.points) - 1:
            raise ValueError("one duration per segment: len(durations) == len(points) - 1")
        self.starts = np.concatenate([[0.0], np.cumsum(self.durations)])
        self.segments = [
            MinimumJerk(np.asarray(a, float), np.asarray(b, float), d)
            for a, b, d in zip(self.points[:-1], self.points[1:], self.durations, strict=True)
        ]

    def __call__(self, t):
        t = _times(t)
        idx = np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0, len(self.segments) - 1)
        out = [np.empty((len(t), len(self.points[0]))) for _ in range(3)]
        for k, seg in enumerate(self.segments):
            sel = idx == k
            if sel.any():
                for o, part in zip(out, seg(t[sel] - self.starts[k]), strict=True):
                    o[sel] = part
        return tuple(out)

    def goal(self, t) -> np.ndarray:
        """The via point each time's segment is heading for (the book's "objective point")."""
        idx = np.clip(np.searchsorted(self.starts, _times(t), side="right") - 1, 0, len(self.segments) - 1)
        return np.asarray(self.points, float)[idx + 1]


def random_moves(
    lower: Sequence[float], upper: Sequence[float], duration: float, seconds: float, rng: np.random.Generator
) -> ViaPoints:
    """Minimum-jerk moves of ``duration`` each between postures drawn uniformly in the joint box
    [lower, upper], from its centre, enough to last ``seconds``."""
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    n = max(1, int(np.ceil(seconds / duration)))
    points = np.vstack([(lo + hi) / 2, rng.uniform(lo, hi, size=(n, len(lo)))])
    return ViaPoints(points, [duration] * n)


@dataclass
class Sinusoids:
    """theta_j(t) = offset_j + sum_k amplitude_jk sin(omega_jk t + phase_jk); arrays (dof, K)."""

    offset: np.ndarray
    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray
    order = np.inf

    def __call__(self, t):
        t = _times(t)[:, None, None]
        arg = self.omega * t + self.phase
        q = self.offset + np.sum(self.amplitude * np.sin(arg), axis=2)
        qd = np.sum(self.amplitude * self.omega * np.cos(arg), axis=2)
        qdd = -np.sum(self.amplitude * self.omega**2 * np.sin(arg), axis=2)
        return q, qd, qdd


def kawato_pattern(offset: Sequence[float], amplitude: Sequence[float], omega1: float = 1.0) -> Sinusoids:
    """The book's repetitive pattern: one sinusoid per joint, omega_1 : omega_2 : omega_3 = 1 : sqrt 2 : sqrt 3."""
    w = omega1 * np.sqrt([1.0, 2.0, 3.0])[:, None]
    a = np.asarray(amplitude, float)[:, None]
    return Sinusoids(np.asarray(offset, float), a, w, np.zeros_like(a))


# -- the spec sections: desired trajectories --------------------------------------------------------------------------
class KawatoPatternConfig(Config):
    """The book's repetitive pattern: theta_k = offset_k + a_k sin(omega_k t) with
    omega_1 : omega_2 : omega_3 = 1 : sqrt 2 : sqrt 3 (one sinusoid per joint)."""

    kind: Literal["kawato"]
    offset: Vec3 = Field((0.0, 0.6, -1.2), description="Centre of each joint's swing, rad.")
    amplitude: Vec3 = Field((0.8, 0.4, 0.5), description="Amplitude of each joint's swing, rad.")
    omega1: PositiveFloat = Field(
        2.0, le=MAX_SETTING, description="omega_1, rad/s (omega_2 = sqrt 2 omega_1, omega_3 = sqrt 3 omega_1)."
    )

    def build(self, seconds: float, rng: np.random.Generator):
        return kawato_pattern(self.offset, self.amplitude, self.omega1)


class SinusoidsConfig(Config):
    """theta_k = offset_k + sum_i a_ki sin(omega_ki t + phi_ki): several sinusoids per joint
    (with incommensurate frequencies, a persistently exciting pattern)."""

    kind: Literal["sinusoids"]
    offset: Vec3 = Field((0.0, 0.6, -1.2), description="Centre of each joint's motion, rad.")
    amplitude: list[list[Setting]] = Field(description="Per joint, one amplitude per sinusoid, rad.")
    omega: list[list[Setting]] = Field(description="Per joint, one angular frequency per sinusoid, rad/s.")
    phase: list[list[Setting]] | None = Field(None, description="Per joint, one phase per sinusoid, rad; default 0.")

    @model_validator(mode="after")
    def _shapes(self) -> SinusoidsConfig:
        rows = [self.amplitude, self.omega] + ([self.phase] if self.phase is not None else [])
        if any(len(r) != 3 for r in rows):
            raise ValueError("amplitude, omega and phase need three rows, one per joint")
        if len({len(row) for r in rows for row in r}) != 1 or not self.amplitude[0]:
            raise ValueError("every joint needs the same, non-zero number of sinusoids in amplitude, omega and phase")
        return self

    def build(self, seconds: float, rng: np.random.Generator) -> Sinusoids:
        a = np.asarray(self.amplitude, float)
        phase = np.zeros_like(a) if self.phase is None else np.asarray(self.phase, float)
        return Sinusoids(np.asarray(self.offset, float), a, np.asarray(self.omega, float), phase)


class MovesConfig(Config):
    """Point-to-point: minimum-jerk moves between postures drawn in a joint box, one after the
    other (each starting where the last stopped)."""

    kind: Literal["moves"]
    lower: Vec3 = Field((-1.0, 0.2, -1.8), description="Lower corner of the joint box, rad.")
    upper: Vec3 = Field((1.0, 1.0, -0.6), description="Upper corner of the joint box, rad.")
    duration: PositiveFloat = Field(1.0, le=MAX_SETTING, description="Duration of each move, s.")
    seed: int | None = Field(
        None,
        ge=0,
        lt=2**63,
        description="The moves' own seed, to fix them whatever the run's seed; default drawn from the run's seed.",
    )

    @model_validator(mode="after")
    def _box(self) -> MovesConfig:
        if any(a >= b for a, b in zip(self.lower, self.upper, strict=True)):
            raise ValueError("every lower joint angle must be below its upper one")
        return self

    def build(self, seconds: float, rng: np.random.Generator):
        """The moves, from the spec's own seed if it gives one, else from one draw of ``rng``
        (the run's stream), so a run's seed changes them and two methods with one seed share them."""
        draw = rng.integers(2**63)
        return random_moves(
            self.lower,
            self.upper,
            self.duration,
            seconds,
            np.random.default_rng(draw if self.seed is None else self.seed),
        )


class ViaPointsConfig(Config):
    """Minimum-jerk moves through the given postures, stopping at each; at rest after the last."""

    kind: Literal["via-points"]
    points: list[Vec3] = Field(min_length=2, description="Postures to pass through, rad, the first the start.")
    durations: list[Annotated[float, Field(gt=0, le=MAX_SETTING)]] = Field(
        description="Duration of each move, s (one fewer than points)."
    )

    @model_validator(mode="after")
    def _one_per_move(self) -> ViaPointsConfig:
        if len(self.durations) != len(self.points) - 1:
            raise ValueError(f"needs one duration per move: {len(self.points) - 1}, got {len(self.durations)}")
        return self

    def build(self, seconds: float, rng: np.random.Generator) -> ViaPoints:
        return ViaPoints(self.points, self.durations)


class TrapezoidConfig(Config):
    """The book's example: accelerate from rest, glide at constant speed, decelerate to a stop
    (all joints together); at rest after."""

    kind: Literal["trapezoid"]
    start: Vec3 = Field((0.0, 0.6, -1.2), description="Starting posture, rad.")
    end: Vec3 = Field((1.0, 0.9, -0.8), description="Final posture, rad.")
    speed: PositiveFloat = Field(
        1.0, le=MAX_SETTING, description="Glide speed of the joint that moves farthest, rad/s."
    )
    accel: PositiveFloat = Field(2.0, le=MAX_SETTING, description="Acceleration and deceleration, rad/s^2.")

    def build(self, seconds: float, rng: np.random.Generator) -> Trapezoid:
        return Trapezoid(np.array(self.start), np.array(self.end), self.speed, self.accel)


TrajectoryConfig = Annotated[
    KawatoPatternConfig | SinusoidsConfig | MovesConfig | ViaPointsConfig | TrapezoidConfig,
    Field(discriminator="kind"),
]
#: The trajectories with objective points (the ends of their moves), which the K_v rule needs.
POINT_TO_POINT = ("moves", "via-points", "trapezoid")

#: A different, faster pattern than the default training one: two sinusoids per joint, peak
#: speeds about twice and accelerations about four times the training pattern's.
FAST = SinusoidsConfig(
    kind="sinusoids",
    amplitude=[[0.5, 0.3], [0.25, 0.15], [0.3, 0.2]],
    omega=[[3.0, 5.1], [3.7, 6.3], [4.4, 7.0]],
    phase=[[0.0, 1.0], [0.5, 2.0], [1.0, 0.3]],
)
