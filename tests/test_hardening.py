"""Hostile input and failing runs: each case of issue 10, as a user would meet it.

Every bad input gets one line per problem and exit 2; a run that cannot go on says why; a
result is never lost or misreported."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from nrc_cli import artifacts, runner
from nrc_cli.cli import app
from nrc_cli.methods.reaching.base import positioning_metrics
from nrc_cli.plants import PlanarArmConfig
from nrc_cli.results import check_claims
from nrc_cli.spec import load, validate_spec

from .conftest import ROOT

cli = CliRunner()
CONFIGS = ROOT / "configs"


def nrc(*args):
    return cli.invoke(app, [str(a) for a in args])


def one_line_exit_2(result, *needles: str) -> str:
    """The result is exit 2 with nothing on stdout and one line on stderr holding every needle."""
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    assert result.stdout == ""
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


# -- 1. hangs: a workspace no sensor sees or no arm reaches; a loop that makes no progress ---------
def test_a_workspace_out_of_view_and_reach_is_a_spec_error():
    r = nrc(
        "run",
        CONFIGS / "ffn-specialised-arm3-stereo.yaml",
        "--quick",
        "--no-save",
        "--set",
        "plant.workspace.lo=[5,5,5]",
        "--set",
        "plant.workspace.hi=[6,6,6]",
    )
    assert r.exit_code == 2 and r.stdout == ""
    assert "within the arm's reach" in r.stderr and "sees none of 512 targets" in r.stderr


def test_a_training_loop_that_never_moves_the_arm_stops_as_stalled(monkeypatch):
    """If the sensor stops seeing every target (the spec was fine), training stops, saying why."""
    from nrc_cli.sensors.camera import StereoPair

    [(_, spec)] = load(CONFIGS / "ffn-specialised-arm3-stereo.yaml")
    monkeypatch.setattr(StereoPair, "locate", lambda self, u: np.full((len(u), 3), np.nan))
    result = runner.run(spec, quick=True)
    assert result.status == "stalled" and "no plant call in 1000 updates" in result.error
    assert result.passed is False


def test_eye_in_hand_out_of_reach_is_a_spec_error():
    r = nrc(
        "run",
        CONFIGS / "eye-in-hand.yaml",
        "--quick",
        "--no-save",
        "--set",
        "plant.workspace={kind: box, lo: [2, 2, 0], hi: [2.1, 2.1, 0.1]}",
    )
    one_line_exit_2(r, "no reach could start")


# -- 2. unbounded reads -------------------------------------------------------------------------------
def test_devices_pipes_and_huge_files_are_refused(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"# " + b"x" * (10 * 2**20 + 10) + b"\n")
    for path, needle in (("/dev/zero", "not a regular file"), (fifo, "not a regular file"), (big, "larger than 10 MB")):
        for command in ("run", "validate"):
            one_line_exit_2(nrc(command, path, *(["--no-save"] if command == "run" else [])), needle)


def test_a_suite_entry_naming_a_device_names_the_suite_and_the_entry(write):
    suite = write("experiments:\n  - config: /dev/zero\n", name="suite.yaml")
    one_line_exit_2(nrc("validate", suite), "suite.yaml: experiments[0]: config: /dev/zero: is not a regular file")


# -- 3./4. specs that validated, then crashed; non-finite numbers -------------------------------------
NON_FINITE = [
    ("analytic-ik-planar", "plant.workspace.hi=[.inf, 1.1]"),
    ("analytic-ik-planar", "plant.workspace.hi=[1e308, 1.1]"),
    ("analytic-ik-planar", "plant.workspace.r=[0.3, 1e9]"),
    ("analytic-ik-planar", "plant.lengths=[.inf, 0.5]"),
    ("analytic-ik-planar", "plant.lower=[.nan, -3]"),
    ("analytic-ik-arm3-noisy-stereo", "plant.sensor.noise_px=.inf"),
    ("analytic-ik-arm3-noisy-stereo", "plant.sensor.left.focal_px=.inf"),
    ("analytic-ik-arm3-noisy-stereo", "plant.sensor.left.position=[.nan, 0, 1]"),
    ("feedback-error", "plant.payload=.inf"),
    ("ffn-specialised-planar", "method.lr=.inf"),
    ("ffn-specialised-planar-wear", "perturb.0.scale=.inf"),
    ("ffn-specialised-planar", "expect.pos_err_mean_mm={le: {metric: pos_err_max_mm, times: .nan}}"),
    ("som-jacobian", "method.gamma=[.nan, 0.1]"),
    ("som-jacobian", "method.shape=[0, 0, 0]"),
    ("som-jacobian", "method.gamma=[0, 0]"),
    ("som-jacobian", "method.gamma=[1, -1]"),
    ("analytic-ik-planar", "seed=true"),
]


@pytest.mark.parametrize(("config", "assignment"), NON_FINITE, ids=[a for _, a in NON_FINITE])
def test_non_finite_and_out_of_range_numbers_are_refused(config, assignment):
    """One line per problem (shape [0, 0, 0] has three), each blamed on the --set."""
    r = nrc("validate", CONFIGS / f"{config}.yaml", "--set", assignment)
    assert r.exit_code == 2 and r.stdout == "" and "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines and all(line.startswith(f"--set {assignment}: ") for line in lines), lines


def test_a_payload_fraction_that_makes_the_payload_negative_is_refused():
    r = nrc(
        "validate", CONFIGS / "feedback-error.yaml", "--set", "perturb=[{kind: payload, at: 1, forearm_fraction: -5}]"
    )
    one_line_exit_2(r, "perturb[0]: forearm_fraction -5 would make the payload negative")


# -- 5. stdout carries data only, whatever a library writes -----------------------------------------
def test_what_a_library_writes_to_stdout_during_a_run_goes_to_stderr():
    """LAPACK's XERBLA writes to file descriptor 1 from C; a run does so here on purpose."""
    script = f"""
import os, sys
from nrc_cli import cli, runner
real = runner.run
def noisy(*a, **k):
    os.write(1, b" ** On entry to DLASCL parameter number 4 had an illegal value\\n")
    print("and from Python")
    return real(*a, **k)
runner.run = noisy
sys.argv = ["nrc", "run", {str(CONFIGS / "analytic-ik-planar.yaml")!r}, "--no-save", "--format", "json"]
cli.main()
"""
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)[0]["name"] == "analytic-ik-planar"
    assert "DLASCL" in p.stderr and "and from Python" in p.stderr


