"""The spec sections the arm plants share: their sensors, their target workspaces, their wear
and tear, and the checks of an arm's limits and workspace. Each plant kind's own config is in
its file (``planar_arm.py``, ``arm3.py``, ``arm3_dynamics.py``); ``build()`` of those makes the
runtime :class:`~nrc_cli.plants.arms.workcell.Workcell`. Units are SI: metres and radians."""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.bounds import Point3, Position, Radians, Vec3
from nrc_cli.plants.arms.workcell import CartesianBox, JointBox, Ring, Workcell
from nrc_cli.plants.base import Arm
from nrc_cli.registry import Config

#: Targets drawn from a workspace when a spec is validated, to see that some are reachable and seen.
PROBE_TARGETS = 512


# -- workspaces ------------------------------------------------------------------------------------
class JointBoxConfig(Config):
    """Targets are the hand positions of postures drawn uniformly in a joint box, so every
    target is reachable. Restricting the box (say theta_3 <= 0) restricts the region."""

    kind: Literal["joint-box"]
    lower: list[Radians] | None = Field(None, description="Lower joint angles, rad; default the joint limits.")
    upper: list[Radians] | None = Field(None, description="Upper joint angles, rad; default the joint limits.")

    def build(self, arm: Arm) -> JointBox:
        lower = arm.lower if self.lower is None else np.asarray(self.lower, float)
        upper = arm.upper if self.upper is None else np.asarray(self.upper, float)
        return JointBox(lower, upper)


class BoxConfig(Config):
    """Targets are drawn uniformly in an axis-aligned box of positions; targets outside the
    arm's reach are possible and are reported as unreachable."""

    kind: Literal["box"]
    lo: list[Position] | None = Field(None, description="Lower corner, m; default the cube of the arm's reach.")
    hi: list[Position] | None = Field(None, description="Upper corner, m; default the cube of the arm's reach.")

    def build(self, arm: Arm) -> CartesianBox:
        centre = arm.origin
        lo = centre - arm.reach if self.lo is None else np.asarray(self.lo, float)
        hi = centre + arm.reach if self.hi is None else np.asarray(self.hi, float)
        return CartesianBox(lo, hi)


class RingConfig(Config):
    """Targets drawn uniformly over a ring sector around a planar arm's base (Psaltis et al.'s
    operating region: radius 0.3-0.9 m over a quarter circle by default)."""

    kind: Literal["ring"]
    r: tuple[Position, Position] = Field((0.3, 0.9), description="Inner and outer radius, m.")
    angle: tuple[Radians, Radians] = Field((0.0, math.pi / 2), description="First and last direction, rad.")

    @model_validator(mode="after")
    def _ordered(self) -> RingConfig:
        if not 0 <= self.r[0] < self.r[1]:
            raise ValueError(f"ring radii must satisfy 0 <= inner < outer, got {list(self.r)}")
        if not self.angle[0] < self.angle[1]:
            raise ValueError(f"ring angles must be increasing, got {list(self.angle)}")
        return self

    def build(self, arm: Arm) -> Ring:
        return Ring(self.r, self.angle)


WorkspaceConfig = Annotated[JointBoxConfig | BoxConfig, Field(discriminator="kind")]
PlanarWorkspaceConfig = Annotated[JointBoxConfig | BoxConfig | RingConfig, Field(discriminator="kind")]
JOINT_BOX = JointBoxConfig(kind="joint-box")


def _check_workspace(ws: JointBoxConfig | BoxConfig, dof: int, dim: int, lower, upper) -> None:
    """Shared validation: vector lengths match the arm, boxes are non-empty."""
    if isinstance(ws, RingConfig):
        return
    if isinstance(ws, JointBoxConfig):
        (a, b), names, width, unit = (ws.lower, ws.upper), ("lower", "upper"), dof, "joint"
    else:
        (a, b), names, width, unit = (ws.lo, ws.hi), ("lo", "hi"), dim, "coordinate"
    for name, v in zip(names, (a, b), strict=True):
        if v is not None and len(v) != width:
            raise ValueError(f"workspace.{name} needs {width} values, one per {unit}, got {len(v)}")
    if a is not None and b is not None and any(x >= y for x, y in zip(a, b, strict=True)):
        raise ValueError("workspace: every lower bound must be below its upper bound")
    if isinstance(ws, JointBoxConfig):
        lo = np.asarray(ws.lower if ws.lower is not None else lower, float)
        hi = np.asarray(ws.upper if ws.upper is not None else upper, float)
        if np.any(lo < np.asarray(lower) - 1e-12) or np.any(hi > np.asarray(upper) + 1e-12):
            raise ValueError("workspace joint box must lie within the joint limits")


