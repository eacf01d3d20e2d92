"""The reaching task of the eye-in-hand controllers (van der Smagt & Kröse 1991; section 8.1.1).

"The camera is situated in the hand of the robot, the task is to move the hand such that the
object is in the centre of the image and has some predetermined size." A trial is one reach:
a sphere is put somewhere on the table, the arm starts from a random posture that has it in
view, and the controller moves until the sphere is centred (within ``tol_px``) at the goal size
(within ``size_tol_px``), or the step cap is hit, or the sphere leaves the image (lost).

Every controller (the learner and the analytic baselines) runs this same protocol; learning
happens inside the trials, so the trial record is the learning curve and the metrics are read
off it. Wear and tear (``perturb`` with ``at`` counted in trials) happens between trials.

Metrics over a window of trials (``success_rate_50_100``: trials 50-100; ``steps_31_40``: the
mean steps of the successful reaches among trials 31-40) use the last trials of the same number
when a run is shorter. ``steps_steady`` is over the last fifth (at least 10) of the trials
before any perturbation; the hand errors are over the successful reaches before it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.bounds import MAX_SETTING, Position
from nrc_cli.errors import Stalled
from nrc_cli.methods.base import Evaluation, Method, Progress
from nrc_cli.plants.arms.workcell import Workcell
from nrc_cli.registry import Config
from nrc_cli.sensors.hand_camera import HandCamera

EYE_METRICS = (
    "success_rate",
    "success_rate_from_5",
    "success_rate_50_100",
    "steps_31_40",
    "steps_steady",
    "lost_rate",
    "final_img_err_px_mean",
    "hand_err_median_mm",
    "hand_err_p95_mm",
    "plant_calls",
)
#: Added when the spec perturbs the plant (the first perturbation's trial is T).
EYE_PERTURB_METRICS = (
    "success_rate_before_perturb",
    "success_rate_50_after_perturb",
    "recover_trials",
    "recovered",
)


class TrialConfig(Config):
    """The reaching protocol shared by the eye-in-hand controllers."""

    max_steps: int = Field(20, ge=1, le=10_000, description="Step cap of one reach.")
    tol_px: PositiveFloat = Field(
        1.0, le=MAX_SETTING, description="Success: the sphere's centre within this of the image centre, px."
    )
    size_tol_px: PositiveFloat = Field(
        0.5, le=MAX_SETTING, description="Success: its apparent radius within this of the goal's, px."
    )
    start_depth: tuple[Position, Position] = Field(
        (0.05, 0.25), description="A reach starts this much higher than the goal depth (range), m."
    )
    start_offset: float = Field(
        0.6, gt=0, le=1, description="... and off to the side by up to this fraction of the half field of view."
    )
    window: int = Field(10, ge=1, le=100_000, description="Trials in the moving success rate used for recovery.")


@dataclass
class Outcome:
    """How one reach went."""

    success: bool
    steps: int
    lost: bool
    img_err_px: float
    hand_err_mm: float
    theta: np.ndarray  # the posture the reach ended in


#: A camera in the hand and a table of objects within comfortable reach below it.
EYE_IN_HAND_PLANT = {
    "sensor": {"kind": "hand-camera"},
    "workspace": {"kind": "box", "lo": [0.4, -0.3, 0.0], "hi": [0.7, 0.3, 0.05]},
}


class EyeInHandMethod(Method):
    """Runs the trials; subclasses implement ``reach``."""

    #: measured from the suite: the network learning from 200 reaches in about 70 s
    trial_s = 0.35
    target_s = 1e-3

    plants = ("arm3",)
    sensors = ("hand-camera",)
    example_plant = EYE_IN_HAND_PLANT
    metrics = EYE_METRICS
    perturb_metrics = EYE_PERTURB_METRICS
    budget_unit = "reaches"
    default_trials = 100
    quick_trials = 8
    seeded = "objects, start postures, pixel noise"
    figures = ("learning_curve",)

    @classmethod
    def check(cls, plant_config, config) -> str | None:
        """A reach starts with the hand above the object, higher than the goal depth by
        start_depth: some such hand positions must be within the arm's reach."""
        if plant_config.sensor.kind != "hand-camera":
            return None
        cell = plant_config.build()
        objects = cell.targets(256, np.random.default_rng(0))
        lift = plant_config.sensor.goal_depth + np.array(config.start_depth)
        hands = np.concatenate([objects + np.array([0.0, 0.0, z]) for z in lift])
        if not np.asarray(cell.arm.reachable(hands)).any():
            return (
                "plant.workspace: the arm cannot reach above any object of this workspace at the start heights "
                f"(goal_depth + start_depth = {lift[0]:g}..{lift[1]:g} m): no reach could start; move the "
                "workspace within reach"
            )
        return None

    @classmethod
    def memory(cls, spec) -> list[tuple[float, str]]:
        """A record of every reach is kept (the learning curve is the trial record)."""
        trials = spec.budget.trials
        buffer = getattr(spec.method, "buffer", 0)
        return [(trials * 600.0, f"budget.trials = {trials:,} reaches recorded"), (buffer * 80.0, "method.buffer")]

    def fit(self, plant: Workcell, rng: np.random.Generator, trials: int, progress: Progress | None = None):
        if not isinstance(plant.sensor, HandCamera):
            raise TypeError("the eye-in-hand controllers need the hand-camera sensor")
        self.model_ = plant.arm.copy()  # the factory model of the arm
        self.setup(plant, rng)
        self.trials_: list[Outcome] = []
        self.perturbed_at_: int | None = None
        objects, starts = [], []
        for k in range(1, trials + 1):
            plant.apply_due()  # the plant's clock is plant calls: wear due now comes before reach k
            if plant.happened and self.perturbed_at_ is None:  # (or came during the last reach)
                self.perturbed_at_ = k  # the first reach made wholly on the changed plant
            obj = plant.targets(1, rng)[0]
            theta = start_posture(plant, self.model_, obj, self.config, rng)
            objects.append(obj)
            starts.append(theta)
            self.trials_.append(self.reach(plant, obj, theta, rng, k))
            if progress:
                progress(k, trials)
        self.plant_calls_ = plant.moves
        self.objects_ = np.reshape(objects, (-1, 3))
        self.starts_ = np.reshape(starts, (-1, 3))
        return self

    def setup(self, plant: Workcell, rng: np.random.Generator) -> None:
        """Anything to build before the first trial."""

    def reach(
        self, plant: Workcell, obj: np.ndarray, theta: np.ndarray, rng: np.random.Generator, trial: int
    ) -> Outcome:
        raise NotImplementedError

    # -- shared pieces of a reach ----------------------------------------------------------------
    def servo(
        self, plant: Workcell, obj: np.ndarray, theta: np.ndarray, rng: np.random.Generator, next_posture
    ) -> Outcome:
        """A reach by a controller that does not learn: look, and while the sphere is seen and
        not at the goal, move to ``next_posture(camera, features, theta)`` (None: give up)."""
        cam = plant.sensor
        s = cam.features(theta, plant.hand(theta), obj, rng)
        for step in range(self.config.max_steps):
            if np.isnan(s).any() or self.done(cam, s):
                return self.outcome(plant, obj, theta, s, step, not np.isnan(s).any())
            new = next_posture(cam, s, theta)
            if new is None:
                return self.outcome(plant, obj, theta, s, step, False)
            theta = new
            s = cam.features(theta, plant.act(theta), obj, rng)
        return self.outcome(plant, obj, theta, s, self.config.max_steps, self.seen_and_done(cam, s))

    def seen_and_done(self, cam: HandCamera, s: np.ndarray) -> bool:
        return bool(np.isfinite(s).all() and self.done(cam, s))

    def done(self, cam: HandCamera, s: np.ndarray) -> bool:
        cfg = self.config
        return bool(
            np.all(np.abs(s[:2] - cam.centre) <= cfg.tol_px) and abs(s[2] - cam.goal_radius_px) <= cfg.size_tol_px
        )

    def outcome(
        self, plant: Workcell, obj: np.ndarray, theta: np.ndarray, s: np.ndarray, steps: int, success: bool
    ) -> Outcome:
        cam = plant.sensor
        lost = bool(np.isnan(s).any())
        img = float("nan") if lost else float(np.linalg.norm(s[:2] - cam.centre))
        goal = obj + np.array([0.0, 0.0, cam.goal_depth])
        hand_err = float(1000.0 * np.linalg.norm(plant.hand(theta) - goal))
        return Outcome(success, steps, lost, img, hand_err, np.array(theta, dtype=float))

    # -- measurement ---------------------------------------------------------------------------
    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        """The metrics read off the trial record (learning happened inside the trials)."""
        t = self.trials_
        success = np.array([o.success for o in t], dtype=float)
        steps = np.array([o.steps for o in t], dtype=float)
        lost = np.array([o.lost for o in t], dtype=float)
        img = np.array([o.img_err_px for o in t])
        hand = np.array([o.hand_err_mm for o in t])
        N = len(t)
        end = self.perturbed_at_ - 1 if self.perturbed_at_ else N  # the steady state before any change
        ok_hand = hand[:end][(success > 0)[:end]]

        def span(a: int, b: int) -> slice:
            """Trials a..b (1-based, inclusive); for a run too short, its last b - a + 1 trials."""
            if a > N:
                a, b = max(1, N - (b - a)), N
            return slice(a - 1, min(b, N))

        def rate(a: int, b: int) -> float:  # success over trials a..b
            return float(success[span(a, b)].mean())

        def steps_over(a: int, b: int) -> float:  # mean steps of the successful reaches a..b
            part = steps[span(a, b)][success[span(a, b)] > 0]
            return float(part.mean()) if part.size else float(self.config.max_steps)

        steady_from = max(1, end - max(10, end // 5) + 1)
        metrics = {
            "success_rate": float(success.mean()),
            "success_rate_from_5": rate(5, N),
            "success_rate_50_100": rate(50, 100),
            "steps_31_40": steps_over(31, 40),
            "steps_steady": steps_over(steady_from, end),
            "lost_rate": float(lost.mean()),
            "final_img_err_px_mean": float(np.nanmean(img)) if np.isfinite(img).any() else float("nan"),
            "hand_err_median_mm": float(np.median(ok_hand)) if ok_hand.size else float("nan"),
            "hand_err_p95_mm": float(np.percentile(ok_hand, 95)) if ok_hand.size else float("nan"),
            "plant_calls": float(self.plant_calls_),
        }
        if self.perturbed_at_:
            T, w = self.perturbed_at_, self.config.window
            moving = [rate(k - w + 1, k) for k in range(T + w - 1, N + 1)]
            back = next((i for i, r in enumerate(moving) if r >= 0.95), None)
            metrics.update(
                {
                    "success_rate_before_perturb": rate(max(1, T - 50), T - 1),
                    "success_rate_50_after_perturb": rate(T, T + 49),
                    "recover_trials": float(w + back if back is not None else N - T + 1),
                    "recovered": float(back is not None),
                }
            )
        history = {
            "trial": np.arange(1, N + 1, dtype=float),
            "success": success,
            "steps": steps,
            "lost": lost,
            "final_img_err_px": img,
            "hand_err_mm": hand,
        }
        arrays = {  # every reach: where the object was, where the arm started and ended
            "objects": self.objects_,
            "start_postures": self.starts_,
            "final_postures": np.reshape([o.theta for o in t], (-1, 3)),
        }
        return Evaluation(metrics, history=history, arrays=arrays)


def start_posture(plant: Workcell, model, obj: np.ndarray, cfg: TrialConfig, rng: np.random.Generator) -> np.ndarray:
    """A random posture with the sphere in view: the hand above it, higher than the goal by a
    random amount and off to the side by part of the field of view (found with the model's
    inverse kinematics, front elbow up: the experimenter setting up a trial)."""
    cam = plant.sensor
    half_fov = min(cam.width_px, cam.height_px) / 2.0 / cam.focal_px
    for _ in range(1000):
        depth = cam.goal_depth + rng.uniform(*cfg.start_depth)
        r = cfg.start_offset * half_fov * depth * np.sqrt(rng.uniform())
        phi = rng.uniform(0, 2 * np.pi)
        hand = obj + np.array([r * np.cos(phi), r * np.sin(phi), depth])
        sols, valid = model.ik(hand)
        if valid[0]:
            theta = sols[0]
            if np.isfinite(cam.features(theta, plant.hand(theta), obj, rng)).all():
                return theta
    raise Stalled(
        f"no start posture with the object at {np.round(obj, 3).tolist()} in view in 1000 tries: is the workspace "
        "within reach at the start heights (start_depth), and the object in the camera's field of view?"
    )