# -- 6. sizes and memory ------------------------------------------------------------------------------
def test_sizes_no_experiment_needs_are_refused():
    one_line_exit_2(
        nrc("validate", CONFIGS / "som-jacobian.yaml", "--set", "budget.trials=1e12"), "must be <= 1000000000"
    )
    one_line_exit_2(nrc("validate", CONFIGS / "ffn-specialised-planar.yaml", "--set", "method.hidden=[100000]"))
    r = nrc("validate", CONFIGS / "som-jacobian.yaml", "--set", "method.shape=[1000, 1000, 1000]")
    assert r.exit_code == 2 and r.stderr.count("must be <= 100, got 1000") == 3


@pytest.mark.parametrize(
    ("config", "assignment", "cause"),
    [
        ("som-jacobian", "evaluate.n_targets=10000000", "evaluate.n_targets = 10,000,000 held-out targets"),
        ("ffn-specialised-planar", "evaluate.n_targets=10000000", "evaluate.n_targets = 10,000,000"),
        ("feedback-error", "budget.trials=1e9", "1,000,000,000 simulated seconds"),
    ],
)
def test_a_run_too_large_for_the_memory_is_refused_with_its_estimate(config, assignment, cause):
    r = nrc("run", CONFIGS / f"{config}.yaml", "--no-save", "--set", assignment, "--max-memory", "8GiB")
    line = one_line_exit_2(r, "this run would need about", cause, "more than the 8.0 GiB of --max-memory")
    assert float(line.split("about ")[1].split(" GiB")[0]) > 8


def test_the_memory_estimate_is_not_below_what_a_run_takes():
    """The estimate is an upper bound of the arrays' peak: compare with tracemalloc's count."""
    import tracemalloc

    [(_, spec)] = load(CONFIGS / "som-jacobian.yaml", ["evaluate.n_targets=20000", "budget.trials=300"])
    spec = runner.resolve(spec)
    tracemalloc.start()
    runner.run(spec)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < runner.memory_needed(spec)[0] - runner.BASE_BYTES