def _check_limits(lower: list[float] | None, upper: list[float] | None, dof: int) -> tuple[list, list]:
    lo = [-math.pi] * dof if lower is None else list(lower)
    hi = [math.pi] * dof if upper is None else list(upper)
    for name, v in (("lower", lo), ("upper", hi)):
        if len(v) != dof:
            raise ValueError(f"{name} needs {dof} joint limits, one per joint, got {len(v)}")
    if any(a >= b for a, b in zip(lo, hi, strict=True)):
        raise ValueError("every lower joint limit must be below its upper limit")
    if any(b - a > 2 * math.pi + 1e-12 for a, b in zip(lo, hi, strict=True)):
        raise ValueError("a joint range wider than 2*pi makes postures ambiguous; keep upper - lower <= 2*pi")
    return lo, hi


def workspace_problems(config: Config) -> list[str]:
    """A workspace no target of which the arm can reach, or the sensor can see, is a spec error
    (a learner would wait for ever for a target it can use). Probed with PROBE_TARGETS targets
    drawn with a fixed generator, so validation is deterministic."""
    cell = config.build()
    x = cell.targets(PROBE_TARGETS, np.random.default_rng(0))
    problems = []
    if not np.asarray(cell.arm.reachable(x)).any():
        problems.append(
            f"plant.workspace: none of {PROBE_TARGETS} targets drawn from it is within the arm's reach "
            f"({cell.arm.reach:g} m); move it within reach"
        )
    in_view = getattr(cell.sensor, "in_view", None)
    if in_view is not None and not np.asarray(in_view(x)).any():
        problems.append(
            f"plant.sensor: sees none of {PROBE_TARGETS} targets drawn from the workspace; point the cameras "
            "at it or move it into their view"
        )
    return problems


# -- wear and tear ---------------------------------------------------------------------------------
def _kinematic_wear_problem(plant: Config, kind: str, part: str, index: int) -> str | None:
    """A link-length or joint-offset change needs a kinematic arm that has that link or joint."""
    if plant.kind == "arm3-dynamics":
        return f"a {kind} perturbation is not modelled on arm3-dynamics (its wear and tear is a payload)"
    if plant.kind == "soft-arm":
        return f"a {kind} perturbation is not modelled on soft-arm (its wear and tear is temperature)"
    if getattr(plant, "dof", None) is None:
        return f"a {kind} perturbation needs an arm; plant {plant.kind!r} has no links or joints"
    return None if index <= plant.dof else f"{part} must be 1..{plant.dof} for this arm, got {index}"


#: Wear and tear runs on the plant's own clock: a workcell's is its plant calls, whatever the
#: method's budget is counted in (a SOM trial is two plant calls; an eye-in-hand reach, a few).
AT_PLANT_CALLS = (
    "When the plant has made this many plant calls (its own clock, whatever the method's budget unit): "
    "met before the next move."
)


class LinkLengthChange(Config):
    """A link becomes longer or shorter (a bent or replaced link, a changed tool)."""

    kind: Literal["link-length"]
    at: int = Field(0, ge=0, le=10**12, description=AT_PLANT_CALLS)
    link: int = Field(
        2, ge=1, le=3, description="Which link, 1-based (arm3: 1 shoulder height, 2 upper arm, 3 forearm)."
    )
    scale: float = Field(1.05, gt=0, le=10, description="New length / old length.")

    def apply(self, cell: Workcell) -> None:
        cell.arm = cell.arm.with_link_scaled(self.link, self.scale)

    def problem(self, plant: Config) -> str | None:
        return _kinematic_wear_problem(plant, "link-length", "link", self.link)


class JointOffset(Config):
    """A joint's encoder slips: the joint sits at the commanded angle plus an offset."""

    kind: Literal["joint-offset"]
    at: int = Field(0, ge=0, le=10**12, description=AT_PLANT_CALLS)
    joint: int = Field(1, ge=1, le=100, description="Which joint, 1-based.")
    offset: float = Field(0.05, ge=-math.pi, le=math.pi, description="Offset added to the joint's real angle, rad.")

    def apply(self, cell: Workcell) -> None:
        cell.offset = cell.offset.copy()
        cell.offset[self.joint - 1] += self.offset

    def problem(self, plant: Config) -> str | None:
        return _kinematic_wear_problem(plant, "joint-offset", "joint", self.joint)


