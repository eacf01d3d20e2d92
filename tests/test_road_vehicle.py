"""ALVINN's plant (groundwork): the car on the road, its interventions, its retinas."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from nrc_cli.cli import app
from nrc_cli.plants.driving.road_vehicle import RoadVehicleConfig

runner = CliRunner()


def world(**kw):
    return RoadVehicleConfig(kind="road-vehicle", road_km=0.6, **kw).build(rng=np.random.default_rng(1))


def test_the_teacher_drives_the_road_without_an_intervention():
    plant = world()
    while not plant.at_end:
        plant.act(plant.teacher())
    assert plant.interventions == 0 and plant.crashes == 0
    assert plant.metres > 500 and plant.frames == plant.cost


def test_a_car_that_does_not_steer_leaves_the_road_and_is_put_back_on_it():
    plant = world()
    for _ in range(600):
        if plant.act(0.0):
            _, off = plant.state()
            assert abs(off) < 1e-6  # back on the centre line
    assert plant.interventions > 0


def test_the_world_is_the_seeds_and_the_retinas_have_their_sizes():
    a, b = world(), world()
    assert np.array_equal(a.trees, b.trees) and np.array_equal(a.road.xy, b.road.xy)
    cam, laser = world(camera_rows=12, laser_rows=3).sense()
    assert cam.shape == (12, 32) and laser.shape == (3, 32)
    assert 0.0 <= cam.min() and cam.max() <= 1.0 and 0.0 <= laser.min() and laser.max() <= 1.0
    varied, fixed = world(), world(lighting="fixed")
    rng = np.random.default_rng(0)
    assert not np.array_equal(varied.sense(rng)[0], varied.sense(np.random.default_rng(1))[0])  # lit per frame
    assert np.array_equal(fixed.sense(rng)[0], fixed.sense(np.random.default_rng(1))[0])


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("speed: 0", "plant.speed"),
        ("camera_rows: 0", "plant.camera_rows"),
        ("width_m: [1.0, 5.0]", "narrower than the car"),
        ("lighting: moonlight", "plant.lighting"),
    ],
)
def test_bad_road_settings_are_one_line_naming_the_key(write, setting, message):
    spec = write(f"plant: {{kind: road-vehicle, {setting}}}\nmethod: {{kind: analytic-ik}}\n")
    r = runner.invoke(app, ["validate", str(spec)])
    assert r.exit_code == 2 and message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
