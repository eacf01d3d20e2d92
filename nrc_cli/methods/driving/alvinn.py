"""ALVINN, the Autonomous Land Vehicle In a Neural Network (Pomerleau 1989; section 8.3.2,
figure 8.9): a network that steers a car along a road from a camera retina and a laser range
finder retina.

The network of figure 8.9: the 30 x 32 camera retina (each image normalised to zero mean and
unit spread, so the lighting's gain and offset drop out), the 8 x 32 laser retina (activations
in [0, 1], growing with closeness) and one road-intensity feedback unit (1,217 inputs) feed 29
hidden units, which feed 45 steering units and one road-intensity unit. The steering units
stand for curvatures from sharp left to sharp right; the target of a view is a Gaussian hill
centred on the correct curvature (Pomerleau's 9-unit profile, ``nets/hill.py``), and the
command is read off the hill's peak. The road-intensity unit learns whether the road is lighter
than its verge and is fed back on the next frame (in training the true answer is the input,
withheld a quarter of the time).

Training is back-propagation (eq. 4.14) of the squared error, on ``budget.trials`` views
(the book's 1,200) each presented ``epochs`` times (the book's 40). The correct curvature is
the teacher's: pure pursuit to the centre line ``lookahead_m`` ahead (7 m, as ALVINN's
trainer), from views taken with the car off the centre line and turned (``views: perturbed``),
so that the network learns to recover and not only to follow; ``views: centred`` trains on a
perfect driver's views alone (the classic failure of behaviour cloning). Then it drives the
held-out roads closed loop.
"""

from __future__ import annotations

import math
import time
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.errors import Diverged, Stalled
from nrc_cli.methods.base import Evaluation, collapse_reason
from nrc_cli.methods.driving.base import (
    HEADING_DEG,
    OFFSET_M,
    OPEN_METRICS,
    ROAD_KM_BYTES,
    DrivingConfig,
    DrivingMethod,
    frames_work,
)
from nrc_cli.nets.mlp import MLP
from nrc_cli.nets.optim import SGD, Adam
from nrc_cli.plants.driving.road_vehicle import RoadVehicle, View

TRAINING_METRICS = ("train_within_2_units", "final_loss", "saturated_fraction")


class AlvinnConfig(DrivingConfig):
    """The network of figure 8.9 and how it is trained."""

    kind: Literal["alvinn"]
    hidden: int = Field(29, ge=1, le=10_000, description="Hidden units (the book's 29).")
    epochs: int = Field(40, ge=1, le=10_000, description="Presentations of each training view (the book's 40).")
    lr: PositiveFloat = Field(
        1e-3, le=10, description="Learning rate (Adam's step; 3e-3 saturates most tanh hidden units)."
    )
    optimiser: Literal["adam", "sgd"] = Field("adam", description="Adam, or SGD with momentum 0.9.")
    batch: int = Field(16, ge=1, le=100_000, description="Views per update.")
    hidden_bias_lr: PositiveFloat = Field(
        30.0, le=1e4, description="Factor on the hidden biases' learning rate (see the README: the laser's artefact)."
    )
    views: Literal["perturbed", "centred"] = Field(
        "perturbed", description="Training views off the centre line and turned, or a perfect driver's only."
    )
    offset_m: float = Field(OFFSET_M, ge=0, le=20, description="Perturbed views: lateral offsets up to this, m.")
    heading_deg: float = Field(HEADING_DEG, ge=0, le=90, description="Perturbed views: heading errors up to this.")
    laser: Literal["on", "off", "shuffled", "constant"] = Field(
        "on", description="The laser retina: on, off (camera only), shuffled across views, or constant 0.5."
    )
    feedback: bool = Field(True, description="The road-intensity output fed back as an input.")
    mirror: bool = Field(False, description="Also train on every view mirrored (curvature negated).")
    order: Literal["shuffled", "sequential"] = Field(
        "shuffled", description="Views drawn at random, or taken along each road in turn and presented in that order."
    )
    curves: Literal["natural", "rare"] = Field(
        "natural", description="rare: four in five views on a bend are dropped (curves under-represented)."
    )
    looks: Literal["view", "road"] = Field(
        "view",
        description="view: each training view's road drawn with a look of its own (as Pomerleau's simulator drew "
        "each image); road: the look of the training road it is taken on.",
    )
    polarity: Literal["natural", "balanced"] = Field(
        "natural", description="balanced: half the views from roads lighter than their verge, half darker."
    )

    retired: ClassVar[dict[str, str]] = {
        "baselines": "the road follower and the oracle are methods of their own (road-follower, "
        "pure-pursuit-oracle) and drive the same roads on the same seed; configs/alvinn-baselines.yaml runs them "
        "beside the network"
    }


