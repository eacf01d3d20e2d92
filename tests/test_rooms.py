"""The rooms plant, the sonar, the Hopfield networks and the planners (section 8.3.1): the
mechanisms behind the suite's claims, at small sizes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from nrc_cli.cli import app
from nrc_cli.nets.hopfield import DenseHopfield, Hopfield
from nrc_cli.planning import PLANNERS
from nrc_cli.planning.distance_transform import distance_field
from nrc_cli.planning.grid import grid_optimum, path_length
from nrc_cli.plants.mobile.rooms import RoomsConfig, reachable_from
from nrc_cli.sensors.sonar import Sonar, fuse, traverse
from nrc_cli.spec import load

from .conftest import ROOT

runner = CliRunner()


def nrc(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def five():
    """Five drawn rooms and their stored maps (8 scans each)."""
    plant = RoomsConfig(kind="rooms", count=5).build(rng=np.random.default_rng(1))
    rng = np.random.default_rng(2)
    return plant, np.stack([plant.stored_map(k, rng) for k in range(5)])


def test_drawn_rooms_share_walls_and_door_and_every_free_cell_is_reachable(five):
    plant, _ = five
    rooms, lay = plant.rooms, plant.layout
    assert rooms[:, 0].all() and rooms[:, :, 0].all() and rooms[:, :, -1].all()
    assert not rooms[:, -1, lay.door[0] : lay.door[1] + 1].any()  # the door, in every room
    for room in rooms:
        assert np.array_equal(reachable_from(~room, lay.entry), ~room)  # no pocket left unfilled
        assert 0.1 < room.mean() < 0.45
    overlap = np.mean([np.mean(a == b) for i, a in enumerate(rooms) for b in rooms[i + 1 :]])
    assert overlap > 0.6  # correlated, as real rooms are


@settings(max_examples=60, deadline=None)
@given(y=st.floats(0.01, 11.99), x=st.floats(0.01, 11.99), theta=st.floats(-math.pi, math.pi), reach=st.floats(0.5, 20))
def test_a_ray_marks_exactly_the_cells_it_crosses(y, x, theta, reach):
    flat, exits = traverse((12, 12), y, x, theta, reach)
    cells = [divmod(i, 12) for i in flat]
    t = np.linspace(0, reach, 200_000, endpoint=False)  # the end point itself has no length
    ry, rx = y + t * math.sin(theta), x + t * math.cos(theta)
    inside = (ry >= 0) & (ry < 12) & (rx >= 0) & (rx < 12)
    sampled = list(dict.fromkeys(zip(np.floor(ry[inside]).astype(int), np.floor(rx[inside]).astype(int), strict=True)))
    # the fine samples see the same cells in the same order (a cell a ray only grazes within
    # 1e-4 of a corner may be missed by the samples)
    assert set(sampled) <= set(cells) and len(cells) - len(sampled) <= 1
    assert exits == sorted(exits) and exits[-1] <= reach + 1e-9


def test_a_beam_marks_its_echo_occupied_the_cells_before_free_and_nothing_beyond():
    grid = np.zeros((5, 10), dtype=bool)
    grid[:, 7] = True
    sonar = Sonar(beams=1, range_cells=20, noise_cells=0.0, dropout=0.0)
    obs = fuse(sonar.scan(grid, 2.5, 0.5, 0.0, np.random.default_rng(0))).reshape(5, 10)
    assert list(obs[2]) == [-1] * 7 + [1, 0, 0]
    assert not obs[[0, 1, 3, 4]].any()
    dropped = Sonar(beams=1, range_cells=20, noise_cells=0.0, dropout=1.0)
    assert not fuse(dropped.scan(grid, 2.5, 0.5, 0.0, np.random.default_rng(0))).any()


def test_pseudo_inverse_stores_correlated_rooms_as_fixed_points_and_hebb_does_not(five):
    _, maps = five
    pinv, hebb, cov = (Hopfield(maps, r) for r in ("pseudo-inverse", "hebb", "covariance"))
    assert all(pinv.is_fixed_point(m) for m in maps)
    assert not any(hebb.is_fixed_point(m) for m in maps)  # the crosstalk of correlated maps
    assert pinv.weight_bytes == 1024 * 1024 * 4  # float32; the book's 1 Mbyte at one byte a weight
    # clamped recall from half of a stored map gives the map back
    observed = np.zeros(1024, dtype=bool)
    observed[:512] = True
    x = np.where(observed, maps[2], 0)
    out = pinv.recall_sync(pinv.start(x, observed), observed)
    assert np.array_equal(np.where(out.state > 0, 1, -1), maps[2]) and out.stop == "fixed"
    assert cov.energy(maps[0].astype(np.float32)) < cov.energy(-maps[0].astype(np.float32))
    dense = DenseHopfield(maps, beta=0.1).recall(x.astype(np.float32), observed)
    assert np.array_equal(dense.state, maps[2])


def test_asynchronous_recall_ends_at_a_fixed_point_of_the_network(five):
    _, maps = five
    net = Hopfield(maps, "pseudo-inverse")
    rng = np.random.default_rng(0)
    observed = rng.random(1024) < 0.3
    out = net.recall_async(net.start(np.where(observed, maps[1], 0), observed), observed, rng)
    s = out.state
    h = net.W @ s + net.b
    assert out.stop == "fixed" and np.all((np.sign(h) == s) | (h == 0) | observed)
    assert all(np.diff(out.energy) <= 1e-3)  # asynchronous updates never raise the energy


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_the_distance_transform_is_the_grid_optimum_on_small_grids(seed):
    rng = np.random.default_rng(seed)
    free = rng.random((7, 9)) > 0.3
    start, goal = (0, 0), (6, 8)
    free[start] = free[goal] = True
    opt = grid_optimum(free, start, goal)
    plan = PLANNERS["distance-transform"](free, start, goal)
    if math.isinf(opt):
        assert plan.path is None
    else:
        assert abs(path_length(plan.path) - opt) < 1e-9
        assert abs(path_length(PLANNERS["a-star"](free, start, goal).path) - opt) < 1e-9
        dist, _ = distance_field(free, goal)
        assert abs(dist[start] - opt) < 1e-9


def test_the_potential_field_is_trapped_in_a_u_and_the_distance_transform_is_not():
    free = np.ones((15, 15), dtype=bool)
    free[4, 4:11] = False  # a U open away from the goal, the robot inside it
    free[4:10, 4] = False
    free[4:10, 10] = False
    start, goal = (8, 7), (1, 7)
    pf = PLANNERS["potential-field"](free, start, goal, eta=25.0, rho0=2.0)
    assert pf.path is None and pf.info["local_minimum"] == 1.0
    dt = PLANNERS["distance-transform"](free, start, goal)
    assert dt.path[-1] == goal and abs(path_length(dt.path) - grid_optimum(free, start, goal)) < 1e-9


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("#####\n#...#\n#..#\n#...#\n##.##\n", "ragged row"),
        ("#####\n#...#\n#...#\n#...#\n#####\n", "no door"),
        ("#####\n#...#\n#...#\n#####\n##.##\n", "no way in"),
        ("#####\n#.x.#\n#...#\n#...#\n##.##\n", "unknown cell"),
    ],
)
def test_bad_room_files_are_one_line_naming_the_key(write, text, message):
    room = write(text, "room.txt")
    spec = write(f"plant: {{kind: rooms, files: [{room}]}}\nmethod: {{kind: hopfield-map}}\n")
    r = nrc("validate", spec)
    assert r.exit_code == 2 and message in r.stderr and "plant.files" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("plant.count=0", "plant.count"),
        ("plant.sensor.beams=0", "plant.sensor.beams"),
        ("method.goal=[0, 5]", "method.goal"),
        ("method.planner=distance-transfrom", "did you mean"),
    ],
)
def test_bad_room_settings_are_one_line(override, message):
    r = nrc("validate", ROOT / "configs" / "hopfield-map.yaml", "--set", override)
    assert r.exit_code == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_a_specs_room_files_are_relative_to_the_spec_not_the_working_directory(tmp_path, monkeypatch):
    """configs/hopfield-map-drawn.yaml names rooms/office.txt: from any folder it reads the one
    beside it, and records its path as the suite's config: paths are (relative to the working
    folder inside it, else absolute); a path given by --set is the working folder's."""
    monkeypatch.chdir(tmp_path)
    [(_, spec)] = load(ROOT / "configs" / "hopfield-map-drawn.yaml")
    assert spec.plant.files == [
        str((ROOT / "configs" / "rooms" / f).resolve()) for f in ("office.txt", "kitchen.txt", "study.txt")
    ]
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "room.txt").write_text((ROOT / "configs" / "rooms" / "office.txt").read_text())
    [(_, spec)] = load(ROOT / "configs" / "hopfield-map-drawn.yaml", ["plant.files=[mine/room.txt]"])
    assert spec.plant.files == ["mine/room.txt"]
    monkeypatch.chdir(ROOT)
    [(_, spec)] = load(ROOT / "configs" / "hopfield-map-drawn.yaml")
    assert spec.plant.files[0] == str(Path("configs") / "rooms" / "office.txt")  # as written before the rule