def test_an_empty_budget_runs_with_the_methods_own(tmp_path):
    """budget: {} leaves trials to the method; the memory estimate sees the budget as it will run."""
    r = nrc(
        "run", CONFIGS / "ffn-specialised-planar-wear.yaml", "--quick", "--no-save", "--set", "budget={}", "-f", "json"
    )
    assert r.exit_code in (0, 1) and json.loads(r.stdout)[0]["metrics"]["plant_calls"] > 0


def test_a_long_run_off_a_terminal_still_says_how_far_it_is(monkeypatch):
    """No progress bar when stderr is not a terminal, but a line every HEARTBEAT_S seconds."""
    from nrc_cli import engines

    monkeypatch.setattr(engines, "HEARTBEAT_S", 0.1)  # a line a tenth of a second
    r = nrc("run", CONFIGS / "ffn-specialised-planar.yaml", "--quick", "--no-save")
    assert "ffn-specialised-planar: " in r.stderr and "of 4,000 plant calls" in r.stderr


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_runs_in_pool_workers_beat_from_the_parent_off_a_terminal(monkeypatch, tmp_path, command):
    """A suite or a sweep on a process pool says, at least every HEARTBEAT_S, how many runs have
    finished and which are under way (engines.run_all, in the parent: a worker's stderr is not
    the user's)."""
    from nrc_cli import engines

    monkeypatch.setattr(engines, "HEARTBEAT_S", 0.05)
    args = ["--jobs", "2", "--quick"] + (["--no-save"] if command == "run" else ["--out", tmp_path / "sw"])
    grid = ["--grid", "budget.trials=2000,3000"] if command == "sweep" else []
    seeds = ["--set", "seeds=2"] if command == "run" else []
    r = nrc(command, CONFIGS / "ffn-specialised-planar.yaml", *grid, *args, *seeds)
    assert r.exit_code in (0, 1), r.stderr
    assert "runs finished after" in r.stderr and "under way: ffn-specialised-planar" in r.stderr


def test_wear_is_met_on_the_plants_clock_even_by_a_method_that_never_looks(monkeypatch):
    """The plant owns the clock of its wear: a learning method that never asks whether wear is
    due still meets it while it learns, at the plant call its ``at`` names."""
    from nrc_cli.methods import METHODS
    from nrc_cli.plants.arms.workcell import Workcell
    from nrc_cli.seeding import streams

    [(_, spec)] = load(CONFIGS / "ffn-specialised-planar-wear.yaml")
    spec = runner.resolve(
        spec.model_copy(update={"perturb": [spec.perturb[0].model_copy(update={"at": 1000})]}), quick=True
    )
    monkeypatch.setattr(Workcell, "due", lambda self: False)  # a method that never looks
    cell = spec.plant.build(spec.perturb)
    method = METHODS.get(spec.method.kind)(spec.method).fit(cell, streams(spec.seed).train, spec.budget.trials)
    [(clock, event)] = cell.happened
    assert clock == 1000 and event.kind == "link-length" and cell.moves > 1000
    assert len(method.events_) == 1  # and it saw the change on its learning curve


def test_wear_after_learning_has_ended_is_a_warning():
    [(_, spec)] = load(CONFIGS / "ffn-specialised-planar-wear.yaml")
    spec = spec.model_copy(update={"budget": spec.budget.model_copy(update={"trials": 2000})})
    [warning] = runner.run(spec).warnings  # at 150,000 plant calls: long after 2,000
    assert "at 150,000 plant calls came after ffn-specialised had stopped learning (at 2,000 plant calls)" in warning
    assert not runner.run(spec, quick=True).warnings  # --quick's smaller budgets: expected, not said


# -- 7. an interrupted suite: a claim on a run not finished is pending --------------------------------
REF_SUITE = """
experiments:
  - name: first
    seed: 1
    plant: {kind: planar-arm}
    evaluate: {n_targets: 50}
    expect:
      pos_err_mean_mm: {le: {of: second, times: 10}}
  - name: second
    seed: 1
    plant: {kind: planar-arm}
    evaluate: {n_targets: 50}
"""


def test_a_claim_on_a_run_not_yet_finished_is_pending_in_every_file_written(write, tmp_path):
    [(_, first), _] = load(write(REF_SUITE, name="s.yaml"))
    result = runner.run(first)
    [claim] = result.claims
    assert claim.pending and result.passed is None  # neither held nor failed
    folder = artifacts.write_run(result, tmp_path, "nrc run s.yaml")  # Ctrl-C would come here
    saved = json.loads((folder / "result.json").read_text())
    assert saved["passed"] is None and saved["claims"][0]["passed"] is None
    assert artifacts.read_run(folder).claims[0].pending
    assert check_claims(first, result.metrics, {"second": result.metrics})[0].passed is True


