"""ALVINN's camera retina renders what the geometry says (groundwork)."""

from __future__ import annotations

import math

import numpy as np

from nrc_cli.plants.driving.road import Road
from nrc_cli.sensors.retina import Camera, Scene, light


def straight(trees=(), radius=(), height=()):
    road = Road.from_curvature(np.zeros(800), np.full(800, 5.0), ds=0.5)
    return Scene(road, np.asarray(trees, float).reshape(-1, 2), np.asarray(radius, float), np.asarray(height, float))


def test_a_centred_car_on_a_straight_road_sees_a_symmetric_image_with_the_road_in_the_middle():
    cam = Camera()
    img = cam.render(straight(), (50.0, 0.0, 0.0))
    assert np.allclose(img, img[:, ::-1])  # left and right mirror each other
    row = int(np.argmin(np.abs(cam.ground[:, cam.cols // 2] - 15.0)))  # the row that sees the ground 15 m ahead
    line = img[row]
    assert line[cam.cols // 2] < line[0] - 0.1 and line[cam.cols // 2] < line[-1] - 0.1  # dark road, light verges
    assert np.allclose(img[0], Scene.sky_shade)  # the top row sees the sky

    def road_centre(line):  # the centroid of the road's (dark) pixels
        dark = line < (line.max() + line.min()) / 2
        return float(np.mean(np.flatnonzero(dark)))

    assert road_centre(line) == (cam.cols - 1) / 2
    shifted = cam.render(straight(), (50.0, 1.0, 0.0))[row]  # 1 m to the left of the centre line
    assert road_centre(shifted) > road_centre(line) + 0.5  # the road slides to the right of the image


def test_a_tree_ahead_covers_the_middle_columns_and_hides_the_sky_behind_it():
    cam = Camera()
    scene = straight(trees=[[65.0, 0.0]], radius=[0.6], height=[8.0])
    img = cam.render(scene, (50.0, 0.0, 0.0))
    clear = cam.render(straight(), (50.0, 0.0, 0.0))
    changed = np.flatnonzero(np.any(np.abs(img - clear) > 1e-9, axis=0))
    assert changed.size and abs(changed.mean() - (cam.cols - 1) / 2) < 1.0  # centred on the tree
    assert changed.size < cam.cols // 3  # a narrow trunk 15 m away
    assert img[0, cam.cols // 2] < clear[0, cam.cols // 2]  # tall enough to hide the sky there


def test_lighting_keeps_the_image_in_range_and_is_seeded():
    cam = Camera()
    img = cam.render(straight(), (50.0, 0.0, math.radians(5)))
    a = light(img, np.random.default_rng(1), gain=1.3, contrast=1.5, noise=0.05)
    b = light(img, np.random.default_rng(1), gain=1.3, contrast=1.5, noise=0.05)
    assert np.array_equal(a, b) and a.min() >= 0.0 and a.max() <= 1.0
