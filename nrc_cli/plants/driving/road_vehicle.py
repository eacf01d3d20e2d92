"""ALVINN's plant (section 8.3.2; Pomerleau 1989): a pymunk car on generated winding roads
lined with trees, seen through a camera retina and a laser range finder.

The world is drawn from the plant's own stream of the run's seed (or ``layout_seed``): a set
of ``train_roads`` roads to learn on and ``test_roads`` other roads to drive on (held out, each
from its own seed, so a road is the same whichever others are asked for). A road
(``road.py``) has its look (``Look``: road lighter or darker than its verge, shoulder, painted
edge lines, tree shadows), a row of trees each side (pymunk static circles with heights and
radii), and a lighting sequence: every ``light_every_m`` metres the gain, contrast, offset,
gradient and noise level are drawn anew from the road's own seed, so every controller driving a
road sees the same light; the pixel noise of a frame comes from the driver's stream.

The car (``vehicle.py``) is commanded with a steering curvature at the control rate (default
10 Hz, five 50 Hz physics steps each) and drives at a set speed. More than ``off_road_m`` from
the centre line is an intervention: the car is put back on the centre line, heading along the
road, and the drive goes on; touching a tree is a crash (counted by a pymunk collision
handler). The cost counter is rendered frames (training views and control frames), counted on
the plant the run built for every road of its world.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, ClassVar, Literal

import numpy as np
import pymunk
from pydantic import Field, PositiveFloat, model_validator

from nrc_cli.plants.base import Command, Perturbation, Traits, WearAndTear
from nrc_cli.plants.driving.road import Road, pure_pursuit
from nrc_cli.plants.driving.vehicle import Car, CarParams
from nrc_cli.registry import Config
from nrc_cli.sensors.laser import Laser
from nrc_cli.sensors.retina import LIGHTING, Camera, Look, Scene, light

TREE, CAR = 2, 1
#: The slowest set speed: below it the linear tyres of the bicycle model, stepped at 50 Hz, no
#: longer steer the car where it is told (the lateral dynamics' time constant m v / 2C falls
#: under the physics step, and under 0.5 m/s the slip angles are taken at 0.5 m/s), so even the
#: oracle wanders: measured over 1 km, its mean offset is 0.03 m at 1.4 and 1 m/s, 0.14 m at
#: 0.8 m/s, and at 0.5 m/s it leaves the road 7 times per km (hundreds at 0.1 m/s).
MIN_SPEED = 1.0
#: The largest retina side: the book's camera is 30 x 32, its laser 8 x 32; a frame costs its
#: pixels (a 128 x 128 camera about 15 times the book's).
MAX_RETINA = 128
#: The widest road, m (a motorway's carriageway is about 15).
MAX_WIDTH_M = 50.0
SPLITS = {"train": 1, "test": 2}


@dataclass
class View:
    """One frame: the camera and laser retinas, the teacher's curvature from there, whether the
    road is lighter than its verge, and the car's lateral offset and heading error."""

    camera: np.ndarray
    laser: np.ndarray
    kappa: float
    lighter: bool
    offset: float = 0.0
    heading_error: float = 0.0