# -- 8. the output folder -----------------------------------------------------------------------------
def test_an_unwritable_out_is_refused_before_any_work(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    one_line_exit_2(nrc("run", CONFIGS / "analytic-ik-planar.yaml", "--out", blocker / "runs"), "--out", "cannot write")
    one_line_exit_2(nrc("run", CONFIGS / "analytic-ik-planar.yaml", "--out", ""), "--out: give a folder")


def test_a_save_that_fails_later_keeps_the_results_and_the_other_runs(tmp_path, monkeypatch):
    real = artifacts.write_run

    def full_disk_once(result, out, command, **kw):
        if result.spec.name == "analytic-ik-planar":
            raise OSError(28, "No space left on device")
        return real(result, out, command, **kw)

    monkeypatch.setattr(artifacts, "write_run", full_disk_once)
    r = nrc(
        "run", CONFIGS / "analytic-ik-planar.yaml", CONFIGS / "dls-ik-planar3.yaml", "--out", tmp_path, "-f", "json"
    )
    assert r.exit_code == 2
    assert [x["name"] for x in json.loads(r.stdout)] == ["analytic-ik-planar", "dls-ik-planar3"]
    assert "could not save the run folder: No space left on device" in r.stderr
    assert (tmp_path / "dls-ik-planar3").is_dir() and not (tmp_path / "analytic-ik-planar").exists()


# -- 9. a closed pipe, a full disk ----------------------------------------------------------------------
NRC = [sys.executable, "-c", "from nrc_cli.cli import main; main()"]


def test_a_closed_pipe_ends_quietly_with_the_sigpipe_status():
    p = subprocess.Popen(
        [*NRC, "run", str(CONFIGS / "analytic-ik-planar.yaml"), "--no-save"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    p.stdout.close()  # the reader has gone before nrc writes its table
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 141, err
    assert "Traceback" not in err and "Broken pipe" not in err


def test_a_full_disk_on_stdout_is_one_line():
    with open("/dev/full", "w") as full:
        p = subprocess.run(
            [*NRC, "run", str(CONFIGS / "analytic-ik-planar.yaml"), "--no-save"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == ["error: cannot write the results to stdout: No space left on device"]


# -- 10. reading a run folder back --------------------------------------------------------------------
def _corruptions():
    def put(name, content):
        return lambda f: (f / name).write_bytes(content)

    def json_edit(name, change):
        def apply(f):
            data = json.loads((f / name).read_text())
            change(data)
            (f / name).write_text(json.dumps(data))

        return apply

    cases = {}
    for name in ("result.json", "spec.yaml", "versions.json", "history.csv"):
        cases[f"{name}-missing"] = (name, lambda f, n=name: (f / n).unlink())
        cases[f"{name}-a-folder"] = (name, lambda f, n=name: ((f / n).unlink(), (f / n).mkdir()))
        cases[f"{name}-not-utf8"] = (name, put(name, b"\xff\xfe\x00bad"))
    for name in ("result.json", "versions.json"):
        cases[f"{name}-empty"] = (name, put(name, b""))
        cases[f"{name}-truncated"] = (name, put(name, b'{"metrics": {"a": 1'))
        cases[f"{name}-a-list"] = (name, put(name, b"[1, 2]"))
    cases["spec.yaml-bad-yaml"] = ("spec.yaml", put("spec.yaml", b"plant: {kind: arm3\n"))
    cases["spec.yaml-a-list"] = ("spec.yaml", put("spec.yaml", b"- 1\n"))
    cases["spec.yaml-invalid"] = ("spec.yaml", put("spec.yaml", b"plant: {kind: arm4}\n"))
    cases["spec.yaml-empty"] = ("spec.yaml", put("spec.yaml", b""))
    cases["metric-a-string"] = ("result.json", json_edit("result.json", lambda d: d["metrics"].update(a="1.0")))
    cases["metric-a-bool"] = ("result.json", json_edit("result.json", lambda d: d["metrics"].update(a=True)))
    cases["metrics-a-list"] = ("result.json", json_edit("result.json", lambda d: d.update(metrics=[1])))
    cases["no-status"] = ("result.json", json_edit("result.json", lambda d: d.pop("status")))
    cases["no-wall"] = ("result.json", json_edit("result.json", lambda d: d.update(wall_s="fast")))
    cases["claims-not-claims"] = ("result.json", json_edit("result.json", lambda d: d.update(claims=[{"x": 1}])))
    cases["claims-not-a-list"] = ("result.json", json_edit("result.json", lambda d: d.update(claims={"x": 1})))
    cases["timings-a-list"] = ("result.json", json_edit("result.json", lambda d: d.update(timings=[1])))
    cases["history-ragged"] = ("history.csv", put("history.csv", b"a,b\n1,2\n3\n"))
    cases["history-text"] = ("history.csv", put("history.csv", b"a,b\n1,two\n"))
    cases["arrays-garbage"] = ("arrays.npz", put("arrays.npz", b"not a zip"))
    cases["arrays-truncated"] = (
        "arrays.npz",
        lambda f: (f / "arrays.npz").write_bytes((f / "arrays.npz").read_bytes()[:100]),
    )
    cases["arrays-one-npy"] = ("arrays.npz", lambda f: np.save(open(f / "arrays.npz", "wb"), np.zeros(3)))
    cases["arrays-pickled"] = (
        "arrays.npz",
        lambda f: np.savez(f / "arrays.npz", x=np.array([{"a": 1}], dtype=object)),
    )
    return cases


CORRUPTIONS = _corruptions()


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    spec = validate_spec(
        {"name": "t", "seed": 2, "plant": {"kind": "planar-arm"}, "evaluate": {"n_targets": 20}}, "<t>"
    )
    return artifacts.write_run(runner.run(spec), tmp_path_factory.mktemp("runs"), "nrc run t", figures=False)


@pytest.mark.parametrize("case", list(CORRUPTIONS), ids=list(CORRUPTIONS))
def test_a_corrupted_run_folder_raises_one_error_naming_the_file(good_run, tmp_path, case):
    import shutil

    from nrc_cli.errors import RunFolderError

    folder = tmp_path / "run"
    shutil.copytree(good_run, folder)
    name, corrupt = CORRUPTIONS[case]
    corrupt(folder)
    with pytest.raises(RunFolderError) as info:
        artifacts.read_run(folder)
    assert str(info.value).startswith(f"{folder / name}: ")


def test_at_least_28_corruptions_are_tried():
    assert len(CORRUPTIONS) >= 28


# -- 11. learners that collapse or saturate say so ----------------------------------------------------
INNER = {"kind": "planar-arm", "lengths": [0.6, 0.4], "workspace": {"kind": "ring", "r": [0.1, 0.9]}}


def _ffn(method: dict, trials: int, plant: dict | None = None):
    spec = validate_spec(
        {
            "name": "t",
            "seed": 1,
            "plant": plant or INNER,
            "method": {"kind": "ffn-specialised", "hidden": [32, 32], **method},
            "budget": {"trials": trials},
            "evaluate": {"n_targets": 1000},
        },
        "<t>",
    )
    return runner.run(spec)


def test_the_damped_inverse_copes_with_targets_inside_the_inner_radius():
    """Some training targets lie inside the arm's inner radius (0.2 m): the book's transpose copes,
    and so does the damped inverse with its corrections clipped (unclipped, at 100,000 calls it
    collapsed to the corner of the joint box, 748 mm off, and said ok; it is already the worst
    of the three at this budget)."""
    book = _ffn({"through": "transpose"}, 30_000)
    damped = _ffn({"through": "damped-inverse"}, 30_000)
    unclipped = _ffn({"through": "damped-inverse", "max_step": 1e6}, 30_000)
    assert book.status == damped.status == "ok"
    err = {k: r.metrics["pos_err_mean_mm"] for k, r in (("book", book), ("damped", damped), ("unclipped", unclipped))}
    assert err["damped"] < err["book"] < err["unclipped"], err  # 32, 40 and 51 mm at this small budget
    assert damped.metrics["unreachable_targets"] > 0 and damped.metrics["unreachable_floor_mm"] > 0


def test_a_saturating_rate_is_reported_as_collapsed_and_a_lattice_blowing_up_as_diverged():
    r = nrc(
        "run", CONFIGS / "ffn-specialised-planar.yaml", "--quick", "--no-save", "--set", "method.lr=1e6", "-f", "json"
    )
    [run] = json.loads(r.stdout)
    assert r.exit_code == 1 and run["status"] == "collapsed" and run["metrics"]["saturated_fraction"] > 0.9
    r = nrc(
        "run",
        CONFIGS / "som-jacobian.yaml",
        "--quick",
        "--no-save",
        "--set",
        "method.gamma_out=[1e6,1e6]",
        "-f",
        "json",
    )
    [run] = json.loads(r.stdout)
    assert r.exit_code == 1 and run["status"] == "diverged" and "lower method.gamma_out" in run["error"]


# -- 12. positioning over the reachable targets --------------------------------------------------------
def test_positioning_errors_are_over_reachable_targets_with_the_rest_apart():
    cell = PlanarArmConfig(kind="planar-arm").build()  # 2 x 0.5 m: reach 1 m
    targets = np.array([[0.5, 0.0], [0.0, 0.6], [1.5, 0.0]])  # the last 0.5 m out of reach
    reached = targets + np.array([[0.001, 0.0], [0.0, 0.003], [-0.7, 0.0]])  # 1, 3 and 700 mm off
    m = positioning_metrics(cell, targets, reached, tolerance_mm=1.5)
    assert m["pos_err_mean_mm"] == pytest.approx(2.0) and m["pos_err_max_mm"] == pytest.approx(3.0)
    assert m["unreachable_targets"] == 1 and m["unreachable_err_mean_mm"] == pytest.approx(700.0)
    assert m["unreachable_floor_mm"] == pytest.approx(500.0, abs=1.0) and m["success_rate"] == 0.5


# -- 13. the seed draws the test moves --------------------------------------------------------------
def test_the_seed_draws_the_point_to_point_test_moves_unless_the_spec_fixes_them():
    def moves_share(*sets):
        r = nrc("run", CONFIGS / "pd-feedback.yaml", "--quick", "--no-save", "-f", "json", *sets)
        return json.loads(r.stdout)[0]["metrics"]["moves_rms_err_j1_mrad"]

    assert moves_share("--seed", "1") != moves_share("--seed", "2")
    fixed = ("--set", "method.moves={kind: moves, seed: 5}")
    assert moves_share("--seed", "1", *fixed) == moves_share("--seed", "2", *fixed)
    methods = json.loads(nrc("list-methods", "-f", "json").stdout)
    assert all(m["seed_draws"] for m in methods)


# -- 14. messages ---------------------------------------------------------------------------------------
def test_problems_are_blamed_where_they_were_made(write, tmp_path, monkeypatch):
    write("plant: {kind: planar-arm}\nmethod: {kind: dls-ik}\n", name="configs/ok.yaml")
    suite = write(
        "experiments:\n  - config: configs/nothere.yaml\n  - config: configs/ok.yaml\n    set: {method.tol_mm: -1}\n",
        name="suite.yaml",
    )
    lines = nrc("validate", suite).stderr.strip().splitlines()
    assert lines[0].endswith(
        "suite.yaml: experiments[0]: config: " + str(tmp_path / "configs/nothere.yaml") + ": no such file"
    )
    assert "suite.yaml: experiments[1].set: method.tol_mm: must be > 0, got -1 (" in lines[1]
    big = str(2**64)
    one_line_exit_2(nrc("validate", CONFIGS / "dls-ik-arm3.yaml", "--seed", big), f"--seed {big}: seed: must be <")
    r = nrc("validate", CONFIGS / "dls-ik-arm3.yaml", "--set", "evaluate.n_targets=1e8")
    one_line_exit_2(r, "evaluate.n_targets: must be <= 10000000")  # a number, not "unable to parse"
    [(_, spec)] = load(write("plant: {kind: planar-arm}\n", name="my spec.yaml"))
    assert spec.name == "my-spec"


# -- 15. validate's flags, eye-in-hand's arrays, what a killed run left -----------------------------------
def test_validate_takes_seed_and_only():
    r = nrc("validate", ROOT / "experiments.yaml", "--only", "dls-ik-arm3", "--seed", "4", "-f", "json")
    assert r.exit_code == 0 and [row["name"] for row in json.loads(r.stdout)] == ["dls-ik-arm3"]


def test_eye_in_hand_saves_its_reaches_and_a_run_without_arrays_writes_no_file(tmp_path):
    assert nrc("run", CONFIGS / "eye-in-hand.yaml", "--quick", "--out", tmp_path).exit_code in (0, 1)
    [folder] = (tmp_path / "eye-in-hand").iterdir()
    arrays = artifacts.read_run(folder).arrays
    assert arrays["objects"].shape == arrays["final_postures"].shape == (8, 3)
    assert nrc("run", CONFIGS / "pd-feedback.yaml", "--quick", "--out", tmp_path).exit_code in (0, 1)
    [folder] = (tmp_path / "pd-feedback").iterdir()
    assert not (folder / "arrays.npz").exists() and artifacts.read_run(folder).arrays == {}


def test_temporary_folders_a_killed_run_left_are_removed_after_a_day(tmp_path):
    old, new = tmp_path / "analytic-ik-planar" / ".tmp-old", tmp_path / "analytic-ik-planar" / ".tmp-new"
    for folder in (old, new):
        folder.mkdir(parents=True)
    day_ago = time.time() - 2 * 86400
    os.utime(old, (day_ago, day_ago))
    r = nrc("run", CONFIGS / "analytic-ik-planar.yaml", "--out", tmp_path)
    assert r.exit_code == 0 and f"removed {old}" in r.stderr
    assert not old.exists() and new.exists()  # a run under way elsewhere is left alone


# -- the run-level fuzz: mutated specs through `nrc run --quick` ----------------------------------------
#: the experiment files (not the small suites: a method beside its baselines)
FUZZ_CONFIGS = sorted(p for p in CONFIGS.glob("*.yaml") if "experiments" not in yaml.safe_load(p.read_text()))
HOSTILE = [
    None,
    True,
    -1,
    0,
    1,
    0.5,
    1e308,
    -1e308,
    2**70,
    float("nan"),
    float("inf"),
    "",
    "x",
    [],
    [0, 0, 0],
    [1e9, -1e9],
    {},
    {"kind": "nope"},
    10_000_000,
]


def _paths(node, prefix=()):
    """Every dotted key of a resolved spec, leaves and inner nodes."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield (*prefix, str(k))
            yield from _paths(v, (*prefix, str(k)))
    elif isinstance(node, list):
        for i, v in enumerate(node[:3]):
            yield (*prefix, str(i))
            yield from _paths(v, (*prefix, str(i)))


def _fuzz_case(draw_config: int, draw_path: int, draw_value: int) -> tuple[Path, str]:
    path = FUZZ_CONFIGS[draw_config % len(FUZZ_CONFIGS)]
    [(_, spec)] = load(path)
    resolved = yaml.safe_load(artifacts.spec_yaml(runner.resolve(spec, quick=True)))
    keys = [k for k in _paths(resolved) if k[0] not in ("name", "description")]
    key = ".".join(keys[draw_path % len(keys)])
    value = HOSTILE[draw_value % len(HOSTILE)]
    if isinstance(value, float) and not np.isfinite(value):
        text = {True: ".nan"}.get(bool(np.isnan(value)), ".inf" if value > 0 else "-.inf")
    else:
        text = json.dumps(value)
    return path, f"{key}={text}"


def test_mutated_specs_run_quick_without_crash_or_hang():
    """Hypothesis picks a config, a key of its resolved spec and a hostile value; `nrc run
    --quick` must exit 0, 1 or 2, never with an internal error or a traceback, and never take
    more than a minute (60 examples: about half a minute)."""
    import signal

    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    def alarm(signum, frame):
        raise TimeoutError("a mutated spec ran for more than 60 s")

    @settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
    @given(st.integers(0, 10**6), st.integers(0, 10**6), st.integers(0, 10**6))
    def check(a, b, c):
        path, assignment = _fuzz_case(a, b, c)
        old = signal.signal(signal.SIGALRM, alarm)
        signal.alarm(60)
        try:
            r = nrc("run", path, "--quick", "--no-save", "--set", assignment, "--max-memory", "4GiB", "-f", "json")
        finally:
            signal.alarm(0)
            signal.signal(signal.SIGALRM, old)
        assert r.exit_code in (0, 1, 2), (assignment, r.exit_code, r.stderr, r.exception)
        assert "internal error" not in r.stderr and "Traceback" not in r.stderr, (path.name, assignment, r.stderr)
        if r.exit_code == 2:
            assert r.stdout == "" and r.stderr.strip(), (path.name, assignment)
        else:
            assert json.loads(r.stdout)[0]["status"] in ("ok", "diverged", "collapsed", "stalled")

    check()
