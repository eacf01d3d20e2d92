"""ALVINN's plant (section 8.3.2; Pomerleau 1989): a pymunk car on a generated winding road
lined with trees, seen through a camera retina and a laser range finder.

The world is drawn from the plant's own stream of the run's seed: the road (``road.py``), trees
beside it (pymunk static circles with heights), and nothing else moves. The car
(``vehicle.py``) is commanded with a steering curvature at the control rate (default 10 Hz,
five 50 Hz physics steps each) and drives at a set speed. More than ``off_road_m`` from the
centre line is an intervention: the car is put back on the centre line, heading along the
road, and the drive goes on; touching a tree is a crash (a pymunk collision handler counts
them). The cost counter is control frames.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Literal

import numpy as np
import pymunk
from pydantic import Field, PositiveFloat, model_validator

from nrc_cli.plants.base import Command, Perturbation, WearAndTear
from nrc_cli.plants.road import Road, pure_pursuit
from nrc_cli.plants.vehicle import Car, CarParams
from nrc_cli.registry import Config
from nrc_cli.sensors.laser import Laser
from nrc_cli.sensors.retina import Camera, Scene, light

TREE, CAR = 2, 1


@dataclass
class RoadVehicle(WearAndTear):
    """The road, the trees, the car and its two sensors; ``frames`` control frames so far."""

    cost_unit: ClassVar[str] = "control frames"
    kind: ClassVar[str] = "road-vehicle"

    road: Road
    car: Car
    camera: Camera
    laser: Laser
    trees: np.ndarray
    tree_heights: np.ndarray
    speed: float
    control_hz: float = 10.0
    off_road_m: float = 1.0
    lighting: str = "varied"
    frames: int = 0
    interventions: int = 0
    crashes: int = 0
    metres: float = 0.0
    index: int = 0
    pending: list[Perturbation] = field(default_factory=list)
    happened: list[tuple[int, Perturbation]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.heights = {}
        for (x, y), h in zip(self.trees, self.tree_heights, strict=True):
            shape = pymunk.Circle(self.car.space.static_body, 0.5, (float(x), float(y)))
            shape.collision_type = TREE
            self.car.space.add(shape)
            self.heights[shape] = float(h)
        self.car.shape.collision_type = CAR
        self.car.space.on_collision(CAR, TREE, begin=self._crash)
        self.scene = Scene(self.road, self.trees, np.full(len(self.trees), 0.5), self.tree_heights)
        self.start(0)

    def _crash(self, arbiter, space, data) -> None:
        self.crashes += 1

    @property
    def cost(self) -> int:
        return self.frames

    @property
    def command(self) -> Command:
        """The steering curvature, 1/m, within what the steering's angle limit allows."""
        k = math.tan(self.car.p.steer_max) / self.car.p.wheelbase
        return Command("steering curvature", "1/m", 1, np.array([-k]), np.array([k]))

    def reset(self, rng: np.random.Generator | None = None) -> RoadVehicle:
        self.frames = self.interventions = self.crashes = 0
        self.metres = 0.0
        self.start(0)
        return self

    def start(self, i: int, offset: float = 0.0, heading_error: float = 0.0) -> None:
        """Put the car at centre-line sample i, ``offset`` metres to the left, turned by
        ``heading_error``, at the set speed."""
        h = float(self.road.heading[i])
        x, y = self.road.xy[i] + offset * np.array([-math.sin(h), math.cos(h)])
        self.car.reset((float(x), float(y), h + heading_error), self.speed)
        self.car.shape.collision_type = CAR
        self.index = i

    def state(self) -> tuple[int, float]:
        """(nearest centre-line index, signed lateral offset, m)."""
        i, off = self.road.offset(np.array(self.car.pose[:2]), self.index)
        self.index = i
        return i, off

    def sense(self, rng: np.random.Generator | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The camera and laser retinas from where the car is. With ``lighting: varied`` and a
        generator, the frame's lighting is drawn: gain U(0.7, 1.3), contrast U(0.6, 1.4),
        Gaussian noise of 0.03 (``fixed``, or no generator: the rendering as it is)."""
        pose = self.car.pose
        img = self.camera.render(self.scene, pose)
        if self.lighting == "varied" and rng is not None:
            img = light(img, rng, rng.uniform(0.7, 1.3), rng.uniform(0.6, 1.4), 0.03)
        return img, self.laser.scan(self.car.space, pose, self.heights, pymunk.ShapeFilter(group=Car.GROUP))

    def teacher(self, lookahead: float = 7.0) -> float:
        """The curvature pure pursuit on the true road commands from here."""
        return pure_pursuit(self.road, np.array(self.car.pose[:2]), self.car.pose[2], lookahead, self.index)

    def drive(self, kappa: float) -> bool:
        """One control frame: steer for curvature ``kappa``, step the physics; an intervention
        (too far off the road) puts the car back and returns True. Counted."""
        self.apply_due()
        before = np.array(self.car.pose[:2])
        steps = max(1, round(1.0 / (self.control_hz * self.car.p.dt)))
        for _ in range(steps):
            self.car.step(self.car.steer_for(kappa))
        self.frames += 1
        self.metres += float(np.hypot(*(np.array(self.car.pose[:2]) - before)))
        i, off = self.state()
        if abs(off) > self.off_road_m:
            self.interventions += 1
            self.start(min(i, len(self.road.s) - 2))
            return True
        return False

    @property
    def at_end(self) -> bool:
        return self.index >= len(self.road.s) - int(20 / self.road.ds)


class RoadVehicleConfig(Config):
    """A pymunk car on a generated wooded road, a camera and a laser retina (Pomerleau 1989)."""

    name: ClassVar[str] = "road-vehicle"
    summary: ClassVar[str] = "a pymunk car on a generated winding wooded road, camera and laser retinas"
    reference: ClassVar[str] = "ch. 8.3.2, fig. 8.9; Pomerleau 1989"
    example_wear: ClassVar[dict | None] = None

    kind: Literal["road-vehicle"]
    road_km: PositiveFloat = Field(2.0, le=1000, description="Length of the road, km.")
    min_radius_m: PositiveFloat = Field(25.0, le=1e4, description="Tightest bend's radius, m.")
    width_m: tuple[PositiveFloat, PositiveFloat] = Field(
        (4.0, 6.0), description="The road's width varies in this range, m."
    )
    trees_per_km: float = Field(100.0, ge=0, le=10_000, description="Trees beside the road, per km.")
    speed: PositiveFloat = Field(8.0, le=60, description="The car's set speed, m/s.")
    control_hz: PositiveFloat = Field(10.0, le=1000, description="Control frames per second.")
    off_road_m: PositiveFloat = Field(1.0, le=100, description="An intervention beyond this lateral offset, m.")
    camera_rows: int = Field(30, ge=1, le=1000, description="Rows of the camera retina.")
    camera_cols: int = Field(32, ge=1, le=1000, description="Columns of the camera retina.")
    laser_rows: int = Field(8, ge=1, le=1000, description="Rows of the laser retina.")
    laser_cols: int = Field(32, ge=1, le=1000, description="Columns of the laser retina.")
    lighting: Literal["fixed", "varied"] = Field("varied", description="Lighting per frame: fixed, or varied.")
    layout_seed: int | None = Field(None, ge=0, lt=2**63, description="The world's own seed; default the run's.")

    @model_validator(mode="after")
    def _fits(self) -> RoadVehicleConfig:
        lo, hi = self.width_m
        if lo > hi:
            raise ValueError("width_m: give (narrowest, widest)")
        if lo < CarParams().width:
            raise ValueError(f"width_m: a road of {lo:g} m is narrower than the car ({CarParams().width:g} m)")
        return self

    def build(self, perturb: Sequence = (), rng: np.random.Generator | None = None) -> RoadVehicle:
        seed = self.layout_seed if self.layout_seed is not None else (rng or np.random.default_rng(0)).integers(2**63)
        gen = np.random.default_rng(seed)
        road = Road.generate(gen, self.road_km * 1000, self.min_radius_m, width_m=self.width_m)
        n = int(self.trees_per_km * self.road_km)
        i = gen.integers(0, len(road.s), size=n)
        side = gen.choice([-1.0, 1.0], size=n)
        h = road.heading[i]
        gap = road.width[i] / 2 + gen.uniform(2.0, 8.0, size=n)
        trees = road.xy[i] + np.stack([-np.sin(h), np.cos(h)], axis=1) * (side * gap)[:, None]
        car = Car(CarParams(), (0.0, 0.0, 0.0), self.speed)
        return RoadVehicle(
            road,
            car,
            Camera(rows=self.camera_rows, cols=self.camera_cols),
            Laser(rows=self.laser_rows, cols=self.laser_cols),
            trees,
            gen.uniform(5.0, 12.0, size=n),
            self.speed,
            self.control_hz,
            self.off_road_m,
            self.lighting,
            pending=list(perturb),
        )
