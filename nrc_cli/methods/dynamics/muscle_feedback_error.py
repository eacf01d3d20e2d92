"""``muscle-feedback-error``: feedback-error learning (Kawato, Furukawa & Suzuki 1987; section 8.2,
figure 8.5, eq. 8.11) of a feed-forward pressure command for one joint of the rubber-muscle arm
in motion (the soft arm's dynamic mode: inertia, damping, stick-slip friction, a pressure lag).

Table 8.1's subsystems are the rigid-body dynamics of a motor-driven arm; a muscle's torque is
neither linear in its command nor free of hysteresis, so they do not apply. In their place the
feed-forward command is a weighted sum of D random cosine features of the desired state
s = (phi_d, phi_d', phi_d'') (each scaled to zero mean and unit spread over one period):

    dP_i(t) = sum_l w_l x_l(s(t)),   x_l = sqrt(2 / D) cos(omega_l . s + b_l),

omega_l ~ N(0, I / length_scale^2), b_l ~ U(0, 2 pi) drawn from the run's seed. The PD loop on
the pressure difference,

    dP_f = K_p (phi_d - phi) + K_d (phi_d' - phi'),

is added, and its output is the error of the delta rule (eq. 8.11), applied at every control
step: w_l += eta dt x_l dP_f. With the right weights dP_i is what the joint needs to follow the
trajectory, and dP_f falls towards zero.

The trajectory is the book's kind for one joint: phi_d(t) = offset + amplitude sin(2 pi t / period),
phi the joint's angle from the muscles' neutral posture. A trial is one period. The report (over
the last ``window_periods`` periods): the tracking RMS error, the feedback share
RMS(dP_f) / RMS(dP_f + dP_i). The PD loop alone is this method with ``learn: false``, a run of
its own: on the same seed and budget it drives the same joint from the same start through as many
periods, meeting the same wear (the suite compares the two by a claim against the other run).
"""

from __future__ import annotations

import copy
import math
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.errors import Diverged
from nrc_cli.methods.base import Evaluation, Method, Progress
from nrc_cli.plants.arms.soft_arm import SoftArm
from nrc_cli.registry import Config

MUSCLE_FEL_METRICS = (
    "rms_err_deg",
    "max_err_deg",
    "share",
    "first_rms_err_deg",
    "saturated_fraction",
    "weight_norm_bar",
    "lag_s",
    "kp_bar_per_rad",
)


class MuscleFeedbackErrorConfig(Config):
    """Feedback-error learning of a feed-forward dP from random cosine features, with the PD loop on dP."""

    kind: Literal["muscle-feedback-error"]

    retired: ClassVar[dict[str, str]] = {
        "baseline": "the PD loop alone is this method with learn: false, a run of its own (soft-arm-fel-pd in "
        "experiments.yaml), and a claim compares the two runs"
    }
    kp: float = Field(3.0, ge=0, le=1e4, description="K_p, bar per rad of tracking error.")
    kd: float = Field(
        0.2,
        ge=0,
        le=1e4,
        description="K_d, bar per rad/s of rate error (below about 0.15 the learning excites the frictionless joint's "
        "lightly damped mode).",
    )
    learn: bool = Field(True, description="Learn the feed-forward command (false: the PD loop alone).")
    features: int = Field(300, ge=1, le=100_000, description="D, the random cosine features.")
    length_scale: PositiveFloat = Field(1.0, le=1e3, description="Of the features, in scaled-state units.")
    eta: float = Field(0.5, ge=0, le=1e3, description="Rate of the delta rule (eq. 8.11), per second.")
    control_hz: float = Field(100.0, ge=1, le=10_000, description="The controller's rate, Hz.")
    offset: float = Field(0.1, ge=-3, le=3, description="Centre of the swing, rad from the neutral posture.")
    amplitude: float = Field(0.45, ge=0, le=3, description="Amplitude of the swing, rad.")
    period_s: PositiveFloat = Field(2.0, le=1e3, description="Period of the swing, s (2 s: 0.5 Hz).")
    window_periods: int = Field(10, ge=1, le=10_000, description="The last periods the report is measured over.")


def _rms_deg(err: np.ndarray) -> float:
    """The RMS of a tracking error in radians, in degrees."""
    return float(np.degrees(np.sqrt(np.mean(err**2))))


def _share(ff: np.ndarray, fb: np.ndarray) -> float:
    """The feedback command's share of the whole command, RMS over RMS (Kawato's measure of how
    much the learned feed-forward has taken over)."""
    return float(np.sqrt(np.mean(fb**2)) / max(np.sqrt(np.mean((ff + fb) ** 2)), 1e-12))