class Alvinn(DrivingMethod):
    name = "alvinn"
    config_model = AlvinnConfig
    summary = "a 1217-29-46 network steers the car from camera and laser retinas (Gaussian-hill output)"
    reference = "ch. 8.3.2, fig. 8.9; Pomerleau 1989"
    metrics = OPEN_METRICS + TRAINING_METRICS
    learns = True
    default_trials = 1200
    quick_trials = 200
    quick_caps: ClassVar[dict[str, float]] = {**DrivingMethod.quick_caps, "epochs": 10}
    figures: ClassVar[tuple[str, ...]] = ("road", "learning_curve")

    @classmethod
    def memory(cls, spec) -> list[tuple[float, str]]:
        per_view = 8.0 * (
            spec.plant.camera_rows * spec.plant.camera_cols + spec.plant.laser_rows * spec.plant.laser_cols
        )
        views = spec.budget.trials * (2 if spec.method.mirror else 1)
        roads = spec.plant.train_roads * spec.plant.road_km * ROAD_KM_BYTES  # built at once to take views on
        return [
            (3 * per_view * views, f"{views:,} training views and their inputs"),
            (roads, f"{spec.plant.train_roads:,} training roads of {spec.plant.road_km:g} km"),
            *super().memory(spec),
        ]

    #: A training view presented once to the network of 29 hidden units (forward, backward, update).
    present_s: ClassVar[float] = 30e-6

    @classmethod
    def work(cls, spec) -> list[tuple[float, str]]:
        c = spec.method
        views = spec.budget.trials * (2 if c.mirror else 1)
        learning = views * c.epochs * cls.present_s * c.hidden / 29
        return [*frames_work(spec, True, spec.budget.trials), (learning, f"{views:,} views x {c.epochs} epochs")]

    # -- the network's inputs ------------------------------------------------------------------------------
    def inputs(self, camera: np.ndarray, laser: np.ndarray, feedback: np.ndarray) -> np.ndarray:
        """(N, n_in): each camera image normalised, the laser as the setting says, the feedback unit."""
        cam = camera.reshape(len(camera), -1)
        cam = (cam - cam.mean(axis=1, keepdims=True)) / (cam.std(axis=1, keepdims=True) + 0.02)
        parts = [cam]
        if self.config.laser == "constant":
            parts.append(np.full((len(laser), laser[0].size), 0.5))
        elif self.config.laser != "off":
            parts.append(laser.reshape(len(laser), -1))
        if self.config.feedback:
            parts.append(np.asarray(feedback, float).reshape(-1, 1))
        return np.hstack(parts)

    # -- learning ------------------------------------------------------------------------------------------
    def fit(self, plant: RoadVehicle, rng: np.random.Generator, trials: int, progress=None) -> Alvinn:
        cfg = self.config
        if trials < 1:
            raise Stalled("budget.trials is 0: ALVINN has no training view to learn from (the book's budget: 1,200)")
        hill = self.hill()
        t0 = time.perf_counter()
        views = self.training_views(plant, int(trials), rng)
        cam = np.stack([v.camera for v in views])
        las = np.stack([v.laser for v in views])
        kappa = np.array([v.kappa for v in views])
        lighter = np.array([1.0 if v.lighter else -1.0 for v in views])
        if cfg.mirror:
            cam, las = np.concatenate([cam, cam[:, :, ::-1]]), np.concatenate([las, las[:, :, ::-1]])
            kappa, lighter = np.concatenate([kappa, -kappa]), np.concatenate([lighter, lighter])
        if cfg.laser == "shuffled":
            las = las[rng.permutation(len(las))]
        self.laser_bank_ = las.copy()  # what a shuffled laser is drawn from in closed loop
        self.views_s_ = time.perf_counter() - t0
        target = np.hstack([hill.encode(kappa), lighter[:, None]])
        n = len(kappa)
        self.net_ = MLP([self.inputs(cam[:1], las[:1], [0.0]).shape[1], cfg.hidden, cfg.units + 1], rng,
                        hidden="tanh", output="tanh")  # fmt: skip
        scale = np.ones_like(self.net_.flat)
        n_in = self.net_.sizes[0]
        scale[n_in * cfg.hidden : n_in * cfg.hidden + cfg.hidden] = cfg.hidden_bias_lr  # b_1, the hidden biases
        opt = Adam(self.net_.params, lr_scale=[scale]) if cfg.optimiser == "adam" else SGD(self.net_.params, 0.9)
        history = {"epoch": [], "loss": [], "train_within_2_units": []}
        t1 = time.perf_counter()
        x = self.inputs(cam, las, lighter)  # the retinas' part once; the feedback column per epoch
        seen = np.empty((n, cfg.units + 1))
        for epoch in range(cfg.epochs):
            # the feedback input: the true road intensity, withheld (0) a quarter of the time
            if cfg.feedback:
                x[:, -1] = np.where(rng.random(n) < 0.25, 0.0, lighter)
            order = rng.permutation(n) if cfg.order == "shuffled" else np.arange(n)
            total = 0.0
            for start in range(0, n, cfg.batch):
                b = order[start : start + cfg.batch]
                y, trace = self.net_.forward(x[b])
                seen[b] = y
                err = y - target[b]
                total += float(np.sum(err * err))
                grads, _ = self.net_.backward(trace, err / len(b))
                opt.step(grads, cfg.lr)
            loss = total / (n * (cfg.units + 1))
            if not math.isfinite(loss) or self.net_.weight_norm() > 1e6:
                raise Diverged(f"training diverged in epoch {epoch + 1} (loss {loss:.3g}); lower method.lr")
            history["epoch"].append(epoch + 1)
            history["loss"].append(loss)
            # each view's answer as it was presented in this epoch (before its own update)
            history["train_within_2_units"].append(float(np.mean(hill.units_off(seen[:, : cfg.units], kappa) <= 2)))
            if progress:
                progress(epoch + 1, cfg.epochs)
        self.train_s_ = time.perf_counter() - t1
        self.history_ = {k: np.array(v) for k, v in history.items()}
        self.kappa_median_ = float(np.median(kappa))
        self.saturated_ = self.net_.saturated_fraction(self.inputs(cam[:200], las[:200], lighter[:200]))
        return self

    def training_views(self, plant: RoadVehicle, n: int, rng: np.random.Generator) -> list[View]:
        """The training views: from the training roads, at random points (``order: shuffled``)
        or along each road in turn (``sequential``), perturbed or centred, with bends dropped
        (``curves: rare``) and polarity balanced as the settings say."""
        cfg = self.config
        k = plant.config.train_roads
        worlds = [plant.world("train", j) if j else plant for j in range(k)]
        off_m, head = (cfg.offset_m, cfg.heading_deg) if cfg.views == "perturbed" else (0.0, 0.0)
        lighter = np.array([w.look.lighter for w in worlds])
        weights = np.full(k, 1.0 / k)
        if cfg.polarity == "balanced" and 0 < lighter.sum() < k:
            weights = np.where(lighter, 0.5 / lighter.sum(), 0.5 / (~lighter).sum())
        margin = int(10 / worlds[0].road.ds), int(20 / worlds[0].road.ds)
        if cfg.order == "sequential":  # the roads in turn, the views evenly along each, in order
            per = np.bincount(rng.choice(k, size=n, p=weights), minlength=k)
            spots = [
                (j, int(i))
                for j in range(k)
                for i in np.linspace(margin[0], len(worlds[j].road.s) - margin[1], per[j], endpoint=False)
            ]
        else:
            spots = []
        views = []
        while len(views) < n:
            if spots:
                j, i = spots[len(views)]
            else:
                j = int(rng.choice(k, p=weights))
                i = int(rng.integers(margin[0], len(worlds[j].road.s) - margin[1]))
                if cfg.curves == "rare" and abs(worlds[j].road.curvature[i]) > 0.01 and rng.random() < 0.8:
                    continue
            off = rng.uniform(-off_m, off_m)
            he = math.radians(rng.uniform(-head, head))
            look = None
            if cfg.looks == "view":
                look = worlds[j].new_look(rng)
                while cfg.polarity == "balanced" and look.lighter != (len(views) % 2 == 0):
                    look = worlds[j].new_look(rng)  # lighter and darker roads in turn
            views.append(worlds[j].view(i, off, he, rng, look))
        return views

    # -- using it -----------------------------------------------------------------------------------------
    def predict(self, views: list[View]) -> np.ndarray:
        """Open loop: each view's command, the feedback unit given the network's own answer on
        the view first seen without it (as the first frame of a drive is)."""
        cam = np.stack([v.camera for v in views])
        las = self._laser(np.stack([v.laser for v in views]), np.random.default_rng(0))
        first = self.net_(self.inputs(cam, las, np.zeros(len(views))))
        y = self.net_(self.inputs(cam, las, first[:, -1]))
        return self.hill().decode(y[:, : self.config.units])

    def _laser(self, laser: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """A shuffled laser reads another view's scan (from the training views)."""
        if self.config.laser != "shuffled":
            return laser
        return self.laser_bank_[rng.integers(len(self.laser_bank_), size=len(laser))]

    def constant_kappa(self) -> float:
        return self.kappa_median_

    def controller(self, rng: np.random.Generator) -> Driver:
        return Driver(self, rng)

    def evaluate(self, plant: RoadVehicle, rng: np.random.Generator, n: int) -> Evaluation:
        out = super().evaluate(plant, rng, n)
        out.metrics |= {
            "train_within_2_units": float(self.history_["train_within_2_units"][-1]),
            "final_loss": float(self.history_["loss"][-1]),
            "saturated_fraction": self.saturated_,
        }
        out.history = self.history_
        out.timings |= {"views_s": self.views_s_, "training_s": self.train_s_}
        pred = out.arrays.get("test_kappa_pred")
        spread = float(np.std(pred[:, 1]) / max(np.std(pred[:, 0]), 1e-12)) if pred is not None else None
        out.collapsed = collapse_reason(saturated=self.saturated_) or (
            f"the network answers nearly the same curvature for every view (spread {spread:.3g} of the teacher's)"
            if spread is not None and spread < 0.05
            else None
        )
        return out


class Driver:
    """ALVINN at the wheel: each frame the retinas and the last road-intensity answer in, the
    hill's peak out."""

    def __init__(self, method: Alvinn, rng: np.random.Generator) -> None:
        self.m, self.rng, self.hill = method, rng, method.hill()
        self.feedback = 0.0
        self.output: np.ndarray | None = None

    def step(self, camera: np.ndarray, laser: np.ndarray, world: RoadVehicle) -> float:
        m = self.m
        x = m.inputs(camera[None], m._laser(laser[None], self.rng), [self.feedback])
        y = m.net_(x)[0]
        self.output, self.feedback = y[: m.config.units], float(y[-1])
        return float(self.hill.decode(self.output)[0])
