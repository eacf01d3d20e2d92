"""Hostile input on the surfaces added since the first hardening (issue 23): room files and the
sonar, the road world, the soft arm, sweeps and grids, --resume, compare and report on damaged
folders, the Python API, the Gymnasium environments, YAML itself, and where nrc writes. Each
problem is refused in one line (exit 2; a SpecError or UsageError from Python) or handled, and
nothing hangs."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import time
import warnings
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import nrc_cli as nrc
from nrc_cli import runner
from nrc_cli.cli import app
from nrc_cli.errors import NrcError, SpecError, UsageError
from nrc_cli.spec import load

from .conftest import ROOT

cli = CliRunner()
CONFIGS = ROOT / "configs"


def run_cli(*args):
    return cli.invoke(app, [str(a) for a in args])


def one_line_exit_2(result, *needles: str) -> str:
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


@contextmanager
def within(seconds: int):
    """Fail (rather than hang the test suite) if the block takes longer than ``seconds``."""

    def alarm(signum, frame):
        raise TimeoutError(f"took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


# -- 1. YAML: aliases that explode, integers of thousands of digits, nesting thousands deep -------------
def laughs(depth: int = 9) -> str:
    text = "x0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n"
    for i in range(1, depth):
        text += f"x{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n"
    return text


@pytest.mark.parametrize(
    "where",
    ["method: {kind: analytic-ik, branch: *a8}", "budget: *a8", "description: *a8", "expect: {success_rate: *a8}"],
)
def test_an_alias_bomb_is_refused_in_one_line_at_once(tmp_path, where):
    spec = tmp_path / "bomb.yaml"
    spec.write_text(laughs() + "plant: {kind: planar-arm}\n" + where + "\n")
    with within(20):
        for command in ("validate", "run"):
            one_line_exit_2(run_cli(command, spec, *(["--no-save"] if command == "run" else [])), "aliases expand it")


def test_aliases_the_suite_uses_still_work_and_an_alias_cycle_is_refused(tmp_path):
    assert len(load(ROOT / "experiments.yaml")) > 100  # it uses &static-map and <<: *static-map
    cycle = tmp_path / "cycle.yaml"
    cycle.write_text("plant: &p {kind: planar-arm, x: *p}\n")
    r = run_cli("validate", cycle)
    assert r.exit_code == 2 and "Traceback" not in r.stderr


@pytest.mark.parametrize(
    "args",
    [
        ("--set", "seed=" + "9" * 5000),
        ("--set", "plant.lengths=[" + "1" * 5000 + ", 0.5]"),
        ("--set", "description=" + "[" * 5000),
    ],
    ids=["seed-digits", "length-digits", "nesting"],
)
def test_huge_integers_and_deep_nesting_are_one_line_spec_errors(args):
    with within(20):
        line = one_line_exit_2(run_cli("validate", CONFIGS / "analytic-ik-planar.yaml", *args))
    assert "digits" in line or "nest" in line


def test_a_grid_value_of_thousands_of_digits_is_refused(tmp_path):
    r = run_cli("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", "seed=1", "--out", tmp_path / "s")
    one_line_exit_2(r, "seed cannot be swept")
    r = run_cli("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", "plant.l1=" + "7" * 5000, "--out", tmp_path)
    one_line_exit_2(r, "digits")


# -- 7. YAML 1.2: no base-60 numbers, off is text -------------------------------------------------------
@pytest.mark.parametrize("value", ["20:30", "20:30:2:4", "1:30"])
def test_base_60_numbers_are_not_read_as_numbers(value):
    line = one_line_exit_2(
        run_cli("validate", CONFIGS / "analytic-ik-planar.yaml", "--set", f"evaluate.n_targets={value}")
    )
    assert "base-60" in line and value in line


def test_yaml_1_2_values_read_as_written():
    [(_, spec)] = load(CONFIGS / "alvinn.yaml", ["method.laser=off", "description=2026-01-02", "seed=010"])
    assert spec.method.laser == "off" and spec.description == "2026-01-02" and spec.seed == 10
    [(_, spec)] = load(CONFIGS / "analytic-ik-planar.yaml", ["evaluate.n_targets=1e3", "seed=0x10", "seed=1_000"])
    assert spec.evaluate.n_targets == 1000 and spec.seed == 1000


# -- 2. what is not a regular file is not read --------------------------------------------------------------
@pytest.mark.parametrize("device", ["fifo", "/dev/zero"])
def test_a_fifo_or_a_device_as_a_room_file_is_refused(tmp_path, device):
    path = tmp_path / "fifo" if device == "fifo" else Path(device)
    if device == "fifo":
        os.mkfifo(path)
    with within(20):
        one_line_exit_2(
            run_cli("validate", CONFIGS / "hopfield-map-drawn.yaml", "--set", f"plant.files=[{path}]"),
            "plant.files",
            "not a regular file",
        )


def test_a_room_file_too_large_for_a_room_is_refused(tmp_path):
    big = tmp_path / "big.txt"
    big.write_text(("#" * 300 + "\n") * 300)
    one_line_exit_2(run_cli("validate", CONFIGS / "hopfield-map-drawn.yaml", "--set", f"plant.files=[{big}]"), "larger")


# -- 3./4./12. rates, sizes and steps need bounds that say why; costs are estimated for every plant ----------
@pytest.mark.parametrize(
    ("config", "assignment", "needle"),
    [
        ("alvinn", "plant.speed=1e-3", "plant.speed"),
        ("alvinn", "plant.control_hz=1e-9", "plant.control_hz"),
        ("alvinn", "plant.light_every_m=1e-3", "plant.light_every_m"),
        ("alvinn", "plant.camera_rows=1000", "plant.camera_rows"),
        ("alvinn", "plant.width_m=[1e308, 1e308]", "plant.width_m"),
        ("alvinn", "method.drive_km=1e-9", "method.drive_km"),
        ("hopfield-map", "plant.sensor.beams=10000", "plant.sensor.beams"),
        ("hopfield-map", "plant.sensor={kind: sonar, beams: 400, sub_rays: 30}", "rays a scan"),
        ("soft-arm-fel", "plant.dynamics.step_s=1e-9", "plant.dynamics.step_s"),
        ("soft-arm-fel", "plant.masses=[-1, -1, -1]", "plant.masses"),
        ("soft-arm-fel", "plant.rest_length_m=1e-300", "pulls nothing"),
        ("feedback-error", "plant.dt=1e-9", "plant.dt"),
        ("path-planning", "method.sa_t0=1e308", "method.sa_t0"),
        ("path-planning", "method.sa_t1=10", "sa_t1"),
        ("path-planning", "method.sa_trials=1", "method.sa_trials"),
        ("path-planning", "method.sa_penalty=1e-300", "method.sa_penalty"),
        ("path-planning", "method.goal=[30, 15]", "nothing to plan"),
        ("hopfield-map", "method.goal=[30, 15]", "nothing to plan"),
        ("alvinn", "plant.lookahead_m=1e-300", "plant.lookahead_m"),
        ("soft-arm-nominal", "plant.workspace.hi.0=-1", "every lower bound must be below its upper bound"),
        ("soft-arm-nominal", "plant.workspace.hi=[1, 1]", "workspace.hi needs 3 values"),
    ],
)
def test_rates_sizes_and_steps_no_experiment_needs_are_refused(config, assignment, needle):
    r = run_cli("run", CONFIGS / f"{config}.yaml", "--quick", "--no-save", "--set", assignment)
    assert r.exit_code == 2 and needle in r.stderr and "internal error" not in r.stderr, r.stderr


@pytest.mark.parametrize(
    ("assignments", "needle"),
    [
        (["plant.train_roads=1000", "plant.road_km=100"], "training roads"),
        (["evaluate.n_targets=10000000"], "test views"),
    ],
)
def test_a_road_world_too_large_for_the_memory_is_refused_with_its_estimate(assignments, needle):
    sets = [a for s in assignments for a in ("--set", s)]
    r = run_cli("run", CONFIGS / "alvinn.yaml", "--no-save", *sets)
    line = one_line_exit_2(r, "GiB", needle)
    assert "would need about" in line


def test_every_family_estimates_its_runs_time_from_its_plants_rates_and_sizes():
    def seconds(config, *sets):
        [(_, spec)] = load(CONFIGS / f"{config}.yaml", list(sets))
        return runner.work_needed(runner.resolve(spec, quick=True))[0]

    # a drive at 1 m/s takes 8 times the frames of one at 8 m/s (the follower only drives)
    follower = "method={kind: road-follower}"
    assert seconds("alvinn", follower, "plant.speed=1") > 5 * seconds("alvinn", follower, "plant.speed=8")
    assert seconds("alvinn", "plant.camera_rows=120", "plant.camera_cols=128") > 5 * seconds("alvinn")
    assert seconds("hopfield-map", "plant.sensor.beams=450") > 1.5 * seconds("hopfield-map")
    assert seconds("soft-arm-fel", "method.period_s=20") > 5 * seconds("soft-arm-fel")
    assert seconds("feedback-error", "plant.dt=1e-4") > 5 * seconds("feedback-error")
    # a soft reach settles its muscles (measured at full budget: 54 s against 17.5 s on arm3)
    assert seconds("soft-arm-som") > 1.5 * seconds("som-jacobian")
    [(_, spec)] = load(CONFIGS / "ffn-specialised-planar.yaml", ["budget.trials=10000000"])
    assert runner.work_needed(runner.resolve(spec))[0] > 600
    # a third of the box's targets are out of reach, and each is searched for its nearest reach
    # (measured: 10,000,000 targets take about 17 min)
    [(_, spec)] = load(CONFIGS / "analytic-ik-planar.yaml", ["evaluate.n_targets=10000000"])
    assert runner.work_needed(runner.resolve(spec))[0] > 600
    [(_, spec)] = load(CONFIGS / "soft-arm-fel.yaml", ["method.period_s=1e3"])
    why, warning = runner.preflight(runner.resolve(spec, quick=True), 2**40)
    assert why is None and "estimated to take about" in warning and "periods of 1000 s" in warning


def test_a_run_estimated_to_take_long_is_said_so_and_beats_while_it_runs(monkeypatch):
    from nrc_cli import engines
    from nrc_cli.methods.reaching.analytic_ik import AnalyticIK

    monkeypatch.setattr(engines, "HEARTBEAT_S", 0.2)
    monkeypatch.setattr(AnalyticIK, "target_s", 1.0)  # so 1,000 targets are estimated at 17 min
    slow = runner.run

    def run(spec, **kw):
        time.sleep(0.6)  # a run that reports no progress of its own
        return slow(spec, **kw)

    monkeypatch.setattr(runner, "run", run)
    r = run_cli("run", CONFIGS / "analytic-ik-planar.yaml", "--quick", "--no-save", "--jobs", "1")
    assert r.exit_code == 0, r.stderr
    assert "estimated to take about 17 min" in r.stderr and "still running after" in r.stderr


def test_a_sweep_of_a_billion_points_is_refused_before_it_is_built():
    grid = {"plant.l1": range(1000), "plant.l2": range(1000), "evaluate.n_targets": range(1, 1001)}
    t0 = time.perf_counter()
    with pytest.raises(UsageError, match="1,000,000,000 runs"):
        nrc.sweep(CONFIGS / "analytic-ik-planar.yaml", grid)
    assert time.perf_counter() - t0 < 30


# -- 5./14. files nrc reads back are validated by the model that wrote them --------------------------------
@pytest.fixture(scope="module")
def suite_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    assert run_cli("run", CONFIGS / "analytic-ik-planar.yaml", "--out", out).exit_code == 0
    return out


def _damage(folder: Path, name: str, change) -> None:
    path = folder / name
    data = json.loads(path.read_text())
    data = change(data)
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)


DAMAGE = {
    "metric-a-string": ("metrics.json", lambda d: {**d, "success_rate": "high"}),
    "metric-a-list": ("metrics.json", lambda d: {**d, "success_rate": [1]}),
    "metric-a-dict": ("metrics.json", lambda d: {**d, "success_rate": {"a": 1}}),
    "metric-400-digits": ("metrics.json", lambda d: '{"success_rate": ' + "9" * 400 + "}"),
    "metrics-a-list": ("metrics.json", lambda d: [1, 2]),
    "result-metric-a-string": ("result.json", lambda d: {**d, "metrics": {"success_rate": "x"}}),
    "result-seed-a-list": ("result.json", lambda d: {**d, "seed": [1]}),
    "result-seed-a-string": ("result.json", lambda d: {**d, "seed": "one"}),
    "result-name-a-list": ("result.json", lambda d: {**d, "name": ["a"]}),
    "result-a-list": ("result.json", lambda d: [d]),
}


CASES = [("compare", case) for case in DAMAGE] + [
    ("report", case) for case in DAMAGE if DAMAGE[case][0] == "result.json"
]


@pytest.mark.parametrize(("command", "case"), CASES, ids=[f"{c}-{k}" for c, k in CASES])
def test_compare_and_report_on_a_damaged_run_folder_name_the_file_in_one_line(suite_out, tmp_path, case, command):
    """(report reads a run's metrics from its result.json, compare from metrics.json)"""
    damaged = tmp_path / "damaged"
    shutil.copytree(suite_out, damaged)
    name, change = DAMAGE[case]
    [folder] = list(damaged.glob("*/*"))
    _damage(folder, name, change)
    args = ("compare", suite_out, damaged) if command == "compare" else ("report", damaged, "-o", tmp_path / "r.html")
    one_line_exit_2(run_cli(*args), name)


@pytest.fixture(scope="module")
def sweep_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep") / "s"
    r = run_cli("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", "evaluate.n_targets=50,60", "--no-figures",
                "--out", folder)  # fmt: skip
    assert r.exit_code == 0, r.stderr
    return folder


SWEEP_DAMAGE = {
    "sweep-json-a-list": ("sweep.json", lambda d: [d]),
    "grid-a-string": ("sweep.json", lambda d: {**d, "grid": "evaluate.n_targets"}),
    "seeds-strings": ("sweep.json", lambda d: {**d, "seeds": ["1"]}),
    "record-metric-a-string": ("sweep.jsonl", None),
}


@pytest.mark.parametrize("case", list(SWEEP_DAMAGE))
def test_report_and_resume_on_a_damaged_sweep_folder_name_the_file(sweep_folder, tmp_path, case):
    damaged = tmp_path / "s"
    shutil.copytree(sweep_folder, damaged)
    name, change = SWEEP_DAMAGE[case]
    if change is None:
        lines = (damaged / name).read_text().splitlines()
        rec = json.loads(lines[0])
        rec["metrics"]["success_rate"] = "high"
        (damaged / name).write_text("\n".join([json.dumps(rec), *lines[1:]]) + "\n")
    else:
        _damage(damaged, name, change)
    one_line_exit_2(run_cli("report", damaged, "-o", tmp_path / "r.html"), name)


def test_compare_takes_a_sweep_folder(sweep_folder, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(sweep_folder, copy)
    r = run_cli("compare", sweep_folder, copy)
    assert r.exit_code == 0 and "2 runs" in r.stdout, (r.stdout, r.stderr)


def test_report_skips_a_fifo_arrays_file_and_says_what_it_left_out(suite_out, tmp_path):
    damaged = tmp_path / "damaged"
    shutil.copytree(suite_out, damaged)
    [folder] = list(damaged.glob("*/*"))
    (folder / "arrays.npz").unlink()
    os.mkfifo(folder / "arrays.npz")
    half = damaged / "analytic-ik-planar" / "20000101-000000-s1"
    half.mkdir()
    (half / "metrics.json").write_text("{}")
    with within(30):
        r = run_cli("report", damaged, "-o", tmp_path / "r.html")
    assert r.exit_code == 2 and "arrays.npz: is not a regular file" in r.stderr, r.stderr
    (folder / "arrays.npz").unlink()
    r = run_cli("report", damaged, "-o", tmp_path / "r.html")
    assert r.exit_code == 0 and f"{half}: left out: no result.json" in r.stderr, r.stderr


def test_the_markdown_summary_escapes_what_markdown_would_read():
    from nrc_cli.pages import _md

    assert _md("a|b *c* [d](e) <f> `g` _h_") == r"a\|b \*c\* \[d\]\(e\) \<f\> \`g\` \_h\_"


# -- 8. sweeps ------------------------------------------------------------------------------------------------
def test_a_quick_sweep_is_resumed_only_as_a_quick_one(tmp_path):
    folder = tmp_path / "s"
    base = ("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", "evaluate.n_targets=50,60", "--no-figures")
    assert run_cli(*base, "--quick", "--out", folder).exit_code == 0
    one_line_exit_2(run_cli(*base, "--resume", folder), "with --quick")
    assert run_cli(*base, "--quick", "--resume", folder).exit_code == 0


@pytest.mark.parametrize("key", ["seed", "seeds", "name"])
def test_keys_the_sweep_sets_itself_cannot_be_swept(tmp_path, key):
    r = run_cli("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", f"{key}=1,2", "--out", tmp_path / "s")
    one_line_exit_2(r, f"{key} cannot be swept")


def test_a_grid_of_mappings_with_colons_is_a_list_not_a_range(tmp_path):
    grid = "method=[{kind: analytic-ik, branch: elbow-up}, {kind: dls-ik}]"
    r = run_cli("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", grid, "--quick", "--no-figures", "--out",
                tmp_path / "s")  # fmt: skip
    assert r.exit_code == 0, r.stderr
    assert len((tmp_path / "s" / "sweep.jsonl").read_text().splitlines()) == 2


def test_the_python_sweep_takes_lists_mappings_and_commas_as_values():
    grid = {
        "method": [{"kind": "analytic-ik", "branch": "elbow-up"}, {"kind": "analytic-ik", "branch": "elbow-down"}],
        "description": ["one, two", "three"],
        "plant.lengths": [[0.5, 0.5], [0.6, 0.4]],
    }
    result = nrc.sweep(CONFIGS / "analytic-ik-planar.yaml", grid, quick=True)
    assert len(result.rows) == 8 and all(r["seeds_ok"] == 1 for r in result.rows)


def test_two_sweeps_into_one_folder_at_once_are_refused(tmp_path):
    from nrc_cli import sweeps

    folder = tmp_path / "s"
    base = ("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", "evaluate.n_targets=50,60", "--no-figures")
    folder.mkdir()
    (folder / ".sweep.lock").write_text(f"{os.getppid()}\n")  # a sweep under way there, in a process that runs
    one_line_exit_2(run_cli(*base, "--out", folder), "another sweep")
    (folder / ".sweep.lock").unlink()
    with sweeps.holding(folder):
        assert (folder / ".sweep.lock").read_text().strip() == str(os.getpid())
    assert not (folder / ".sweep.lock").exists()  # released
    assert run_cli(*base, "--out", folder).exit_code == 0
    (folder / ".sweep.lock").write_text("999999999\n")  # left by a killed sweep: taken over
    assert run_cli(*base, "--resume", folder).exit_code == 0


# -- 9. an unstable loop, too little driving ---------------------------------------------------------------------
def test_a_planner_that_reaches_no_goal_ends_collapsed_saying_which_not_diverged():
    [(_, spec)] = load(CONFIGS / "path-planning.yaml", ["evaluate.n_targets=1"])
    result = runner.run(spec, quick=True)
    assert result.status == "collapsed" and "reached no goal" in result.error, (result.status, result.error)


def test_a_muscle_loop_that_oscillates_ends_diverged_with_its_metrics():
    [(_, spec)] = load(CONFIGS / "soft-arm-fel.yaml", ["method.kp=30"])
    result = runner.run(spec, quick=True)
    assert result.status == "diverged" and "unstable" in result.error
    assert result.metrics["rms_err_deg"] > math.degrees(spec.method.amplitude / math.sqrt(2))
    assert runner.run(load(CONFIGS / "soft-arm-fel.yaml")[0][1], quick=True).status == "ok"


# -- 10. the API keeps results it could not save -------------------------------------------------------------------
def test_the_api_returns_results_it_could_not_save_with_a_warning(tmp_path):
    locked = tmp_path / "locked"
    locked.write_text("a file, not a folder")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = nrc.run(CONFIGS / "analytic-ik-planar.yaml", quick=True, save=True, out=locked / "runs")
    assert result.metrics["success_rate"] == 1.0
    assert any("could not save" in str(w.message) for w in caught) and "could not save" in result.warnings[0]


def test_an_empty_folder_name_is_refused_not_the_working_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = nrc.run(CONFIGS / "analytic-ik-planar.yaml", quick=True)
    with pytest.raises(NrcError, match="empty"):
        result.save("")
    one_line_exit_2(run_cli("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", "evaluate.n_targets=5,6",
                            "--out", ""), "--out")  # fmt: skip
    assert list(tmp_path.iterdir()) == []


# -- 13. every file lands inside the folder the user named ----------------------------------------------------------
@pytest.mark.parametrize("kind", ["fifo", "symlink", "device"])
def test_report_writes_only_a_regular_file_or_a_new_path(suite_out, tmp_path, kind):
    target = tmp_path / "target"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "symlink":
        (tmp_path / "elsewhere").write_text("kept")
        target.symlink_to(tmp_path / "elsewhere")
    else:
        target = Path("/dev/null")
    with within(20):
        one_line_exit_2(run_cli("report", suite_out, "-o", target), str(target))
    assert Path("/dev/null").is_char_device()
    if kind == "symlink":
        assert (tmp_path / "elsewhere").read_text() == "kept" and target.is_symlink()


def test_init_does_not_follow_a_planted_link(tmp_path):
    folder, outside = tmp_path / "suite", tmp_path / "outside"
    folder.mkdir()
    outside.mkdir()
    (folder / ".experiments.yaml.tmp").symlink_to(outside / "planted")  # the old temporary name
    (folder / "configs").symlink_to(outside)  # a folder that leads outside
    r = run_cli("init", folder)
    one_line_exit_2(r, "leads outside")
    assert list(outside.iterdir()) == []
    (folder / "configs").unlink()
    assert run_cli("init", folder).exit_code == 0
    assert list(outside.iterdir()) == [] and (folder / "configs" / "alvinn.yaml").is_file()


def test_a_sweep_writes_its_figures_inside_its_folder(tmp_path):
    base = ("sweep", CONFIGS / "analytic-ik-planar.yaml", "--grid", "evaluate.n_targets=5,6")
    one_line_exit_2(run_cli(*base, "--metric", "../x", "--out", tmp_path / "s"), "no such metric")
    one_line_exit_2(run_cli(*base, "--metric", "/tmp/x", "--out", tmp_path / "t"), "no such metric")
    (tmp_path / "runs-elsewhere").mkdir()
    (tmp_path / "u").mkdir()
    (tmp_path / "u" / "runs").symlink_to(tmp_path / "runs-elsewhere")
    r = run_cli(*base, "--out", tmp_path / "u")
    assert r.exit_code == 2 and "leads outside" in r.stderr, r.stderr
    assert list((tmp_path / "runs-elsewhere").iterdir()) == []


def test_run_folders_are_not_written_through_a_planted_link(tmp_path):
    out, elsewhere = tmp_path / "runs", tmp_path / "elsewhere"
    out.mkdir()
    elsewhere.mkdir()
    (out / "analytic-ik-planar").symlink_to(elsewhere)
    r = run_cli("run", CONFIGS / "analytic-ik-planar.yaml", "--quick", "--out", out)
    assert r.exit_code == 2 and "leads outside" in r.stderr, r.stderr
    assert list(elsewhere.iterdir()) == []


# -- 6./11. the Gymnasium environments --------------------------------------------------------------------------------
gym = pytest.importorskip("gymnasium")  # the dev extra installs it
import nrc_cli.envs  # noqa: E402  (registers the environments)


@pytest.mark.parametrize(
    ("env_id", "settings"),
    [
        ("nrc/Rooms-v0", {"sensor": {"kind": "sonar", "beams": 10000, "sub_rays": 100}}),
        ("nrc/RoadFollow-v0", {"camera_rows": 1000, "camera_cols": 1000}),
        ("nrc/Rooms-v0", {"max_steps": math.inf}),
        ("nrc/Arm3Reach-v0", {"step": math.inf}),
        ("nrc/Arm3Track-v0", {"seconds": math.nan}),
        ("nrc/Rooms-v0", {"collision_penalty": math.inf}),
    ],
)
def test_environments_refuse_settings_that_would_hang_or_are_not_finite(env_id, settings):
    with within(30), pytest.raises(SpecError):
        gym.make(env_id, **settings)


def test_a_room_environment_refuses_a_fifo_as_a_room_file(tmp_path):
    os.mkfifo(tmp_path / "fifo")
    with within(20), pytest.raises(SpecError, match="not a regular file"):
        gym.make("nrc/Rooms-v0", files=[str(tmp_path / "fifo")])


@pytest.mark.parametrize("bad", [[math.nan, 0.0, 0.0], [0.0, 0.0], [[0.0, 0.0, 0.0]], [math.inf, 0, 0], "up"])
def test_a_reach_environment_refuses_an_action_that_is_not_finite_or_of_its_shape(bad):
    env = gym.make("nrc/Arm3Reach-v0").unwrapped
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array(bad, dtype=object) if isinstance(bad, str) else bad)
    obs, reward, *_ = env.step(np.array([5.0, -5.0, 0.0]))  # finite and beyond: clipped to [-1, 1]
    assert np.isfinite(obs).all() and math.isfinite(reward)


@pytest.mark.parametrize("bad", [-1, 8, 2.7, np.float64(1.0), [1], "1"])
def test_the_rooms_environment_refuses_an_action_that_is_not_one_of_its_moves(bad):
    env = gym.make("nrc/Rooms-v0").unwrapped
    env.reset(seed=1)
    with pytest.raises(ValueError, match="whole number"):
        env.step(bad)
    env.step(np.int64(0))  # a numpy integer is a move


# -- every number a spec can set is bounded: a new key without a bound fails here ------------------------------
def _numbers(tp, meta=()):
    """(type, constraints) of every int or float a field's type holds (in tuples, lists, unions)."""
    import types as pytypes
    import typing

    from pydantic.fields import FieldInfo

    def flat(items):
        out = []
        for m in items:
            out += flat(m.metadata) if isinstance(m, FieldInfo) else [m]
        return out

    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        inner, *more = typing.get_args(tp)
        yield from _numbers(inner, (*meta, *more))
    elif origin in (typing.Union, pytypes.UnionType):
        for arg in typing.get_args(tp):
            yield from _numbers(arg, meta)
    elif origin in (tuple, list):
        for arg in typing.get_args(tp):
            if arg is not Ellipsis:
                yield from _numbers(arg)
    elif tp in (int, float):
        yield tp, flat(meta)


def _models():
    """Every config model a spec reaches: the plants', the methods' (with their sensors,
    workspaces, trajectories), the wear events', the budget and the evaluation."""
    import typing

    from pydantic import BaseModel

    from nrc_cli.methods import METHODS
    from nrc_cli.plants import PLANTS
    from nrc_cli.plants.arms.configs import PerturbConfig
    from nrc_cli.spec import Budget, Evaluate

    seen: dict[type, None] = {}

    def visit(model):
        if model in seen:
            return
        seen[model] = None
        for f in model.model_fields.values():
            stack = [f.annotation]
            while stack:
                tp = stack.pop()
                if isinstance(tp, type) and issubclass(tp, BaseModel):
                    visit(tp)
                stack.extend(typing.get_args(tp))

    for root in (
        *PLANTS,
        *(m.config_model for m in METHODS),
        Budget,
        Evaluate,
        *typing.get_args(typing.get_args(PerturbConfig)[0]),
    ):
        visit(root)
    return list(seen)


def test_every_number_a_spec_can_set_has_a_lower_and_an_upper_bound():
    """(A claim's bounds are not settings: any finite number may be compared with.)"""
    from annotated_types import Ge, Gt, Le, Lt

    missing = []
    models = _models()
    assert len(models) > 40
    for model in models:
        for name, f in model.model_fields.items():
            for tp, meta in _numbers(f.annotation, f.metadata):
                low = any(isinstance(m, (Ge, Gt)) for m in meta)
                high = any(isinstance(m, (Le, Lt)) for m in meta)
                if not (low and high):
                    missing.append(f"{model.__module__}.{model.__name__}.{name} ({tp.__name__})")
    assert not missing, "settings without a bound (give each a ge/gt and a le/lt that say why):\n" + "\n".join(missing)
