"""The non-neural road follower of section 8.3.2 (the chapter's "non-neural algorithm"): find
the road in each row of the same camera retina and steer by pure pursuit on the estimate.

On the rows that see the ground 4 to 14 m ahead (smoothed over three rows), the road is the
contiguous run of pixels on the road's side of a threshold halfway between the road (the patch
under the bonnet) and the verge (the median of the band's pixels on the other side of its Otsu
split): the road's polarity (lighter or darker
than its verge) is the side of that split the patch lies on, remembered from frame to frame.
The run's ends are the road's edges in that row; their middle is the centre, or one edge and
half the road's width (the median over the rows that see both) where the other is out of view;
a pair too narrow for the road (a painted line, a shadow) is dropped, and so is a centre that
jumps more than 1.5 m from the row below. The centres, ground points of the car's frame, are
fitted with a straight line, and pure pursuit
steers for the point of that line ``lookahead_m`` from the rear axle. In closed loop the
command changes by at most 0.03 1/m a frame and is smoothed (half the old command), and held
when no row finds the road.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from nrc_cli.methods.driving.base import OPEN_METRICS, DrivingConfig, DrivingMethod, check_driving
from nrc_cli.plants.driving.road_vehicle import RoadVehicle, View
from nrc_cli.sensors.retina import Camera


class RoadFollowerConfig(DrivingConfig):
    """Road edges found row by row in the camera retina, pure pursuit on the fitted centre line."""

    kind: Literal["road-follower"]


def check_follower(plant_config, config) -> str | None:
    """The follower reads the rows that see the ground 4 to 14 m ahead: a retina must have some."""
    cam = Camera(rows=plant_config.camera_rows, cols=plant_config.camera_cols)
    if Finder(cam, 1.5, plant_config.lookahead_m).band.size < 3:
        return (
            f"method: road-follower needs at least 3 camera rows that see the ground 4-14 m ahead; "
            f"plant.camera_rows {plant_config.camera_rows} x camera_cols {plant_config.camera_cols} gives fewer"
        )
    return check_driving(plant_config, config)


class RoadFollower(DrivingMethod):
    name = "road-follower"
    config_model = RoadFollowerConfig
    summary = "non-neural: the road found row by row in the camera retina, pure pursuit on its centre"
    reference = "ch. 8.3.2 (the non-neural algorithm); Coulter 1992"
    metrics = OPEN_METRICS
    sensors = ("camera",)
    check = staticmethod(check_follower)

    def fit(self, plant: RoadVehicle, rng: np.random.Generator, trials: int, progress=None) -> RoadFollower:
        self.camera_ = plant.camera
        self.rear_, self.lookahead_ = plant.car.p.rear, plant.config.lookahead_m
        return self

    def predict(self, views: list[View]) -> np.ndarray:
        finder = Finder(self.camera_, self.rear_, self.lookahead_)
        kappa = [finder.kappa(v.camera, None)[0] for v in views]
        return np.array([0.0 if k is None else k for k in kappa])  # the road lost: straight on

    def controller(self, rng: np.random.Generator) -> Follower:
        return Follower(Finder(self.camera_, self.rear_, self.lookahead_))


class Finder:
    """The road found in one image, and the curvature that steers for it."""

    def __init__(self, camera: Camera, rear: float, lookahead: float, near: float = 4.0, far: float = 14.0) -> None:
        mid = camera.cols // 2
        d = camera.ground[:, mid]
        self.band = np.flatnonzero((d >= near) & (d <= far))[::-1]  # nearest row first
        self.bonnet = np.flatnonzero(np.isfinite(d) & (d < near))
        self.camera, self.rear, self.lookahead = camera, rear, lookahead
        self.cols = np.arange(camera.cols)

    def kappa(self, img: np.ndarray, polarity: float | None) -> tuple[float | None, float]:
        """(curvature, or None if the road is lost; the polarity evidence of this image: > 0
        road lighter than its surroundings)."""
        cam = self.camera
        smooth = img.copy()
        smooth[1:-1] = (img[:-2] + img[1:-1] + img[2:]) / 3
        band = smooth[self.band]
        lo, hi = cam.cols // 4, cam.cols - cam.cols // 4
        under = float(smooth[self.bonnet][:, lo:hi].mean() if self.bonnet.size else band[0, lo:hi].mean())
        # the band's two classes (Otsu's split): the road is the one under the bonnet; the
        # verge's level is the median of the other class, the road's that of the patch
        split = _otsu(band.ravel())
        evidence = under - split
        sign = np.sign(polarity if polarity is not None else evidence) or 1.0
        other = band[(band < split) if sign > 0 else (band > split)]
        verge = float(np.median(other)) if other.size else split
        threshold = (under + verge) / 2
        rows = []  # (distance ahead, left edge's y or None, right edge's y or None)
        for r, row in zip(self.band, band, strict=True):
            a, b = _best_run(sign * (row - threshold))
            if b < a:
                continue
            left = None if a == 0 else self._ground(r, a - 0.5)
            right = None if b == cam.cols - 1 else self._ground(r, b + 0.5)
            if left is None and right is None:
                continue  # the road fills the row: its edges are out of view
            rows.append((left, right))
        widths = [lf[1] - rt[1] for lf, rt in rows if lf is not None and rt is not None]
        half = float(np.median(widths)) / 2 if widths else 2.5
        xs, ys, prev = [], [], None
        for left, right in rows:
            if left is not None and right is not None:
                if left[1] - right[1] < 0.6 * 2 * half:
                    continue  # too narrow for the road: a painted line or a shadow
                x, y = (left[0] + right[0]) / 2, (left[1] + right[1]) / 2
            elif left is not None:
                x, y = left[0], left[1] - half
            else:
                x, y = right[0], right[1] + half
            if prev is not None and abs(y - prev) > 1.5:
                continue
            prev = y
            xs.append(x)
            ys.append(y)
        if len(xs) < 3:
            return None, evidence
        slope, icept = np.polyfit(xs, ys, 1)
        # the point of the line y = icept + slope x at lookahead from the rear axle (x = -rear)
        qa, qb, qc = 1 + slope**2, 2 * self.rear + 2 * slope * icept, self.rear**2 + icept**2 - self.lookahead**2
        disc = qb * qb - 4 * qa * qc
        if disc < 0:
            return None, evidence
        x = (-qb + math.sqrt(disc)) / (2 * qa)
        y = icept + slope * x
        return 2.0 * y / self.lookahead**2, evidence

    def _ground(self, r: int, col: float) -> tuple[float, float]:
        """The ground point (x ahead, y to the left) of the car's frame seen at row r, column col."""
        cam = self.camera
        az = float(np.interp(col, self.cols, cam.azimuth[r]))
        dist = float(np.interp(col, self.cols, cam.ground[r]))
        return dist * math.cos(az), dist * math.sin(az)


