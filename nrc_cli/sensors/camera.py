"""Pinhole cameras and the fixed stereo pair of section 8.1.1 ("a work floor observed by fixed
cameras"): 3-D points in, image coordinates in pixels out, and triangulation back to 3-D.

A camera at centre C with rotation R (rows: image right, image down, optical axis, in world
coordinates) maps a world point X to X_c = R (X - C) and then to pixels

    u = f X_c,x / X_c,z + c_u,    v = f X_c,y / X_c,z + c_v.

The stereo pair concatenates two such maps into the 4-D retinal vector of Ritter et al.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.arrays import as_batch, unbatch
from nrc_cli.bounds import Noise, Point3, Vec3
from nrc_cli.registry import Config


def look_at_rotation(position: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Rotation whose rows are the camera's right, down and forward axes in world coordinates."""
    forward = target - position
    forward = forward / np.linalg.norm(forward)
    right = np.cross(forward, up)
    norm = np.linalg.norm(right)
    if norm < 1e-9:
        raise ValueError("camera 'up' direction is parallel to its viewing direction")
    right = right / norm
    down = np.cross(forward, right)
    return np.stack([right, down, forward])


class PinholeCamera:
    """An ideal pinhole camera with square pixels and optional Gaussian pixel noise."""

    def __init__(
        self,
        position: Sequence[float],
        look_at: Sequence[float],
        up: Sequence[float] = (0.0, 0.0, 1.0),
        focal_px: float = 1000.0,
        width_px: int = 1280,
        height_px: int = 960,
        noise_px: float = 0.0,
    ) -> None:
        self.position = np.asarray(position, dtype=float)
        self.look_at = np.asarray(look_at, dtype=float)
        self.up = np.asarray(up, dtype=float)
        self.R = look_at_rotation(self.position, self.look_at, self.up)
        self.focal_px = float(focal_px)
        self.width_px, self.height_px = int(width_px), int(height_px)
        self.noise_px = float(noise_px)
        self._cache_floats()

    def moved(self, translate: Sequence[float], rotate_deg: Sequence[float]) -> PinholeCamera:
        """A copy moved by ``translate`` (m, world frame) and turned by (roll, pitch, yaw) in
        degrees about its own optical, horizontal and vertical image axes."""
        cam = copy.copy(self)
        cam.position = self.position + np.asarray(translate, dtype=float)
        from scipy.spatial.transform import Rotation  # here: importing nrc must not load scipy

        roll, pitch, yaw = np.radians(rotate_deg)
        turn = Rotation.from_euler("zxy", [roll, pitch, yaw]).as_matrix()
        cam.R = turn.T @ self.R  # rows of R are the camera axes; turn them in camera coordinates
        cam._cache_floats()
        return cam

    def _cache_floats(self) -> None:
        """The pose and the image as plain floats, for StereoPair's one-point paths: the rows of
        R, the centre C, the focal length, the image's size and half its size."""
        self._floats = (*self.R.ravel().tolist(), *self.position.tolist(), self.focal_px, self.width_px,
                        self.height_px, self.width_px / 2.0, self.height_px / 2.0)  # fmt: skip

    @property
    def principal_point(self) -> tuple[float, float]:
        return self.width_px / 2.0, self.height_px / 2.0

    def to_camera(self, X: np.ndarray) -> np.ndarray:
        """World points (N, 3) to camera coordinates (N, 3); z is the depth along the axis."""
        return (X - self.position) @ self.R.T

    def view(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates of world points (N, 3) and whether each is seen (in front of the
        camera and inside the image), from one projection."""
        Xc = self.to_camera(X)
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = self.focal_px * Xc[:, :2] / Xc[:, 2:3] + self.principal_point
        seen = (Xc[:, 2] > 0) & (uv[:, 0] >= 0) & (uv[:, 0] <= self.width_px)
        seen &= (uv[:, 1] >= 0) & (uv[:, 1] <= self.height_px)
        return uv, seen

    def project(self, X: np.ndarray) -> np.ndarray:
        """Noise-free pixel coordinates (u, v) of world point(s): (N, 3) -> (N, 2)."""
        X, single = as_batch(X, 3, "X")
        return unbatch(self.view(X)[0], single)

    def in_view(self, X: np.ndarray) -> np.ndarray:
        """Whether each point lies in front of the camera and inside the image."""
        X, single = as_batch(X, 3, "X")
        return unbatch(self.view(X)[1], single)

    def rays(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The two planes through the camera centre that contain the ray of each pixel.

        From u - c_u = f (r_1 . (X - C)) / (r_3 . (X - C)):  a_u . X = a_u . C with
        a_u = (u - c_u) r_3 - f r_1, and likewise a_v with r_2. Returns (A (N, 2, 3), b (N, 2)).
        """
        cu, cv = self.principal_point
        r1, r2, r3 = self.R
        A = np.empty((uv.shape[0], 2, 3))
        A[:, 0] = (uv[:, 0:1] - cu) * r3 - self.focal_px * r1
        A[:, 1] = (uv[:, 1:2] - cv) * r3 - self.focal_px * r2
        return A, A @ self.position


class StereoPair:
    """Two fixed cameras; a point is seen as the 4-vector (u_1, v_1, u_2, v_2) in pixels."""

    dim_obs = 4

    def __init__(self, left: PinholeCamera, right: PinholeCamera) -> None:
        self.cameras = (left, right)
        #: the standard deviation of the noise on each of (u_1, v_1, u_2, v_2), and the largest
        self.pixel_noise = np.repeat([c.noise_px for c in self.cameras], 2)
        self.noise_px = max(c.noise_px for c in self.cameras)
        self._sigma = self.pixel_noise.tolist()

    @property
    def noisy(self) -> bool:
        """Whether observing draws noise (from the generator observe is given)."""
        return self.noise_px > 0

    def moved(self, which: str, translate: Sequence[float], rotate_deg: Sequence[float]) -> StereoPair:
        """A copy with the left, right or both cameras moved (see :meth:`PinholeCamera.moved`)."""
        left, right = self.cameras
        if which in ("left", "both"):
            left = left.moved(translate, rotate_deg)
        if which in ("right", "both"):
            right = right.moved(translate, rotate_deg)
        return StereoPair(left, right)

    def project(self, X: np.ndarray) -> np.ndarray:
        """Noise-free retinal coordinates: (N, 3) -> (N, 4)."""
        X, single = as_batch(X, 3, "X")
        u = np.concatenate([c.project(X) for c in self.cameras], axis=1)
        return unbatch(u, single)

    def observe(self, X: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """What the cameras report: the projection plus each camera's Gaussian pixel noise;
        NaN for a point that either camera cannot see."""
        if np.ndim(X) == 1:
            return self._observe_point(X, rng)
        X, single = as_batch(X, 3, "X")
        (uv1, seen1), (uv2, seen2) = self.cameras[0].view(X), self.cameras[1].view(X)
        u = np.concatenate([uv1, uv2], axis=1)
        noise = self.noise_px
        if noise > 0:
            u += rng.normal(size=u.shape) * self.pixel_noise
        u[~(seen1 & seen2)] = np.nan
        return unbatch(u, single)

    def _pixels(self, x: float, y: float, z: float) -> list[float] | None:
        """The noise-free (u_1, v_1, u_2, v_2) of one point in plain floats, None where either
        camera cannot see it (the one-point paths: a dozen small numpy calls would cost more
        than the arithmetic; the batch's matrix product rounds to within about 1e-13 px of it)."""
        out = []
        for cam in self.cameras:
            r11, r12, r13, r21, r22, r23, r31, r32, r33, cx, cy, cz, f, width, height, cu, cv = cam._floats
            px, py, pz = x - cx, y - cy, z - cz
            depth = r31 * px + r32 * py + r33 * pz
            if depth <= 0:
                return None
            u = f * (r11 * px + r12 * py + r13 * pz) / depth + cu
            v = f * (r21 * px + r22 * py + r23 * pz) / depth + cv
            if not (0 <= u <= width and 0 <= v <= height):
                return None
            out += [u, v]
        return out

    def _observe_point(self, X: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """``observe`` for one point (the per-trial path of the learning methods): noise is
        drawn only for a point that is seen."""
        u = self._pixels(*(float(v) for v in X))
        if u is None:
            return np.full(4, np.nan)
        u = np.array(u)
        if self.noise_px > 0:
            u += rng.normal(size=4) * self.pixel_noise
        return u

    def observe_points(self, points: Sequence[Sequence[float]], rng: np.random.Generator) -> list[list[float]]:
        """``observe`` of a few points in plain floats (an environment's step): a list of
        (u_1, v_1, u_2, v_2) per point, NaN where unseen, with the noise drawn as ``observe``
        draws it for their stack (every point's, seen or not), so the same values to about
        1e-13 px."""
        noise = rng.normal(size=4 * len(points)).tolist() if self.noise_px > 0 else None
        out = []
        for i, point in enumerate(points):
            u = self._pixels(*point)
            if u is None:
                out.append([math.nan] * 4)
            elif noise is None:
                out.append(u)
            else:
                out.append(
                    [u_j + n_j * s_j for u_j, n_j, s_j in zip(u, noise[4 * i : 4 * i + 4], self._sigma, strict=True)]
                )
        return out

    def in_view(self, X: np.ndarray) -> np.ndarray:
        """Whether each point is seen by both cameras."""
        return np.logical_and(*(c.in_view(X) for c in self.cameras))

    def triangulate(self, u: np.ndarray) -> np.ndarray:
        """3-D points from retinal 4-vectors: (N, 4) -> (N, 3).

        Linear least squares over the four ray planes (two per camera), solved through the
        3x3 normal equations for the whole batch at once; exact for noise-free pixels.
        """
        u, single = as_batch(u, 4, "u")
        X = np.full((u.shape[0], 3), np.nan)
        seen = np.isfinite(u).all(axis=1)  # an unseen point stays NaN
        (A1, b1), (A2, b2) = self.cameras[0].rays(u[seen, :2]), self.cameras[1].rays(u[seen, 2:])
        A = np.concatenate([A1, A2], axis=1)
        b = np.concatenate([b1, b2], axis=1)
        At = np.swapaxes(A, 1, 2)
        X[seen] = np.linalg.solve(At @ A, (At @ b[..., None]))[..., 0]
        return unbatch(X, single)

    def locate(self, u: np.ndarray) -> np.ndarray:
        """The world position a controller infers from an observation: triangulation."""
        return self.triangulate(u)


class DirectSensor:
    """The target's world coordinates themselves, with optional Gaussian noise in m."""

    def __init__(self, dim: int, noise_m: float = 0.0) -> None:
        self.dim_obs = dim
        self.noise_m = float(noise_m)

    @property
    def noisy(self) -> bool:
        """Whether observing draws noise (from the generator observe is given)."""
        return self.noise_m > 0

    def observe(self, X: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return X + rng.normal(size=X.shape) * self.noise_m if self.noise_m > 0 else X.copy()

    def observe_points(self, points: Sequence[Sequence[float]], rng: np.random.Generator) -> list[list[float]]:
        """``observe`` of a few points in plain floats (an environment's step): the same values
        and draws as ``observe`` of their stack."""
        if not self.noisy:
            return [[float(v) for v in point] for point in points]
        noise = iter(rng.normal(size=(len(points), self.dim_obs)).ravel().tolist())
        return [[float(v) + next(noise) * self.noise_m for v in point] for point in points]

    def in_view(self, X: np.ndarray) -> np.ndarray:
        return np.ones(np.shape(X)[:-1], dtype=bool)

    def locate(self, obs: np.ndarray) -> np.ndarray:
        return np.asarray(obs, dtype=float)


# -- the spec sections -----------------------------------------------------------------------------
class DirectSensorConfig(Config):
    """The controller is told the target's world coordinates (Psaltis et al.'s set-up)."""

    kind: Literal["direct"]
    noise_m: Noise = Field(0.0, description="Standard deviation of Gaussian noise on each coordinate, m.")

    def build(self, dim: int) -> DirectSensor:
        return DirectSensor(dim, self.noise_m)


class CameraConfig(Config):
    """One fixed pinhole camera."""

    position: Point3 = Field((2.2, -1.0, 1.4), description="Optical centre in world coordinates, m.")
    look_at: Point3 = Field((0.2, 0.0, 0.5), description="World point on the optical axis, m.")
    up: Vec3 = Field((0.0, 0.0, 1.0), description="World direction that appears upwards in the image.")
    focal_px: float = Field(1000.0, gt=0, le=1e6, description="Focal length in pixels.")
    width_px: int = Field(1280, gt=0, le=100_000, description="Image width in pixels.")
    height_px: int = Field(960, gt=0, le=100_000, description="Image height in pixels.")

    def build(self, noise_px: float) -> PinholeCamera:
        return PinholeCamera(
            self.position, self.look_at, self.up, self.focal_px, self.width_px, self.height_px, noise_px
        )

    @model_validator(mode="after")
    def _axis_not_degenerate(self) -> CameraConfig:
        forward = np.subtract(self.look_at, self.position)
        if np.linalg.norm(forward) < 1e-9:
            raise ValueError("look_at must differ from position")
        if np.linalg.norm(np.cross(forward, self.up)) < 1e-9 * np.linalg.norm(forward):
            raise ValueError("up must not be parallel to the viewing direction (look_at - position)")
        return self


class StereoConfig(Config):
    """Two fixed cameras looking at the work floor (section 8.1.1, figure 8.4); the target is
    triangulated from their four image coordinates. The default pair, 2.4 m from the base and
    2 m apart, sees the whole reach of the default arm3; 1 px of noise there is about 3.5 mm of
    triangulation error."""

    kind: Literal["stereo"]
    left: CameraConfig = Field(default_factory=CameraConfig, description="The first camera.")
    right: CameraConfig = Field(
        default_factory=lambda: CameraConfig(position=(2.2, 1.0, 1.4)), description="The second camera."
    )
    noise_px: Noise = Field(0.0, description="Standard deviation of Gaussian pixel noise, both cameras.")

    def build(self, dim: int) -> StereoPair:
        return StereoPair(self.left.build(self.noise_px), self.right.build(self.noise_px))