def test_a_goal_inside_furniture_of_a_drawn_room_is_refused():
    r = nrc("validate", ROOT / "configs" / "hopfield-map-drawn.yaml", "--set", "method.goal=[2, 3]")
    assert r.exit_code == 2 and "inside a wall or furniture of configs/rooms/office.txt" in r.stderr


def test_hopfield_map_runs_saves_figure_8_8_and_is_deterministic(tmp_path):
    args = ("run", ROOT / "configs" / "hopfield-map.yaml", "--set", "evaluate.n_targets=40", "--out", tmp_path)
    assert nrc(*args).exit_code == 0
    assert nrc(*args).exit_code == 0
    a, b = sorted((tmp_path / "hopfield-map").iterdir())
    assert (a / "metrics.json").read_bytes() == (b / "metrics.json").read_bytes()
    assert (a / "rooms.png").read_bytes()[:4] == b"\x89PNG"


def test_every_room_map_method_on_a_seed_meets_the_same_rooms_scans_and_goals():
    """A baseline is a run of its own method: on the same seed it meets the network's trials,
    also when the network's recall draws (asynchronous updates, a random start): the recall
    and the planner draw from streams of their own."""
    import nrc_cli

    spec, sets = ROOT / "configs" / "hopfield-map.yaml", {"evaluate.n_targets": 30}
    drawing = {"kind": "hopfield-map", "update": "async", "init": "random"}
    methods = (drawing, {"kind": "nearest-map"}, {"kind": "scan-only"}, {"kind": "stored-map"})
    runs = [nrc_cli.run(spec, set=sets | {"method": m}) for m in methods]
    first = runs[0]
    for r in runs[1:]:
        np.testing.assert_array_equal(r.arrays["trial"], first.arrays["trial"])  # the first trial's room and goal
        np.testing.assert_array_equal(r.arrays["scan"], first.arrays["scan"])
        assert r.metrics["scan_seen_fraction"] == first.metrics["scan_seen_fraction"]  # every trial's scan
    assert runs[3].metrics["plan_success_rate"] >= runs[2].metrics["plan_success_rate"]  # the ceiling, the floor