class MuscleFeedbackError(Method):
    name = "muscle-feedback-error"
    config_model = MuscleFeedbackErrorConfig
    summary = "feedback-error learning of a feed-forward pressure command on one rubber-muscle joint"
    reference = "ch. 8.2, fig. 8.5, eq. 8.11; Kawato et al. 1987; Hesselroth et al. 1994"
    plants = ("soft-arm",)
    sensors = ("stereo",)
    metrics = MUSCLE_FEL_METRICS
    learns = True
    budget_unit = "periods of the desired swing"
    default_trials = 300
    quick_trials = 20
    quick_targets = 1
    seeded = "the random features"
    figures = ("learning_curve", "muscle_tracking")

    #: Seconds an integration step of the joint takes with the controller around it (measured
    #: from the suite's quick runs: about 50 us).
    joint_step_s: ClassVar[float] = 50e-6

    @classmethod
    def work(cls, spec) -> list[tuple[float, str]]:
        """Learning's periods (with no budget, window_periods of the PD loop), each period_s /
        step_s integration steps."""
        c = spec.method
        periods = spec.budget.trials or c.window_periods
        steps = periods * c.period_s / spec.plant.dynamics.step_s
        return [
            (steps * cls.joint_step_s, f"{periods:,} periods of {c.period_s:g} s at {steps / periods:,.0f} steps each")
        ]

    @classmethod
    def check(cls, plant_config, config) -> str | None:
        lim = plant_config.phi_max
        if abs(config.offset) + config.amplitude >= lim:
            return (
                f"the swing offset +- amplitude ({config.offset:g} +- {config.amplitude:g} rad) reaches the "
                f"joint's stops (+-{lim:g} rad)"
            )
        if config.period_s * config.control_hz < 10:
            return (
                f"period_s {config.period_s:g} s holds fewer than 10 control steps at control_hz "
                f"{config.control_hz:g}: the swing would not be followed, only sampled"
            )
        if 1.0 / config.control_hz < plant_config.dynamics.step_s:
            step = plant_config.dynamics.step_s
            return f"control_hz {config.control_hz:g} is faster than the plant's integration step ({step:g} s)"
        return None

    # -- the desired swing and the features --------------------------------------------------------
    def desired(self, t: np.ndarray) -> np.ndarray:
        """(phi_d, phi_d', phi_d'') at times t, rows."""
        c = self.config
        w = 2 * math.pi / c.period_s
        return np.stack([c.offset + c.amplitude * np.sin(w * t), c.amplitude * w * np.cos(w * t),
                         -c.amplitude * w * w * np.sin(w * t)], axis=1)  # fmt: skip

    def features_of(self, S: np.ndarray) -> np.ndarray:
        """x_l(s) for the rows of S (N, 3): sqrt(2 / D) cos(omega_l . (s - mean) / spread + b_l)."""
        z = (S - self.mean_) / self.spread_
        return math.sqrt(2.0 / self.config.features) * np.cos(z @ self.omega_.T + self.b_)

    def fit(self, plant: SoftArm, rng: np.random.Generator, trials: int, progress: Progress | None = None):
        c = self.config
        self.dt_ = 1.0 / c.control_hz
        self.steps_ = max(1, round(c.period_s * c.control_hz))
        t = np.arange(self.steps_) * self.dt_
        one = self.desired(t)
        self.mean_ = one.mean(axis=0)
        self.spread_ = np.where(one.std(axis=0) > 0, one.std(axis=0), 1.0)
        self.omega_ = rng.normal(0.0, 1.0 / c.length_scale, size=(c.features, 3))
        self.b_ = rng.uniform(0.0, 2 * math.pi, size=c.features)
        self.X_ = self.features_of(one)  # the swing repeats: the features of one period serve all
        self.Sd_ = one
        self.w_ = np.zeros(c.features)
        # the arm as learning found it (not learned state): with no budget, the PD loop alone starts from here
        self._start_arm = copy.deepcopy(plant)
        self.run_ = self.drive(plant.joint_in_motion(), trials, learn=c.learn, progress=progress)
        self.trials_ = trials
        return self

    def drive(self, joint, periods: int, learn: bool, progress: Progress | None = None) -> dict:
        """Run the joint through ``periods`` periods of the swing under the PD loop plus the
        feed-forward command (learning it by eq. 8.11 when ``learn``); per period its RMS
        error and feedback share, and the traces of the first and the last period."""
        c = self.config
        j = joint.joint - 1
        lo, hi = float(joint.plant.command.lower[j]), float(joint.plant.command.upper[j])  # the pair's dP range, bar
        w = self.w_ if learn else np.zeros(c.features)
        rate = c.eta * self.dt_
        n = self.steps_
        per_err, per_share, saturated = [], [], 0
        keep = max(1, min(c.window_periods, periods))
        window = {"err": [], "ff": [], "fb": [], "phi": []}
        first_phi = None
        for period in range(periods):
            if progress and period % max(1, periods // 20) == 0:
                progress(period, periods)
            err = np.empty(n)
            ff, fb, phis = np.empty(n), np.empty(n), np.empty(n)
            for i in range(n):
                phi_d, v_d, _ = self.Sd_[i]
                x = self.X_[i]
                u_i = float(w @ x) if learn else 0.0
                u_f = c.kp * (phi_d - joint.phi) + c.kd * (v_d - joint.phi_dot)
                u = u_i + u_f
                if not lo <= u <= hi:
                    saturated += 1
                    u = min(max(u, lo), hi)
                if learn:
                    w += rate * u_f * x  # eq. 8.11: the feedback command is the error
                err[i], ff[i], fb[i] = phi_d - joint.phi, u_i, u_f
                joint.act(u, self.dt_)
                phis[i] = joint.phi
            if not (np.isfinite(w).all() and np.isfinite(err).all()) or float(np.max(np.abs(w), initial=0)) > 1e6:
                raise Diverged(
                    f"feedback-error learning diverged in period {period + 1} (|w| = {np.max(np.abs(w)):.3g} bar); "
                    "lower method.eta or method.kp"
                )
            per_err.append(_rms_deg(err))
            per_share.append(_share(ff, fb))
            if first_phi is None:
                first_phi = phis.copy()
            if period >= periods - keep:
                for key, v in (("err", err), ("ff", ff), ("fb", fb), ("phi", phis)):
                    window[key].append(v.copy())
        cat = {k: np.concatenate(v) if v else np.zeros(0) for k, v in window.items()}
        return {"per_err": per_err, "per_share": per_share, "saturated": saturated / max(1, periods * n),
                "window": cat, "first_phi": first_phi, "last_phi": cat["phi"][-n:]}  # fmt: skip

    def evaluate(self, plant: SoftArm, rng: np.random.Generator, n: int) -> Evaluation:
        """The report over the last ``window_periods`` periods of learning (with no budget: of
        the untrained controller, the PD loop alone, run that long)."""
        c = self.config
        periods = self.trials_ or c.window_periods
        run = (
            self.run_ if self.trials_ else self.drive(copy.deepcopy(self._start_arm).joint_in_motion(), periods, False)
        )
        win = run["window"]
        metrics = {
            "rms_err_deg": _rms_deg(win["err"]),
            "max_err_deg": float(np.degrees(np.max(np.abs(win["err"])))),
            "share": _share(win["ff"], win["fb"]),
            "first_rms_err_deg": run["per_err"][0],
            "saturated_fraction": float(run["saturated"]),
            "weight_norm_bar": float(np.linalg.norm(self.w_)),
            "lag_s": float(self._start_arm.dynamics.lag_s),
            "kp_bar_per_rad": float(c.kp),
        }
        arrays = {
            "muscle_t": np.arange(self.steps_) * self.dt_,
            "muscle_phi_d": self.Sd_[:, 0],
            "muscle_first_phi": run["first_phi"],
            "muscle_last_phi": run["last_phi"],
            "muscle_last_ff": win["ff"][-self.steps_ :],
            "muscle_last_fb": win["fb"][-self.steps_ :],
        }
        warnings = []
        unstable = self.unstable(metrics["rms_err_deg"], run["per_err"])
        if self.trials_ > 1 and c.learn and not unstable and metrics["rms_err_deg"] > run["per_err"][0]:
            warnings.append(
                f"learning made the tracking worse: {metrics['rms_err_deg']:.3g} degrees RMS over the last periods "
                f"against {run['per_err'][0]:.3g} in the first (the learned command excites the joint; raise "
                "method.kd or lower method.eta)"
            )
        if metrics["saturated_fraction"] > 0.05:
            warnings.append(
                f"the pressure command was clipped at its limits in {metrics['saturated_fraction']:.0%} of the steps"
            )
        curve = {"period": np.arange(1, len(run["per_err"]) + 1, dtype=float),
                 "rms_err_deg": np.asarray(run["per_err"]), "share": np.asarray(run["per_share"])}  # fmt: skip
        return Evaluation(
            metrics, history=curve if self.trials_ else {}, arrays=arrays, warnings=warnings, diverged=unstable
        )

    def unstable(self, rms_deg: float, per_period: list[float]) -> str | None:
        """Why the loop counts as unstable (None if it does not): its RMS error over the last
        periods above that of holding the joint still at the swing's centre, A / sqrt 2 (it
        oscillates about the swing, not along it); or, learning, grown to more than twice that
        of its best period (the learned command excites the joint)."""
        c = self.config
        still = math.degrees(c.amplitude / math.sqrt(2.0))
        if rms_deg > still:
            return (
                f"the loop is unstable: {rms_deg:.3g} degrees RMS tracking error over the last periods, more than "
                f"the {still:.3g} of holding the joint still at the swing's centre; lower method.kp or raise "
                "method.kd"
            )
        best = min(per_period, default=math.inf)
        if c.learn and len(per_period) > 1 and rms_deg > 2.0 * best:
            return (
                f"the tracking error grew while learning: {rms_deg:.3g} degrees RMS over the last periods against "
                f"{best:.3g} in its best period; lower method.eta or raise method.kd"
            )
        return None
