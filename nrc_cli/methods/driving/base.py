"""What the road-following controllers share (section 8.3.2; Pomerleau 1989): the held-out
views they are judged on open loop, the drive they are judged on closed loop, and the report.

A controller is a fresh object per drive with ``step(camera, laser) -> curvature`` (and the
network's output row, for the pictures); the oracle is told the true road instead of looking.

Open loop: ``evaluate.n_targets`` views of the held-out roads, each from a random point with
the car U(-1.5, 1.5) m off the centre line and turned U(-12, 12) degrees, lit afresh: the
fraction of predictions within 1 and within 2 output units of the teacher's curvature (one unit
is 2 kappa_max / (units - 1)), against a constant predictor (the training labels' median).

Closed loop: the car drives the held-out roads in turn at the plant's speed until ``drive_km``
are driven, the controller steering from its retinas at the control rate; an intervention
(more than off_road_m off the centre line) puts it back and costs 6 s of autonomy:
autonomy = 1 - 6 N / T, T the driving time (PilotNet's measure, Bojarski et al. 2016). The
lateral offset is sampled every frame.
"""

from __future__ import annotations

import math
import time
from typing import ClassVar

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.errors import Stalled
from nrc_cli.methods.base import Evaluation, Method
from nrc_cli.nets.hill import Hill
from nrc_cli.plants.driving.road_vehicle import RoadVehicle, View
from nrc_cli.registry import Config

#: The perturbations of the open-loop test views (and of ALVINN's training views).
OFFSET_M, HEADING_DEG = 1.5, 12.0
#: What an intervention costs in PilotNet's autonomy measure, s.
INTERVENTION_S = 6.0

CLOSED_METRICS = (
    "interventions_per_km",
    "autonomy",
    "offset_mean_m",
    "offset_rms_m",
    "offset_p95_m",
    "crashes_per_km",
    "km_driven",
)
OPEN_METRICS = ("within_1_unit", "within_2_units", "constant_within_2_units", "kappa_rms_error")


class DrivingConfig(Config):
    """What every road-following controller's run shares: the output code it is scored in and
    the closed-loop drive."""

    units: int = Field(45, ge=5, le=1000, description="Output units over the curvature range (the score's unit).")
    kappa_max: PositiveFloat = Field(0.15, le=10, description="The units span -kappa_max..+kappa_max, 1/m.")
    closed_loop: bool = Field(True, description="Drive the held-out roads closed loop (else open loop only).")
    drive_km: float = Field(
        10.0,
        ge=0.1,
        le=10_000,
        description="Closed loop: km driven over the held-out roads (0.1 at least: less is too little driving to "
        "measure interventions per km or autonomy).",
    )
    gif_frames: int = Field(
        60, ge=0, le=2000, description="Frames of the first drive kept for the animation (about 40 ms each to draw)."
    )


def check_driving(plant_config, config) -> str | None:
    if config.closed_loop and config.drive_km > plant_config.test_roads * plant_config.road_km:
        return (
            f"method.drive_km: {config.drive_km:g} km is more than the {plant_config.test_roads} held-out roads of "
            f"{plant_config.road_km:g} km hold; raise plant.test_roads or plant.road_km"
        )
    return None


def perturbed_views(plant: RoadVehicle, split: str, roads: int, n: int, rng: np.random.Generator,
                    offset_m: float = OFFSET_M, heading_deg: float = HEADING_DEG) -> list[View]:  # fmt: skip
    """n views from random points of the split's first ``roads`` roads, the car perturbed."""
    worlds = [plant.world(split, k) for k in range(roads)]
    views = []
    for _ in range(n):
        w = worlds[int(rng.integers(roads))]
        i = int(rng.integers(int(10 / w.road.ds), len(w.road.s) - int(20 / w.road.ds)))
        off = rng.uniform(-offset_m, offset_m)
        he = math.radians(rng.uniform(-heading_deg, heading_deg))
        views.append(w.view(i, off, he, rng))
    return views


#: What a frame costs (measured here with the suite running beside, so a generous figure): a
#: camera pixel rendered and lit, a laser beam cast, a 50 Hz physics step of the car, a road
#: of the world built (per km).
PIXEL_S, BEAM_S, PHYSICS_S, WORLD_KM_S = 5e-6, 6e-6, 90e-6, 0.015
#: The memory a built road takes per km (centre line, trees, lighting, its pymunk space;
#: measured with tracemalloc, with a margin).
ROAD_KM_BYTES = 4e6