def test_the_retired_baselines_switch_says_where_the_baselines_went():
    for config, key in (("hopfield-map", "baselines"), ("alvinn", "baselines"), ("soft-arm-som", "baselines"),
                        ("soft-arm-fel", "baseline")):  # fmt: skip
        r = nrc("validate", ROOT / "configs" / f"{config}.yaml", "--set", f"method.{key}=true")
        assert r.exit_code == 2 and "no longer a setting" in r.stderr, r.stderr
        assert "of its own" in r.stderr or "of their own" in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_arm_wear_on_the_rooms_is_refused_in_one_line(write):
    spec = write("plant: {kind: rooms}\nmethod: {kind: hopfield-map}\nperturb: [{kind: link-length, at: 1}]\n")
    r = nrc("validate", spec)
    assert r.exit_code == 2 and "needs an arm" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_what_cannot_be_measured_says_why_instead_of_diverging(tmp_path):
    import json

    few = nrc("run", ROOT / "configs" / "path-planning.yaml", "--set", "evaluate.n_targets=1", "--seed", "5",
              "--no-save", "--format", "json")  # fmt: skip
    [run] = json.loads(few.stdout)
    assert run["status"] == "stalled" and "out of sight" in run["error"]
    blind = nrc("run", ROOT / "configs" / "hopfield-map.yaml", "--set", "evaluate.n_targets=5", "--set",
                "plant.sensor.beams=1", "--set", "method={kind: scan-only, unknown: occupied}", "--set",
                "plant.sensor.dropout=1.0", "--no-save", "--format", "json")  # fmt: skip
    [run] = json.loads(blind.stdout)  # sees nothing: every unknown cell a wall, no path anywhere
    assert run["status"] == "collapsed" and "no planned path" in run["error"]