@dataclass
class RoadVehicle(WearAndTear):
    """One road of the world with its trees, the car and its two sensors. ``world(split, k)``
    builds the others; counters (frames rendered, interventions, crashes) are the run's, on the
    plant it built."""

    cost_unit: ClassVar[str] = "rendered frames"
    kind: ClassVar[str] = "road-vehicle"
    traits: ClassVar[Traits] = Traits()

    config: RoadVehicleConfig
    seed: int
    road: Road
    look: Look
    car: Car
    camera: Camera
    laser: Laser
    trees: np.ndarray
    tree_radius: np.ndarray
    tree_heights: np.ndarray
    lights: np.ndarray  # (segments, 5): gain, contrast, offset, gradient, noise of each stretch
    root: RoadVehicle | None = None
    frames: int = 0
    interventions: int = 0
    crashes: int = 0
    metres: float = 0.0
    index: int = 0
    last_offset: float = 0.0
    pending: list[Perturbation] = field(default_factory=list)
    happened: list[tuple[int, Perturbation]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._wear = list(self.pending)  # as built, for reset
        self.heights = {}
        for (x, y), r, h in zip(self.trees, self.tree_radius, self.tree_heights, strict=True):
            shape = pymunk.Circle(self.car.space.static_body, float(r), (float(x), float(y)))
            shape.collision_type = TREE
            self.car.space.add(shape)
            self.heights[shape] = float(h)
        self.car.space.on_collision(CAR, TREE, begin=_crash, data={"plant": self})
        self.scene = Scene(self.road, self.trees, self.tree_radius, self.tree_heights, self.look)
        self.start(int(10 / self.road.ds))

    @property
    def speed(self) -> float:
        return self.config.speed

    @property
    def cost(self) -> int:
        return self.frames

    @property
    def command(self) -> Command:
        """The steering curvature, 1/m, within what the steering's angle limit allows."""
        k = math.tan(self.car.p.steer_max) / self.car.p.wheelbase
        return Command("steering curvature", "1/m", 1, np.array([-k]), np.array([k]))

    def _count(self, n: int = 1) -> None:
        (self.root or self).frames += n

    def world(self, split: Literal["train", "test"], k: int) -> RoadVehicle:
        """Road k of the training or the held-out roads (a new plant, counted on this one)."""
        root = self.root or self
        other = root.config.world(road_seed(root.seed, split, k))
        other.root = root
        return other

    def reset(self, rng: np.random.Generator | None = None) -> RoadVehicle:
        """The road as built: the car at its start, no frame rendered, its wear to come again."""
        self.frames = self.interventions = self.crashes = 0
        self.metres = 0.0
        self.pending, self.happened = list(self._wear), []
        self.start(int(10 / self.road.ds))
        return self

    # -- the car on the road ----------------------------------------------------------------------
    def start(self, i: int, offset: float = 0.0, heading_error: float = 0.0) -> None:
        """Put the car's centre at centre-line sample i, ``offset`` metres to the left, turned by
        ``heading_error``, at the set speed."""
        x, y, h = self.pose_at(i, offset, heading_error)
        self.car.reset((x, y, h), self.speed)
        self.car.shape.collision_type = CAR
        self.index = i

    def pose_at(self, i: int, offset: float = 0.0, heading_error: float = 0.0) -> tuple[float, float, float]:
        h = float(self.road.heading[i])
        x, y = self.road.xy[i] + offset * np.array([-math.sin(h), math.cos(h)])
        return float(x), float(y), h + heading_error

    @property
    def pose(self) -> tuple[float, float, float]:
        """The car's pose (x, y, heading): its centre, where the sensors are."""
        return self.car.pose

    def axle(self, pose: tuple[float, float, float]) -> np.ndarray:
        """The rear axle of a car at ``pose``: where pure pursuit steers from."""
        x, y, h = pose
        return np.array([x, y]) - self.car.p.rear * np.array([math.cos(h), math.sin(h)])

    def state(self) -> tuple[int, float]:
        """(nearest centre-line index, signed lateral offset of the car's centre, m)."""
        i, off = self.road.offset(np.array(self.car.pose[:2]), self.index)
        self.index = i
        return i, off

    def heading_error(self) -> float:
        return float((self.car.pose[2] - self.road.heading[self.index] + math.pi) % (2 * math.pi) - math.pi)

    # -- sensing -------------------------------------------------------------------------------------
    def lighting(self, s: float) -> np.ndarray:
        """The lighting of the stretch of road at arc length s (gain, contrast, offset,
        gradient, noise level)."""
        return self.lights[min(len(self.lights) - 1, int(s / self.config.light_every_m))]

    def render(
        self, pose, rng: np.random.Generator | None, lit: np.ndarray | None, look: Look | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The two retinas seen from ``pose``, the camera lit by ``lit`` (its pixel noise from
        rng), the road looking as ``look`` says (default its own)."""
        img = self.camera.render(self.scene, pose, look)
        if lit is not None and rng is not None:
            gain, contrast, offset, gradient, noise = lit
            img = light(img, rng, gain, contrast, noise, offset, gradient)
        scan = self.laser.scan(self.car.space, pose, self.heights, self.car.shape.filter)
        if self.config.laser_noise and rng is not None:
            scan = np.clip(scan + rng.normal(size=scan.shape) * self.config.laser_noise, 0.0, 1.0)
        self._count()
        return img, scan

    def sense(self, rng: np.random.Generator | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The camera and laser retinas from where the car is, lit as this stretch of road is
        (``lighting: fixed``, or no generator: the rendering as it is, no noise)."""
        lit = None if self.config.lighting == "fixed" else self.lighting(float(self.road.s[self.index]))
        return self.render(self.pose, rng, lit)

    def view(
        self, i: int, offset: float, heading_error: float, rng: np.random.Generator, look: Look | None = None
    ) -> View:
        """A training view: the car's centre at sample i, ``offset`` m to the left, turned by
        ``heading_error``, the frame lit afresh (``lighting: fixed``: not lit), the road looking
        as ``look`` says (default its own); the teacher's curvature from there."""
        pose = self.pose_at(i, offset, heading_error)
        lit = None if self.config.lighting == "fixed" else np.array(LIGHTING[self.config.lighting].draw(rng))
        look = look or self.look
        cam, las = self.render(pose, rng, lit, look)
        kappa = pure_pursuit(self.road, self.axle(pose), pose[2], self.config.lookahead_m, i)
        return View(cam, las, kappa, look.lighter, offset, heading_error)

    def new_look(self, rng: np.random.Generator) -> Look:
        """A look drawn as the world draws a road's (the plant's shares of lighter roads and of
        shadows)."""
        return Look.draw(rng, self.config.lighter_road_share, self.config.shadow_share)

    def teacher(self, lookahead: float | None = None) -> float:
        """The curvature pure pursuit on the true road commands from where the car is."""
        pose = self.pose
        return pure_pursuit(self.road, self.axle(pose), pose[2], lookahead or self.config.lookahead_m, self.index)

    # -- driving -------------------------------------------------------------------------------------
    def act(self, kappa: float) -> bool:
        """One control frame: steer for curvature ``kappa``, step the physics; an intervention
        (the car's centre more than ``off_road_m`` off the centre line) puts the car back and
        returns True."""
        self.apply_due()
        before = np.array(self.car.pose[:2])
        steps = max(1, round(1.0 / (self.config.control_hz * self.car.p.dt)))
        steer = self.car.steer_for(kappa)
        for _ in range(steps):
            self.car.step(steer)
        self.metres += float(np.hypot(*(np.array(self.car.pose[:2]) - before)))
        i, off = self.state()
        self.last_offset = off
        if abs(off) > self.config.off_road_m:
            self.interventions += 1
            self.start(min(i, len(self.road.s) - 2))
            return True
        return False

    @property
    def at_end(self) -> bool:
        return self.index >= len(self.road.s) - int(20 / self.road.ds)


def _crash(arbiter, space, data) -> None:
    data["plant"].crashes += 1


def road_seed(world_seed: int, split: str, k: int) -> int:
    """The seed of road k of a split: its own, whatever other roads are asked for."""
    return int(np.random.SeedSequence([world_seed, SPLITS[split], k]).generate_state(1, np.uint64)[0] >> 1)


class RoadVehicleConfig(Config):
    """A pymunk car on generated winding wooded roads, a camera and a laser retina (Pomerleau 1989)."""

    name: ClassVar[str] = "road-vehicle"
    summary: ClassVar[str] = "a pymunk car on generated winding wooded roads, camera and laser retinas"
    reference: ClassVar[str] = "ch. 8.3.2, fig. 8.9; Pomerleau 1989"
    example_wear: ClassVar[dict | None] = None

    kind: Literal["road-vehicle"]
    road_km: PositiveFloat = Field(2.0, le=100, description="Length of each road, km.")
    train_roads: int = Field(10, ge=1, le=1000, description="Roads the training views are taken on.")
    test_roads: int = Field(5, ge=1, le=1000, description="Held-out roads driven and tested on.")
    min_radius_m: PositiveFloat = Field(25.0, ge=5, le=1e4, description="Tightest bend's radius, m.")
    width_m: tuple[Annotated[float, Field(gt=0, le=MAX_WIDTH_M)], Annotated[float, Field(gt=0, le=MAX_WIDTH_M)]] = (
        Field((4.0, 6.0), description=f"Each road's width lies in this range, m (at most {MAX_WIDTH_M:g}).")
    )
    trees_per_km: float = Field(200.0, ge=0, le=2000, description="Trees beside the road (both sides), per km.")
    speed: float = Field(
        8.0,
        ge=MIN_SPEED,
        le=60,
        description=f"The car's set speed, m/s (1.4 = the book's 5 km/h; at least {MIN_SPEED:g}, the tyres' floor).",
    )
    control_hz: float = Field(
        10.0,
        ge=1,
        le=50,
        description="Control frames per second, 1 to the physics' 50 Hz (a car steered less "
        "than once a second drives blind for metres).",
    )
    off_road_m: PositiveFloat = Field(1.0, le=100, description="An intervention beyond this lateral offset, m.")
    lookahead_m: float = Field(
        7.0,
        ge=1,
        le=100,
        description="The teacher's pure-pursuit lookahead, m (1 at least: under a metre it chases "
        "a point beneath the car).",
    )
    camera_rows: int = Field(30, ge=1, le=MAX_RETINA, description=f"Rows of the camera retina (at most {MAX_RETINA}).")
    camera_cols: int = Field(
        32, ge=1, le=MAX_RETINA, description=f"Columns of the camera retina (at most {MAX_RETINA})."
    )
    laser_rows: int = Field(8, ge=1, le=MAX_RETINA, description=f"Rows of the laser retina (at most {MAX_RETINA}).")
    laser_cols: int = Field(32, ge=1, le=MAX_RETINA, description=f"Columns of the laser retina (at most {MAX_RETINA}).")
    laser_noise: float = Field(0.02, ge=0, le=1, description="Gaussian noise on the laser's activations.")
    lighting: Literal["fixed", "standard", "hard"] = Field(
        "standard", description="Lighting: fixed (none, no noise), standard, or hard (wider ranges)."
    )
    light_every_m: float = Field(
        250.0, ge=10, le=1e5, description="The lighting is drawn anew every so many m (10 at least: stretches of road)."
    )
    lighter_road_share: float = Field(0.8, ge=0, le=1, description="Share of roads lighter than their verges.")
    shadow_share: float = Field(0.3, ge=0, le=1, description="Share of roads whose trees cast shadows.")
    layout_seed: int | None = Field(None, ge=0, lt=2**63, description="The world's own seed; default the run's.")

    @model_validator(mode="after")
    def _fits(self) -> RoadVehicleConfig:
        lo, hi = self.width_m
        if lo > hi:
            raise ValueError("width_m: give (narrowest, widest)")
        if lo < CarParams().width:
            raise ValueError(f"width_m: a road of {lo:g} m is narrower than the car ({CarParams().width:g} m)")
        if self.road_km * 1000 < 4 * self.lookahead_m + 50:
            raise ValueError(f"road_km: a road of {self.road_km * 1000:g} m is too short to drive")
        return self

    def build(self, perturb: Sequence = (), rng: np.random.Generator | None = None) -> RoadVehicle:
        """Training road 0 of the world; the other roads come from ``world``."""
        seed = (
            self.layout_seed if self.layout_seed is not None else int((rng or np.random.default_rng(0)).integers(2**63))
        )
        plant = self.world(road_seed(seed, "train", 0), seed)
        plant.pending = list(perturb)
        return plant

    def world(self, road_seed: int, world_seed: int | None = None) -> RoadVehicle:
        """The road of a seed, its look, trees and lighting, and the car at its start."""
        gen = np.random.default_rng(road_seed)
        road = Road.generate(gen, self.road_km * 1000, self.min_radius_m, width_m=self.width_m)
        look = Look.draw(gen, self.lighter_road_share, self.shadow_share)
        trees, radius, height = plant_trees(road, gen, self.trees_per_km)
        lighting = LIGHTING["standard" if self.lighting == "fixed" else self.lighting]
        lights = np.array([lighting.draw(gen) for _ in range(int(road.length / self.light_every_m) + 1)])
        return RoadVehicle(
            self,
            world_seed if world_seed is not None else -1,
            road,
            look,
            Car(CarParams(), (0.0, 0.0, 0.0), self.speed),
            Camera(rows=self.camera_rows, cols=self.camera_cols),
            Laser(rows=self.laser_rows, cols=self.laser_cols),
            trees,
            radius,
            height,
            lights,
        )


def plant_trees(road: Road, rng: np.random.Generator, per_km: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A row of trees each side of the road: gaps of 3 m + Exp(mean) along it (``per_km`` in
    all), U(1.5, 7) m beyond the edge, radius U(0.3, 0.9) m, height U(4, 12) m; a tree that a
    bend brings within 1.2 m of the edge is left out."""
    if per_km <= 0:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0)
    mean_gap = 2000.0 / per_km  # per side
    pts, radii = [], []
    for side in (-1.0, 1.0):
        s = rng.uniform(0, mean_gap)
        while s < road.length:
            i = min(len(road.s) - 1, int(s / road.ds))
            h = road.heading[i]
            r = rng.uniform(0.3, 0.9)
            gap = road.width[i] / 2 + rng.uniform(1.5, 7.0)
            pts.append(road.xy[i] + side * gap * np.array([-math.sin(h), math.cos(h)]))
            radii.append(r)
            s += 3.0 + rng.exponential(max(mean_gap - 3.0, 0.1))
    pts, radii = np.array(pts).reshape(-1, 2), np.array(radii)
    heights = rng.uniform(4.0, 12.0, size=len(pts))
    if len(pts):
        from scipy.spatial import cKDTree

        d, i = cKDTree(road.xy).query(pts)
        keep = d >= road.width[i] / 2 + 1.2 + radii
        pts, radii, heights = pts[keep], radii[keep], heights[keep]
    return pts, radii, heights
