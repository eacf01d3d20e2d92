"""ALVINN's laser retina (groundwork): pymunk ray casts."""

from __future__ import annotations

import numpy as np
import pymunk

from nrc_cli.plants.driving.vehicle import Car, CarParams
from nrc_cli.sensors.laser import Laser


def test_a_tree_straight_ahead_is_near_in_the_middle_columns_and_the_car_does_not_see_itself():
    car = Car(CarParams(), (0.0, 0.0, 0.0), 5.0)
    laser = Laser()
    empty = laser.scan(car.space, car.pose, ignore=car.shape.filter)
    tree = pymunk.Circle(car.space.static_body, 0.5, (8.0, 0.0))
    car.space.add(tree)
    seen = laser.scan(car.space, car.pose, ignore=car.shape.filter)
    mid = laser.cols // 2
    top = 0  # the level beams: only the tree returns them
    assert empty[top].max() == 0.0  # nothing within range at level: no activation
    assert seen[top, mid - 1 : mid + 1].min() > 0.7  # 7.5 m of 30: activation 0.75
    assert seen[top, 0] == 0.0 and seen[top, -1] == 0.0  # the edges of the view miss it
    # the lower rows meet the ground first where it is nearer than the tree
    assert np.allclose(seen[-1], empty[-1])
    assert np.allclose(seen[:, 0], empty[:, 0])


def test_a_short_tree_under_the_level_beam_is_not_seen_by_it():
    car = Car(CarParams(), (0.0, 0.0, 0.0), 5.0)
    stump = pymunk.Circle(car.space.static_body, 0.5, (8.0, 0.0))
    car.space.add(stump)
    laser = Laser()
    seen = laser.scan(car.space, car.pose, tree_height={stump: 1.0}, ignore=car.shape.filter)  # under the 1.5 m sensor
    assert seen[0].max() == 0.0