def _otsu(v: np.ndarray) -> float:
    """The threshold that best splits v into two classes (largest between-class variance)."""
    x = np.sort(v)
    n = len(x)
    if n < 2:
        return float(x[0]) if n else 0.0
    k = np.arange(1, n)
    c = np.cumsum(x)[:-1]
    m0, m1 = c / k, (x.sum() - c) / (n - k)
    j = int(np.argmax(k * (n - k) * (m0 - m1) ** 2))
    return float((x[j] + x[j + 1]) / 2)


def _best_run(s: np.ndarray) -> tuple[int, int]:
    """The contiguous run [a, b] of s with the largest sum (Kadane), its ends inclusive."""
    best, best_a, best_b, total, a = -np.inf, 0, -1, 0.0, 0
    for i, v in enumerate(s):
        if total <= 0:
            total, a = v, i
        else:
            total += v
        if total > best:
            best, best_a, best_b = total, a, i
    return best_a, best_b


class Follower:
    """The finder at the wheel, with its memories: the road's polarity, the last command."""

    output = None

    def __init__(self, finder: Finder) -> None:
        self.finder = finder
        self.polarity = 0.0
        self.last = 0.0

    def step(self, camera: np.ndarray, laser, world: RoadVehicle) -> float:
        kappa, evidence = self.finder.kappa(camera, self.polarity if abs(self.polarity) > 0.02 else None)
        self.polarity = 0.9 * self.polarity + 0.1 * evidence
        if kappa is None:
            return self.last
        step = max(-0.03, min(0.03, kappa - self.last))
        self.last = 0.5 * self.last + 0.5 * (self.last + step)
        return self.last