class CameraMove(Config):
    """A camera of the stereo pair is knocked: moved and turned."""

    kind: Literal["camera"]
    at: int = Field(0, ge=0, le=10**12, description=AT_PLANT_CALLS)
    camera: Literal["left", "right", "both"] = Field("left", description="Which camera moves.")
    translate: Point3 = Field((0.0, 0.0, 0.0), description="Shift of the optical centre, m (world axes).")
    rotate_deg: Vec3 = Field(
        (0.0, 0.0, 0.0), description="Roll about the optical axis, pitch, yaw (about the image axes), degrees."
    )

    def apply(self, cell: Workcell) -> None:
        cell.sensor = cell.sensor.moved(self.camera, self.translate, self.rotate_deg)

    def problem(self, plant: Config) -> str | None:
        ok = getattr(getattr(plant, "sensor", None), "kind", None) == "stereo"
        return None if ok else "a camera perturbation needs the plant's sensor to be the stereo pair"


class HandCameraChange(Config):
    """The camera in the hand is knocked or changed: rolled about its optical axis, tilted, or
    given another focal length."""

    kind: Literal["hand-camera"]
    at: int = Field(0, ge=0, le=10**12, description=AT_PLANT_CALLS)
    roll_deg: float = Field(0.0, ge=-360, le=360, description="Added roll about the optical axis, degrees.")
    tilt_deg: float = Field(0.0, ge=-90, le=90, description="Added tilt about the image's horizontal axis, degrees.")
    focal_scale: float = Field(1.0, gt=0, le=10, description="New focal length / old.")

    def apply(self, cell: Workcell) -> None:
        cam = cell.sensor
        cam.roll += np.radians(self.roll_deg)
        cam.tilt += np.radians(self.tilt_deg)
        cam.focal_scale *= self.focal_scale

    def problem(self, plant: Config) -> str | None:
        ok = getattr(getattr(plant, "sensor", None), "kind", None) == "hand-camera"
        return None if ok else "a hand-camera perturbation needs the plant's sensor to be the hand camera"


class PayloadChange(Config):
    """The hand grabs (or lets go of) an object: the dynamics change, the kinematics do not."""

    kind: Literal["payload"]
    at: int = Field(0, ge=0, le=10**12, description="When the plant has simulated this many seconds (its own clock).")
    mass: float | None = Field(None, ge=-1000, le=1000, description="Mass added to the hand, kg (negative: let go).")
    forearm_fraction: float | None = Field(
        None, ge=-100, le=100, description="The same, as a fraction of the forearm's mass (0.2: a fifth of it)."
    )

    @model_validator(mode="after")
    def _one(self) -> PayloadChange:
        if (self.mass is None) == (self.forearm_fraction is None):
            raise ValueError("give exactly one of mass (kg) and forearm_fraction")
        return self

    def apply(self, cell: Workcell) -> None:
        kg = self.mass if self.mass is not None else self.forearm_fraction * cell.dyn.links[2].m
        if cell.dyn.payload + kg < 0:
            raise ValueError(f"the payload cannot become negative ({cell.dyn.payload:g} + {kg:g} kg)")
        cell.dyn = cell.dyn.with_payload(cell.dyn.payload + kg)

    def problem(self, plant: Config) -> str | None:
        if plant.kind != "arm3-dynamics":
            return "a payload perturbation needs a plant with dynamics (arm3-dynamics)"
        forearm = plant.forearm_mass()
        kg = self.mass if self.mass is not None else self.forearm_fraction * forearm
        given = f"mass {self.mass:g} kg" if self.mass is not None else f"forearm_fraction {self.forearm_fraction:g}"
        if plant.payload + kg < 0:
            return f"{given} would make the payload negative ({plant.payload:g} + {kg:g} kg)"
        return None


class TemperatureChange(Config):
    """The rubber muscles warm up (or cool down): their rest length and stiffness drift."""

    kind: Literal["temperature"]
    at: int = Field(0, ge=0, le=10**12, description=AT_PLANT_CALLS)
    delta_c: float = Field(10.0, ge=-100, le=100, description="Temperature change, degrees C.")
    over: int = Field(
        0, ge=0, le=10**12, description="Plant calls a ramp spreads the change over, in 20 equal steps (0: a step)."
    )

    def apply(self, cell) -> None:
        cell.warm(self.delta_c)

    def steps(self) -> list[TemperatureChange]:
        """The change as the steps it is met in: itself (a step), or a ramp's 20 equal steps
        from ``at`` to ``at + over``."""
        if not self.over:
            return [self]
        n = 20
        return [
            self.model_copy(
                update={"at": self.at + round(i * self.over / (n - 1)), "delta_c": self.delta_c / n, "over": 0}
            )
            for i in range(n)
        ]

    def problem(self, plant: Config) -> str | None:
        return None if plant.kind == "soft-arm" else "a temperature perturbation needs the soft-arm plant (muscles)"


PerturbConfig = Annotated[
    LinkLengthChange | JointOffset | CameraMove | HandCameraChange | PayloadChange | TemperatureChange,
    Field(discriminator="kind"),
]
