"""ALVINN and its baselines on the road-vehicle plant (section 8.3.2): the network learns to
steer from its retinas, perturbed views teach recovery, the non-neural follower reads the road,
the oracle drives without an intervention, and a run folder has its road picture and GIF."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from nrc_cli.cli import app
from nrc_cli.methods.driving.alvinn import Alvinn, AlvinnConfig
from nrc_cli.methods.driving.base import perturbed_views
from nrc_cli.methods.driving.oracle import PurePursuitOracle, PurePursuitOracleConfig
from nrc_cli.methods.driving.road_follower import Finder, RoadFollower, RoadFollowerConfig
from nrc_cli.nets.hill import Hill
from nrc_cli.plants.driving.road import Road
from nrc_cli.plants.driving.road_vehicle import RoadVehicleConfig

runner = CliRunner()


@pytest.fixture(scope="module")
def plant():
    cfg = RoadVehicleConfig(kind="road-vehicle", road_km=0.5, train_roads=4, test_roads=2)
    return cfg.build(rng=np.random.default_rng(3))


@pytest.fixture(scope="module")
def test_views(plant):
    return perturbed_views(plant, "test", 2, 200, np.random.default_rng(4))


def score(pred, views, units=45, kappa_max=0.15):
    hill = Hill(units, kappa_max)
    kappa = np.array([v.kappa for v in views])
    return float(np.mean(np.abs(hill.position(pred) - hill.position(kappa)) <= 2))


def trained(plant, **kw):
    cfg = AlvinnConfig(kind="alvinn", epochs=15, drive_km=0.6, gif_frames=0, **kw)
    return Alvinn(cfg).fit(plant, np.random.default_rng(5), 400)


def test_alvinn_learns_to_predict_the_teachers_curvature_far_better_than_a_constant(plant, test_views):
    net = trained(plant)
    ours = score(net.predict(test_views), test_views)
    constant = score(np.full(len(test_views), net.constant_kappa()), test_views)
    assert ours > constant + 0.3, (ours, constant)
    assert net.history_["loss"][-1] < net.history_["loss"][0]
    assert net.net_.sizes == [30 * 32 + 8 * 32 + 1, 29, 46]  # figure 8.9's network


def test_a_network_trained_on_centred_views_alone_cannot_read_off_centre_ones(plant, test_views):
    perturbed = score(trained(plant).predict(test_views), test_views)
    centred = score(trained(plant, views="centred").predict(test_views), test_views)
    assert centred < perturbed - 0.15, (centred, perturbed)


def test_camera_only_has_no_laser_inputs_and_a_shuffled_laser_reads_other_views(plant, test_views):
    camera_only = trained(plant, laser="off")
    assert camera_only.net_.sizes[0] == 30 * 32 + 1
    shuffled = trained(plant, laser="shuffled")
    las = np.stack([v.laser for v in test_views[:20]])
    assert not np.array_equal(shuffled._laser(las, np.random.default_rng(0)), las)
    assert score(shuffled.predict(test_views), test_views) > 0.4


def test_the_follower_steers_straight_on_a_centred_straight_road_and_back_when_off_it():
    road = Road.from_curvature(np.zeros(600), np.full(600, 5.0), ds=0.5)
    cfg = RoadVehicleConfig(kind="road-vehicle", road_km=0.3, trees_per_km=0, lighting="fixed")
    plant = cfg.build(rng=np.random.default_rng(0))
    plant.scene.road = road
    plant.scene.index = type(plant.scene.index)(road.xy)
    finder = Finder(plant.camera, plant.car.p.rear, 7.0)
    centred, _ = finder.kappa(plant.camera.render(plant.scene, (100.0, 0.0, 0.0)), None)
    left, _ = finder.kappa(plant.camera.render(plant.scene, (100.0, 1.0, 0.0)), None)
    right, _ = finder.kappa(plant.camera.render(plant.scene, (100.0, -1.0, 0.0)), None)
    assert abs(centred) < 0.005
    assert left < -0.02 and right > 0.02  # 1 m left of the centre: turn right, and the mirror of it
    assert math.isclose(left, -right, rel_tol=0.1)


def test_the_oracle_drives_the_held_out_road_with_no_intervention(plant):
    oracle = PurePursuitOracle(PurePursuitOracleConfig(kind="pure-pursuit-oracle", drive_km=0.8, gif_frames=0))
    out = oracle.fit(plant, None, 0).evaluate(plant, np.random.default_rng(0), 10)
    assert out.metrics["interventions_per_km"] == 0.0 and out.metrics["autonomy"] == 1.0
    assert 0.79 < out.metrics["km_driven"] <= 0.81
    assert out.metrics["offset_mean_m"] < 0.2


def test_a_car_that_will_not_steer_is_counted_off_the_road(plant):
    class Straight(PurePursuitOracle):
        def controller(self, rng):
            return type("Hold", (), {"output": None, "step": lambda self, c, l, w: 0.0})()

    out = Straight(PurePursuitOracleConfig(kind="pure-pursuit-oracle", drive_km=0.8, gif_frames=0)).evaluate(
        plant, np.random.default_rng(0), 10
    )
    assert out.metrics["interventions_per_km"] > 1 and out.metrics["autonomy"] < 1.0


def test_the_follower_reads_held_out_views_better_than_a_constant(plant, test_views):
    follower = RoadFollower(RoadFollowerConfig(kind="road-follower")).fit(plant, None, 0)
    assert score(follower.predict(test_views), test_views) > 0.5


def test_a_run_saves_the_road_picture_and_the_drive_animation(write, tmp_path):
    spec = write(
        "name: tiny-alvinn\nseed: 2\nplant: {kind: road-vehicle, road_km: 0.3, train_roads: 2, test_roads: 1}\n"
        "method: {kind: alvinn, epochs: 3, drive_km: 0.2, gif_frames: 8}\nbudget: {trials: 60}\n"
        "evaluate: {n_targets: 40}\n"
    )
    r = runner.invoke(app, ["run", str(spec), "--out", str(tmp_path / "runs")])
    assert r.exit_code == 0, r.output
    [folder] = (tmp_path / "runs" / "tiny-alvinn").iterdir()
    assert (folder / "road.png").stat().st_size > 10_000
    gif = (folder / "drive.gif").read_bytes()
    assert gif[:6] in (b"GIF87a", b"GIF89a") and gif.count(b"\x21\xf9") >= 8  # one graphic control block a frame


def test_a_car_that_stops_on_the_road_is_reported_stalled_not_waited_for(plant):
    from nrc_cli.errors import Stalled

    class Brake(PurePursuitOracle):
        def controller(self, rng):
            def step(self, camera, laser, world):
                world.car.target_speed = 0.0  # the car brakes to a halt and stays there
                return 0.0

            return type("Brake", (), {"output": None, "step": step})()

    with pytest.raises(Stalled, match="no headway"):
        Brake(PurePursuitOracleConfig(kind="pure-pursuit-oracle", drive_km=0.8, gif_frames=0)).evaluate(
            plant, np.random.default_rng(0), 10
        )


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("method: {kind: road-follower}\nplant: {kind: road-vehicle, camera_rows: 2}", "needs at least 3 camera rows"),
        ("method: {kind: alvinn, drive_km: 50}", "method.drive_km"),
        ("method: {kind: alvinn, laser: infrared}", "method.laser"),
        ("method: {kind: alvinn, hidden: 0}", "method.hidden"),
    ],
)
def test_bad_alvinn_settings_are_one_line_naming_the_key(write, setting, message):
    spec = write(setting + "\n" if "plant:" in setting else f"plant: {{kind: road-vehicle}}\n{setting}\n")
    r = runner.invoke(app, ["validate", str(spec)])
    assert r.exit_code == 2 and message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
