"""The geometry of a winding road and the teacher that steers along it (groundwork of ALVINN's
plant, section 8.3.2; Pomerleau 1989).

A road is its centre line sampled every ``ds`` metres: positions, headings, curvatures and
widths along the arc length s. It is generated from a seed as piecewise-constant curvature
(straights and bends of radius at least ``min_radius``) with the changes smoothed over a
transition length, so the heading is continuous and the curvature ramps; the width varies
smoothly between its bounds. The teacher is pure pursuit (Coulter 1992), as ALVINN's trainer:
the curvature of the circular arc from the car through the centre-line point a lookahead
distance ahead, kappa = 2 sin(alpha) / L_d, alpha the angle between the car's heading and the
line to that point; on a circle of radius R it gives 1/R exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class Road:
    """The centre line: arc length s (n,), positions xy (n, 2), heading (n,), curvature (n,),
    width (n,), all in metres and radians, sampled every ``ds``."""

    s: np.ndarray
    xy: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    width: np.ndarray
    ds: float

    @property
    def length(self) -> float:
        return float(self.s[-1])

    @classmethod
    def from_curvature(cls, curvature: np.ndarray, width: np.ndarray, ds: float) -> Road:
        """Integrate a curvature profile (the heading by the trapezoid rule, then the position)
        from the origin heading along +x."""
        k = np.asarray(curvature, float)
        heading = np.concatenate([[0.0], np.cumsum(0.5 * (k[1:] + k[:-1]) * ds)])
        mid = heading[:-1] + 0.5 * np.diff(heading)
        steps = ds * np.stack([np.cos(mid), np.sin(mid)], axis=1)
        xy = np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])
        return cls(np.arange(len(k)) * ds, xy, heading, k, np.asarray(width, float), ds)

    @classmethod
    def generate(
        cls,
        rng: np.random.Generator,
        length_m: float = 1000.0,
        min_radius: float = 25.0,
        straight_share: float = 0.35,
        segment_m: tuple[float, float] = (20.0, 80.0),
        transition_m: float = 10.0,
        width_m: tuple[float, float] = (4.0, 6.0),
        ds: float = 0.5,
        max_heading: float = 1.2,
    ) -> Road:
        """A winding road: segments of ``segment_m`` metres, each straight with probability
        ``straight_share`` or a bend of curvature uniform in +-[1/(4 min_radius), 1/min_radius]
        (turned the other way, or straightened, where it would take the heading more than
        ``max_heading`` from the start's: so the road never comes back beside itself), the steps
        between them ramped over ``transition_m``; the width a smooth random walk in
        ``width_m``."""
        n = int(length_m / ds) + 1
        k = np.zeros(n)
        i, heading = 0, 0.0
        while i < n:
            m = int(rng.uniform(*segment_m) / ds)
            if rng.random() >= straight_share:
                mag = rng.uniform(1.0 / (4 * min_radius), 1.0 / min_radius)
                bend = mag * rng.choice([-1.0, 1.0])
                if abs(heading + bend * m * ds) > max_heading:  # the other way: never turn back onto itself
                    bend = -bend
                if abs(heading + bend * m * ds) > max_heading:
                    bend = 0.0
                k[i : i + m] = bend
                heading += bend * m * ds
            i += m
        ramp = max(1, int(transition_m / ds))
        kernel = np.ones(ramp) / ramp
        smooth = np.convolve(np.pad(k, (ramp, ramp), mode="edge"), kernel, mode="same")[ramp:-ramp]
        smooth = np.clip(smooth, -1.0 / min_radius, 1.0 / min_radius)
        lo, hi = width_m
        walk = np.cumsum(rng.normal(size=n)) * math.sqrt(ds) * 0.05
        walk = np.convolve(walk, np.ones(4 * ramp) / (4 * ramp), mode="same")
        span = walk.max() - walk.min()
        width = lo + (hi - lo) * ((walk - walk.min()) / span if span > 0 else 0.5)
        return cls.from_curvature(smooth, width, ds)

    # -- where the car is --------------------------------------------------------------------------
    def nearest(self, p: np.ndarray, hint: int | None = None, window: int = 400) -> int:
        """The index of the centre-line sample nearest to p (searched around ``hint`` if given)."""
        if hint is None:
            lo, hi = 0, len(self.s)
        else:
            lo, hi = max(0, hint - window), min(len(self.s), hint + window)
        d = np.sum((self.xy[lo:hi] - p) ** 2, axis=1)
        return lo + int(np.argmin(d))

    def offset(self, p: np.ndarray, hint: int | None = None) -> tuple[int, float]:
        """(nearest index, signed lateral offset of p from the centre line, m; positive to the left)."""
        i = self.nearest(p, hint)
        h = self.heading[i]
        d = p - self.xy[i]
        return i, float(-math.sin(h) * d[0] + math.cos(h) * d[1])

    def lookahead_point(self, p: np.ndarray, distance: float, hint: int | None = None) -> np.ndarray:
        """The first centre-line point ahead of the nearest one at ``distance`` from p (linearly
        interpolated between samples); the road's end if none is that far."""
        i = self.nearest(p, hint)
        ahead = self.xy[i : i + int(4 * distance / self.ds) + 20]  # far enough along for any point off the road
        d = np.linalg.norm(ahead - p, axis=1)
        far = np.flatnonzero(d >= distance)
        if not far.size:
            return self.xy[-1].copy()
        j = i + int(far[0])
        if j == i:
            return self.xy[j].copy()
        a, b = self.xy[j - 1], self.xy[j]
        da, db = d[j - 1 - i], d[j - i]
        t = (distance - da) / (db - da) if db > da else 1.0
        return a + t * (b - a)


def pure_pursuit(road: Road, p: np.ndarray, heading: float, lookahead: float = 7.0, hint: int | None = None) -> float:
    """The teacher's curvature command, 1/m (positive: turn left): the arc from the car at p with
    ``heading`` through the centre-line point ``lookahead`` metres away, kappa = 2 sin(alpha) / L_d."""
    q = road.lookahead_point(p, lookahead, hint)
    v = q - p
    ld = float(np.hypot(*v))
    if ld < 1e-9:
        return 0.0
    alpha = math.atan2(v[1], v[0]) - heading
    return 2.0 * math.sin(alpha) / ld
