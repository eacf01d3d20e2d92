"""ALVINN's camera retina, rendered with numpy from the road's geometry (section 8.3.2;
Pomerleau 1989): no window, no display, no GPU.

A camera on the car's roof at height ``height`` looks ahead, pitched down by ``tilt``, with a
horizontal field of view ``fov``; its image is ``rows`` x ``cols`` intensities in [0, 1]. Each
pixel's ray is followed to the ground (rows above the horizon see the sky). A ground point is
shaded by how far it lies from the centre line against the road's half width there: road, an
optional painted edge line just inside the edge, an optional shoulder just outside it, verge
beyond; a faint texture fixed to the world rides on every surface, and the shadows of trees
(discs cast away from the sun) darken it. A tree (a vertical cylinder of radius r and height H)
in front of the ground point along the pixel's ray, and tall enough to cover it, shows instead.
Haze fades ground and trees towards the sky's brightness with distance. A frame's lighting
(gain, contrast, offset, a left-right gradient, Gaussian noise) is applied last (``light``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np


class CentreLine(Protocol):
    """What the retina needs of a road (the plant's :class:`~nrc_cli.plants.driving.road.Road`):
    its centre line, sampled along it."""

    xy: np.ndarray  # (n, 2) positions, m
    heading: np.ndarray  # (n,) rad
    width: np.ndarray  # (n,) m


@dataclass
class Look:
    """How one road looks: the brightness of road, shoulder, verge, edge line and trees; the
    shoulder's width (0: none) and whether the edges are painted; the sun's direction (the way
    shadows fall, a unit vector) and how much a shadow keeps of the light (1: no shadows)."""

    road: float = 0.35
    verge: float = 0.7
    shoulder: float = 0.5
    shoulder_m: float = 0.0
    line: bool = False
    line_shade: float = 0.95
    tree: float = 0.15
    sun: tuple[float, float] = (0.0, 1.0)
    shadow: float = 1.0
    texture: float = 0.0

    @classmethod
    def draw(cls, rng: np.random.Generator, lighter_road_share: float = 0.8, shadow_share: float = 0.3) -> Look:
        """A road's look: the road lighter than its verge with probability ``lighter_road_share``,
        the two U(0.12, 0.35) apart about a mid grey U(0.4, 0.6); a shoulder of U(0, 0.6) m
        half of the time, painted edge lines 40% of the time; tree shadows (x0.45-0.75) with
        probability ``shadow_share``; a texture of amplitude U(0, 0.04)."""
        mid, contrast = rng.uniform(0.4, 0.6), rng.uniform(0.12, 0.35)
        lighter = rng.random() < lighter_road_share
        road, verge = (mid + contrast / 2, mid - contrast / 2) if lighter else (mid - contrast / 2, mid + contrast / 2)
        a = rng.uniform(0, 2 * math.pi)
        return cls(
            road=road,
            verge=verge,
            shoulder=(road + verge) / 2 + rng.uniform(-0.05, 0.05),
            shoulder_m=rng.uniform(0.0, 0.6) if rng.random() < 0.5 else 0.0,
            line=bool(rng.random() < 0.4),
            line_shade=rng.uniform(0.85, 1.0),
            tree=rng.uniform(0.08, 0.25),
            sun=(math.cos(a), math.sin(a)),
            shadow=rng.uniform(0.45, 0.75) if rng.random() < shadow_share else 1.0,
            texture=rng.uniform(0.0, 0.04),
        )

    @property
    def lighter(self) -> bool:
        """Whether the road is lighter than its verge (the ALVINN road-intensity unit's answer)."""
        return self.road > self.verge


@dataclass
class Scene:
    """What the camera can see: the road (and a KD-tree of its centre line), the trees (centres
    (T, 2), radii, heights), how the road looks, and the sky's brightness."""

    road: CentreLine
    trees: np.ndarray
    tree_radius: np.ndarray
    tree_height: np.ndarray
    look: Look | None = None
    sky_shade: float = 0.95
    line_m: float = 0.15  # the painted line's width, just inside the edge

    def __post_init__(self) -> None:
        self.look = self.look or Look()
        from scipy.spatial import cKDTree  # scipy is imported where it is used, not with nrc

        self.index = cKDTree(self.road.xy)
        self.normal = np.stack([-np.sin(self.road.heading), np.cos(self.road.heading)], axis=1)  # to the left
        self.trees = np.asarray(self.trees, float).reshape(-1, 2)
        self.tree_height = np.asarray(self.tree_height, float)
        self.shadow_radius = np.maximum(1.5, 0.25 * self.tree_height)

    def lateral(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For world points (N, 2): the absolute distance from the centre line and the road's
        half width there."""
        _, i = self.index.query(points)
        d = points - self.road.xy[i]
        n = self.normal[i]
        off = n[:, 0] * d[:, 0] + n[:, 1] * d[:, 1]
        return np.abs(off), self.road.width[i] / 2

    def ground(self, points: np.ndarray, look: Look | None = None) -> np.ndarray:
        """The brightness of the ground at world points (N, 2), the road looking as ``look``
        says (default its own)."""
        look = look or self.look
        off, half = self.lateral(points)
        shade = np.where(off <= half, look.road, np.where(off <= half + look.shoulder_m, look.shoulder, look.verge))
        if look.line:
            shade = np.where((off <= half) & (off > half - self.line_m), look.line_shade, shade)
        if look.texture:
            x, y = points[:, 0], points[:, 1]
            shade = shade + look.texture * np.sin(1.7 * x + 0.3 * y) * np.sin(0.4 * x - 2.1 * y)
        if look.shadow < 1.0 and len(self.trees):
            near = np.flatnonzero(np.hypot(*(self.trees - points.mean(axis=0)).T) < 120.0)
            if near.size:
                # a tree's shadow: a disc half its height from it, away from the sun
                shadows = self.trees[near] + np.asarray(look.sun) * (0.5 * self.tree_height[near])[:, None]
                d2 = ((points[:, None, :] - shadows[None, :]) ** 2).sum(axis=2)
                shaded = np.any(d2 <= self.shadow_radius[near] ** 2, axis=1)
                shade = np.where(shaded, shade * look.shadow, shade)
        return shade


@dataclass
class Camera:
    """A roof camera: rows x cols pixels over ``fov`` (horizontal) with square pixels, at
    ``height`` metres, pitched down by ``tilt``; ``haze`` is the distance (m) at which a ground
    point keeps 1/e of its contrast. By default the top three rows see the sky and the ground
    rows reach from about 1.6 m to 75 m ahead; 7 m ahead falls near row 12."""

    rows: int = 30
    cols: int = 32
    fov: float = math.radians(60.0)
    height: float = 2.0
    tilt: float = math.radians(24.0)
    haze: float = 60.0
    far: float = 90.0  # trees beyond this are not drawn (haze has all but hidden them)

    def __post_init__(self) -> None:
        f = (self.cols / 2) / math.tan(self.fov / 2)  # focal length in pixels
        u = np.arange(self.cols) - (self.cols - 1) / 2  # to the right
        v = np.arange(self.rows) - (self.rows - 1) / 2  # downwards
        vv, uu = np.meshgrid(v, u, indexing="ij")
        self.azimuth = -np.arctan2(uu, f)  # positive to the left, as the car's frame has it
        self.elevation = -(np.arctan2(vv, np.hypot(f, uu)) + self.tilt)  # below the horizon: negative
        down = -self.elevation
        with np.errstate(divide="ignore"):
            self.ground = np.where(down > 1e-6, self.height / np.tan(np.maximum(down, 1e-6)), np.inf)
        self.hit = np.isfinite(self.ground)
        # the ground point of every pixel that sees the ground, in the car's frame (ahead, left)
        d = self.ground[self.hit]
        self._ahead, self._left = d * np.cos(self.azimuth[self.hit]), d * np.sin(self.azimuth[self.hit])
        self._depth = np.where(self.hit, self.ground, np.inf)  # before any tree
        self._column_azimuth = self.azimuth[0]  # a column's pixels share their azimuth

    def ground_points(self, pose: tuple[float, float, float]) -> np.ndarray:
        """(N, 2) the world points the pixels that see the ground see, from the car's pose, in
        the order of the pixels (row by row)."""
        x, y, heading = pose
        c, s = math.cos(heading), math.sin(heading)
        ahead, left = self._ahead, self._left
        world = np.empty((ahead.size, 2))
        world[:, 0] = x + c * ahead - s * left
        world[:, 1] = y + s * ahead + c * left
        return world

    def render(self, scene: Scene, pose: tuple[float, float, float], look: Look | None = None) -> np.ndarray:
        """The retina (rows, cols) in [0, 1] seen from the car's pose (x, y, heading), before
        lighting; the road looking as ``look`` says (default the scene's)."""
        look = look or scene.look
        x, y, heading = pose
        img = np.full((self.rows, self.cols), scene.sky_shade)
        depth = self._depth.copy()
        if self._ahead.size:
            img[self.hit] = scene.ground(self.ground_points(pose), look)
        if len(scene.trees):
            rel = scene.trees - (x, y)
            td = np.hypot(rel[:, 0], rel[:, 1])
            tb = (np.arctan2(rel[:, 1], rel[:, 0]) - heading + np.pi) % (2 * np.pi) - np.pi
            view = np.flatnonzero((td > scene.tree_radius) & (td < self.far) & (np.abs(tb) < self.fov))
            if view.size:
                half = np.arcsin(np.minimum(1.0, scene.tree_radius[view] / td[view]))
                top = np.arctan2(scene.tree_height[view] - self.height, td[view])
                # a tree covers the pixels of the columns within its half angle, up to its top
                columns = np.abs(self._column_azimuth[None, :] - tb[view, None]) <= half[:, None]  # (trees, cols)
                cover = columns[:, None, :] & (self.elevation[None] <= top[:, None, None])  # (trees, rows, cols)
                dist = np.where(cover, td[view, None, None], np.inf).min(axis=0)
                front = dist < depth
                img[front] = look.tree
                depth[front] = dist[front]
        seen = np.isfinite(depth)
        img[seen] = scene.sky_shade + (img[seen] - scene.sky_shade) * np.exp(-depth[seen] / self.haze)
        return img


@dataclass
class Lighting:
    """The ranges a frame's lighting is drawn from (``light``): gain, contrast about the mean,
    offset, left-right gradient (brightness change across the image), Gaussian noise."""

    gain: tuple[float, float] = (0.8, 1.2)
    contrast: tuple[float, float] = (0.8, 1.2)
    offset: float = 0.05
    gradient: float = 0.05
    noise: tuple[float, float] = (0.01, 0.03)

    def draw(self, rng: np.random.Generator) -> tuple[float, float, float, float, float]:
        return (
            rng.uniform(*self.gain),
            rng.uniform(*self.contrast),
            rng.uniform(-self.offset, self.offset),
            rng.uniform(-self.gradient, self.gradient),
            rng.uniform(*self.noise),
        )


#: The lighting levels: ``standard`` and ``hard`` (wider ranges of every factor).
LIGHTING = {
    "standard": Lighting(),
    "hard": Lighting(gain=(0.75, 1.25), contrast=(0.6, 1.4), offset=0.08, gradient=0.12, noise=(0.01, 0.05)),
}


@functools.cache
def ramp(cols: int) -> np.ndarray:
    """-0.5 at the left edge to +0.5 at the right, over ``cols`` columns (read-only: shared)."""
    out = np.linspace(-0.5, 0.5, cols)
    out.flags.writeable = False
    return out


def light(
    img: np.ndarray,
    rng: np.random.Generator,
    gain: float = 1.0,
    contrast: float = 1.0,
    noise: float = 0.0,
    offset: float = 0.0,
    gradient: float = 0.0,
) -> np.ndarray:
    """A frame's lighting: contrast about the mean, a gain, an offset, a gradient from the left
    edge (-gradient/2) to the right (+gradient/2), Gaussian noise; clipped to [0, 1]."""
    m = img.mean()
    out = gain * (m + contrast * (img - m)) + offset
    if gradient:
        out = out + gradient * ramp(img.shape[1])[None, :]
    if noise > 0:
        out = out + rng.normal(size=img.shape) * noise
    return np.clip(out, 0.0, 1.0)
