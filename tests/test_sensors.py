"""Cameras and the stereo pair: projection, triangulation, noise, field of view."""

from __future__ import annotations

import numpy as np

from nrc_cli.sensors import PinholeCamera, StereoPair
from nrc_cli.sensors.camera import StereoConfig


def pair(noise: float = 0.0) -> StereoPair:
    return StereoConfig(kind="stereo", noise_px=noise).build(3)


def test_a_point_on_the_axis_projects_to_the_principal_point():
    cam = PinholeCamera(position=(2, 0, 1), look_at=(0, 0, 1))
    assert np.allclose(cam.project(np.array([0.5, 0.0, 1.0])), cam.principal_point)
    right = cam.project(np.array([0.0, 0.1, 1.0]))  # facing -x with z up, +y is to the right
    up = cam.project(np.array([0.0, 0.0, 1.1]))  # and image v grows downwards
    assert right[0] > cam.principal_point[0] and up[1] < cam.principal_point[1]


def test_triangulation_inverts_projection_exactly():
    s = pair()
    X = np.random.default_rng(0).uniform([-0.5, -0.5, 0.0], [1.0, 0.5, 1.5], size=(1000, 3))
    assert np.abs(s.triangulate(s.project(X)) - X).max() < 1e-9
    assert s.triangulate(s.project(X[0])).shape == (3,)


def test_pixel_noise_gives_millimetre_scale_error_and_is_seeded():
    s = pair(noise=1.0)
    X = np.random.default_rng(1).uniform([0.3, -0.4, 0.2], [0.8, 0.4, 0.8], size=(2000, 3))
    a = s.observe(X, np.random.default_rng(2))
    b = s.observe(X, np.random.default_rng(2))
    assert np.array_equal(a, b)
    err = np.linalg.norm(s.triangulate(a) - X, axis=1)
    assert 1e-4 < err.mean() < 1e-2


def test_points_out_of_view_are_not_seen():
    s = pair()
    X = np.array([[0.3, 0.0, 0.5], [10.0, 0.0, 0.5], [0.0, 6.0, 0.5]])  # seen; behind; off to the side
    assert s.in_view(X).tolist() == [True, False, False]
    obs = s.observe(X, np.random.default_rng(0))
    assert np.isfinite(obs[0]).all() and np.isnan(obs[1:]).all()
    assert np.isnan(s.triangulate(obs)[1:]).all()


def test_a_few_points_in_plain_floats_are_observed_as_their_stack_is_with_the_same_draws():
    from nrc_cli.sensors import DirectSensor

    X = np.array([[0.5, 0.1, 0.6], [10.0, 0.0, 0.5], [0.4, -0.2, 0.3]])  # seen; behind; seen
    for sensor in (pair(), pair(noise=0.7), DirectSensor(3), DirectSensor(3, noise_m=0.01)):
        a, b = np.random.default_rng(4), np.random.default_rng(4)
        stack = np.asarray(sensor.observe(X, a), float)
        few = np.array(sensor.observe_points(X.tolist(), b))
        assert np.array_equal(np.isnan(stack), np.isnan(few))
        assert np.nanmax(np.abs(few - stack)) < 1e-12  # the batch's matrix product rounds otherwise
        assert a.random() == b.random()  # the same draws: every point's noise, seen or not
