"""The road's geometry and its teacher (groundwork of the ALVINN plant, section 8.3.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nrc_cli.plants.driving.road import Road, pure_pursuit


@pytest.mark.parametrize("radius", [25.0, 40.0, 120.0])
@pytest.mark.parametrize("lookahead", [3.0, 7.0, 12.0])
def test_the_teachers_curvature_on_a_circle_of_radius_r_is_one_over_r(radius, lookahead):
    n = 2000
    road = Road.from_curvature(np.full(n, 1.0 / radius), np.full(n, 5.0), ds=0.1)
    i = 300
    kappa = pure_pursuit(road, road.xy[i], float(road.heading[i]), lookahead)
    assert abs(kappa - 1.0 / radius) < 1e-3 / radius  # the sampled circle's chords, to 0.1%


def test_a_straight_road_needs_no_steering_and_an_offset_car_steers_back():
    road = Road.from_curvature(np.zeros(400), np.full(400, 5.0), ds=0.5)
    assert road.xy[-1] == pytest.approx([199.5, 0.0]) and abs(pure_pursuit(road, np.array([10.0, 0.0]), 0.0)) < 1e-12
    left = pure_pursuit(road, np.array([10.0, 1.0]), 0.0)  # 1 m to the left: steer right
    assert left < 0 and pure_pursuit(road, np.array([10.0, -1.0]), 0.0) == pytest.approx(-left)
    i, off = road.offset(np.array([10.0, 1.0]))
    assert off == pytest.approx(1.0) and road.s[i] == pytest.approx(10.0)


def test_generated_roads_are_seeded_smooth_and_within_their_bounds():
    a = Road.generate(np.random.default_rng(3), length_m=2000)
    b = Road.generate(np.random.default_rng(3), length_m=2000)
    assert np.array_equal(a.xy, b.xy)
    assert np.max(np.abs(a.curvature)) <= 1 / 25 + 1e-12  # the minimum radius
    assert np.max(np.abs(np.diff(a.curvature))) < 0.02 * a.ds  # ramped, not stepped
    assert 4.0 - 1e-9 <= a.width.min() and a.width.max() <= 6.0 + 1e-9
    step = np.linalg.norm(np.diff(a.xy, axis=0), axis=1)
    assert np.allclose(step, a.ds, rtol=1e-3)  # arc length is what it says
    assert math.isclose(a.length, 2000.0)


def test_a_generated_road_never_comes_back_beside_itself():
    from scipy.spatial import cKDTree

    for seed in range(20):
        road = Road.generate(np.random.default_rng(seed), length_m=2000)
        assert np.max(np.abs(road.heading)) <= 1.2 + 0.05  # within the start's heading, give or take the ramps
        # no two stretches more than 60 m apart along the road lie within 25 m of each other
        pairs = cKDTree(road.xy).query_pairs(25.0, output_type="ndarray")
        assert not len(pairs) or np.max(np.abs(pairs[:, 0] - pairs[:, 1])) * road.ds < 60.0, seed