def frames_work(spec, looks: bool, training_views: int = 0) -> list[tuple[float, str]]:
    """The frames a run renders and drives: its training views, the open-loop test views (if it
    looks), the closed-loop drive (drive_km at the set speed and control rate), and the roads
    its world builds."""
    p, c = spec.plant, spec.method
    render = PIXEL_S * p.camera_rows * p.camera_cols + BEAM_S * p.laser_rows * p.laser_cols
    physics = PHYSICS_S * max(1, round(50 / p.control_hz))
    terms = [((p.train_roads * bool(training_views) + p.test_roads) * p.road_km * WORLD_KM_S, "building the roads")]
    if training_views:
        terms.append((training_views * render, f"{training_views:,} training views"))
    if looks:
        terms.append((spec.evaluate.n_targets * render, f"evaluate.n_targets = {spec.evaluate.n_targets:,} test views"))
    if c.closed_loop:
        frames = c.drive_km * 1000 / p.speed * p.control_hz
        what = f"{frames:,.0f} control frames ({c.drive_km:g} km at {p.speed:g} m/s, {p.control_hz:g} Hz)"
        terms.append((frames * (physics + render * looks), what))
    return terms


class DrivingMethod(Method):
    """A controller of the road-vehicle plant; subclasses make the controller (``controller``)
    and, if they read retinas, predict open loop (``predict``)."""

    plants = ("road-vehicle",)
    sensors = ("camera", "laser")
    budget_unit = "training views"
    quick_caps: ClassVar[dict[str, float]] = {"drive_km": 0.3, "gif_frames": 5}
    quick_targets = 100
    seeded = "the roads (the plant's stream), the training and the test views, pixel and laser noise"
    figures: ClassVar[tuple[str, ...]] = ("road",)
    check = staticmethod(check_driving)
    #: Whether it is scored open loop (the oracle is not: it does not look).
    looks: ClassVar[bool] = True

    @classmethod
    def config_metrics(cls, config) -> tuple[str, ...]:
        return CLOSED_METRICS if config.closed_loop else ()

    @classmethod
    def work(cls, spec) -> list[tuple[float, str]]:
        return frames_work(spec, cls.looks)

    @classmethod
    def memory(cls, spec) -> list[tuple[float, str]]:
        """The held-out roads are built at once (their centre lines, trees and pymunk spaces),
        and the open-loop test views are all kept (both retinas, as floats)."""
        p, n = spec.plant, spec.evaluate.n_targets
        view = 8.0 * (p.camera_rows * p.camera_cols + p.laser_rows * p.laser_cols) + 500
        return [
            (p.test_roads * p.road_km * ROAD_KM_BYTES, f"{p.test_roads:,} held-out roads"),
            (n * view * cls.looks, f"evaluate.n_targets = {n:,} test views"),
        ]

    def hill(self) -> Hill:
        return Hill(self.config.units, self.config.kappa_max)

    def controller(self, rng: np.random.Generator):
        raise NotImplementedError

    def predict(self, views: list[View]) -> np.ndarray:
        """The curvatures it would command from these views, (N,)."""
        raise NotImplementedError

    def constant_kappa(self) -> float:
        """What a constant predictor answers: the median of what it learned on (0 if nothing)."""
        return 0.0

    # -- measurement -----------------------------------------------------------------------------------
    def evaluate(self, plant: RoadVehicle, rng: np.random.Generator, n: int) -> Evaluation:
        cfg = self.config
        metrics: dict[str, float] = {}
        arrays: dict[str, np.ndarray] = {}
        timings: dict[str, float] = {}
        warnings: list[str] = []
        hill = self.hill()
        if self.looks:
            views = perturbed_views(plant, "test", plant.config.test_roads, n, rng)
            kappa = np.array([v.kappa for v in views])
            t0 = time.perf_counter()
            pred = self.predict(views)
            timings["predict_ms_per_view"] = 1e3 * (time.perf_counter() - t0) / max(1, n)
            off = np.abs(hill.position(pred) - hill.position(kappa))
            const = np.abs(hill.position(np.full(n, self.constant_kappa())) - hill.position(kappa))
            metrics |= {
                "within_1_unit": float(np.mean(off <= 1.0)),
                "within_2_units": float(np.mean(off <= 2.0)),
                "constant_within_2_units": float(np.mean(const <= 2.0)),
                "kappa_rms_error": float(np.sqrt(np.mean((pred - kappa) ** 2))),
            }
            arrays |= {"test_kappa_pred": np.stack([kappa, pred], axis=1),
                       "retina_strip": np.stack([v.camera for v in views[:8]])}  # fmt: skip
            if np.mean(np.abs(kappa) > hill.kappa_max) > 0.01:
                warnings.append(
                    f"{100 * np.mean(np.abs(kappa) > hill.kappa_max):.1f}% of the test views' curvatures are beyond "
                    f"method.kappa_max ({hill.kappa_max:g} 1/m): they are scored at the end unit"
                )
        if cfg.closed_loop:
            drive = self.drive(plant, rng)
            metrics |= drive.pop("metrics")
            timings |= drive.pop("timings")
            arrays |= drive
        return Evaluation(metrics, arrays=arrays, timings=timings, warnings=warnings)

    def drive(self, plant: RoadVehicle, rng: np.random.Generator) -> dict:
        """Drive the held-out roads closed loop for ``drive_km``; the metrics, and the first
        road's path, interventions and animation frames."""
        cfg = self.config
        metres, frames, n_int, crashes, offsets = 0.0, 0, 0, 0, []
        path, marks, gif = [], [], {"camera": [], "laser": [], "output": [], "pose": []}
        sense_s = control_s = 0.0
        t_start = time.perf_counter()
        first = None
        for k in range(plant.config.test_roads):
            world = plant.world("test", k)
            first = first or world
            ctrl = self.controller(rng)
            # a drive that has not reached the road's end in three times the frames it needs at speed has stalled
            limit = 3 * world.road.length / plant.config.speed * plant.config.control_hz + 100
            road_frames = 0
            while not world.at_end and metres + world.metres < cfg.drive_km * 1000:
                road_frames += 1
                if road_frames > limit:
                    raise Stalled(
                        f"the car made no headway on held-out road {k}: {world.metres:.0f} m in {road_frames - 1:,} "
                        f"frames at {plant.config.speed:g} m/s"
                    )
                t0 = time.perf_counter()
                cam, las = world.sense(rng) if self.looks else (None, None)
                t1 = time.perf_counter()
                kappa = ctrl.step(cam, las, world)
                control_s += time.perf_counter() - t1
                sense_s += t1 - t0
                if k == 0 and len(gif["pose"]) < cfg.gif_frames and self.looks:
                    gif["camera"].append(cam)
                    gif["laser"].append(las)
                    gif["output"].append(ctrl.output if getattr(ctrl, "output", None) is not None else np.zeros(0))
                    gif["pose"].append(world.pose)
                pose = world.pose
                intervened = world.act(kappa)
                frames += 1
                offsets.append(abs(world.last_offset))
                if k == 0:
                    path.append(pose[:2])
                    if intervened:
                        marks.append(pose[:2])
            metres += world.metres
            n_int += world.interventions
            crashes += world.crashes
            if metres >= cfg.drive_km * 1000 - 1e-9:
                break
        wall = time.perf_counter() - t_start
        km = metres / 1000
        seconds = frames / plant.config.control_hz
        off = np.array(offsets)
        out = {
            "metrics": {
                "interventions_per_km": n_int / km if km else math.nan,
                "autonomy": 1.0 - INTERVENTION_S * n_int / seconds if seconds else math.nan,
                "offset_mean_m": float(off.mean()),
                "offset_rms_m": float(np.sqrt(np.mean(off**2))),
                "offset_p95_m": float(np.percentile(off, 95)),
                "crashes_per_km": crashes / km if km else math.nan,
                "km_driven": km,
            },
            "timings": {
                "drive_wall_s": wall,
                "control_frames_per_s": frames / wall if wall else math.nan,
                "sense_ms_per_frame": 1e3 * sense_s / max(1, frames),
                "control_ms_per_frame": 1e3 * control_s / max(1, frames),
            },
            "road_xy": first.road.xy[:: max(1, int(2 / first.road.ds))],
            "road_width": first.road.width[:: max(1, int(2 / first.road.ds))],
            "trees": first.trees,
            "driven_path": np.array(path).reshape(-1, 2),
            "interventions_xy": np.array(marks).reshape(-1, 2),
        }
        if gif["pose"]:
            out |= {f"gif_{key}": np.array(v) for key, v in gif.items()}
        return out


class Oracle:
    """Pure pursuit on the true road (the teacher itself): the ceiling of any controller."""

    output = None

    def step(self, camera, laser, world: RoadVehicle) -> float:
        return world.teacher()
