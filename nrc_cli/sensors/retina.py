"""ALVINN's camera retina, rendered with numpy from the road's geometry (groundwork, section
8.3.2; Pomerleau 1989): no window, no display, no GPU.

A camera on the car's roof at height ``height`` looks ahead, pitched down by ``tilt``, with a
horizontal field of view ``fov``; its image is ``rows`` x ``cols`` intensities in [0, 1]. Each
pixel's ray is followed to the ground (rows above the horizon see the sky); a ground point is
road when it lies within half the road's width of the centre line, else verge; a tree (a
vertical cylinder of radius r and height H beside the road) in front of the ground point along
the pixel's ray, and tall enough to cover it, shows instead. Haze fades every ground and tree
pixel towards the sky's brightness with distance. The lighting of a frame (gain, contrast and
Gaussian noise) is applied last.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from nrc_cli.plants.road import Road


@dataclass
class Scene:
    """What the camera can see: the road, its KD-tree, and the trees (centres (T, 2), radii,
    heights), with the brightness of road, verge, tree and sky."""

    road: Road
    trees: np.ndarray
    tree_radius: np.ndarray
    tree_height: np.ndarray
    road_shade: float = 0.35
    verge_shade: float = 0.7
    tree_shade: float = 0.15
    sky_shade: float = 0.95

    def __post_init__(self) -> None:
        self.index = cKDTree(self.road.xy)

    def lateral(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For world points (N, 2): the absolute distance from the centre line and the road's
        half width there."""
        _, i = self.index.query(points)
        h = self.road.heading[i]
        d = points - self.road.xy[i]
        off = -np.sin(h) * d[:, 0] + np.cos(h) * d[:, 1]
        return np.abs(off), self.road.width[i] / 2


@dataclass
class Camera:
    """A roof camera: rows x cols pixels over ``fov`` (horizontal) with square pixels, at
    ``height`` metres, pitched down by ``tilt``; ``haze`` is the distance (m) at which a ground
    point keeps 1/e of its contrast."""

    rows: int = 30
    cols: int = 32
    fov: float = math.radians(60.0)
    height: float = 1.5
    tilt: float = math.radians(12.0)
    haze: float = 60.0

    def __post_init__(self) -> None:
        f = (self.cols / 2) / math.tan(self.fov / 2)  # focal length in pixels
        u = np.arange(self.cols) - (self.cols - 1) / 2  # to the right
        v = np.arange(self.rows) - (self.rows - 1) / 2  # downwards
        vv, uu = np.meshgrid(v, u, indexing="ij")
        self.azimuth = -np.arctan2(uu, f)  # positive to the left, as the car's frame has it
        elevation = -(np.arctan2(vv, np.hypot(f, uu)) + self.tilt)  # below the horizon: negative
        self.elevation = elevation
        down = -elevation
        with np.errstate(divide="ignore"):
            self.ground = np.where(down > 1e-6, self.height / np.tan(np.maximum(down, 1e-6)), np.inf)

    def render(self, scene: Scene, pose: tuple[float, float, float]) -> np.ndarray:
        """The retina (rows, cols) in [0, 1] seen from the car's pose (x, y, heading), before
        lighting."""
        x, y, heading = pose
        img = np.full((self.rows, self.cols), scene.sky_shade)
        hit = np.isfinite(self.ground)
        dist = np.where(hit, self.ground, np.inf)
        ang = heading + self.azimuth
        gx, gy = x + dist * np.cos(ang), y + dist * np.sin(ang)
        if hit.any():
            off, half = scene.lateral(np.stack([gx[hit], gy[hit]], axis=1))
            img[hit] = np.where(off <= half, scene.road_shade, scene.verge_shade)
        depth = dist.copy()
        if len(scene.trees):
            rel = scene.trees - np.array([x, y])
            td = np.hypot(rel[:, 0], rel[:, 1])
            tb = np.arctan2(rel[:, 1], rel[:, 0]) - heading
            tb = (tb + np.pi) % (2 * np.pi) - np.pi
            ahead = (td > scene.tree_radius) & (np.abs(tb) < self.fov)
            for t in np.flatnonzero(ahead)[np.argsort(-td[ahead])]:  # far trees first, near ones paint over
                half_angle = math.asin(min(1.0, scene.tree_radius[t] / td[t]))
                top = math.atan2(scene.tree_height[t] - self.height, td[t])
                cover = (np.abs(self.azimuth - tb[t]) <= half_angle) & (self.elevation <= top) & (td[t] < depth)
                img[cover] = scene.tree_shade
                depth[cover] = td[t]
        seen = np.isfinite(depth)
        fade = np.exp(-depth[seen] / self.haze)
        img[seen] = scene.sky_shade + (img[seen] - scene.sky_shade) * fade
        return img


def light(img: np.ndarray, rng: np.random.Generator, gain: float = 1.0, contrast: float = 1.0, noise: float = 0.0):
    """A frame's lighting: contrast about the mean, a gain, Gaussian noise; clipped to [0, 1]."""
    m = img.mean()
    out = gain * (m + contrast * (img - m))
    if noise > 0:
        out = out + rng.normal(size=img.shape) * noise
    return np.clip(out, 0.0, 1.0)
