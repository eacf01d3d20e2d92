"""The command line through typer's CliRunner: output streams, formats, exit codes, run folders."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from nrc_cli.artifacts import read_run
from nrc_cli.cli import app
from nrc_cli.spec import load

from .conftest import ROOT

runner = CliRunner()
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))
SUITE = ROOT / "experiments.yaml"
STEREO = ROOT / "configs" / "analytic-ik-arm3-stereo.yaml"


def nrc(*args: str):
    return runner.invoke(app, [str(a) for a in args])


def test_run_stereo_baseline_table_folder_and_exit_code(tmp_path):
    result = nrc("run", STEREO, "--out", tmp_path)
    assert result.exit_code == 0, result.stderr
    assert "pos_err_max_mm" in result.stdout and "PASS" in result.stdout
    assert "saved" in result.stderr and "saved" not in result.stdout
    [folder] = (tmp_path / "analytic-ik-arm3-stereo").iterdir()
    assert folder.name.endswith("-s1")
    names = {p.name for p in folder.iterdir()}
    assert {
        "spec.yaml",
        "command.txt",
        "versions.json",
        "metrics.json",
        "history.csv",
        "arrays.npz",
        "result.json",
        "timings.json",
        "reach.png",
    } <= names
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["pos_err_max_mm"] < 1e-3
    assert "nrc run" in (folder / "command.txt").read_text()
    back = read_run(folder)
    assert back.metrics == metrics and back.passed and back.run_dir == str(folder)
    assert np.isfinite(back.arrays["reached"]).all()


def test_json_output_shape(tmp_path):
    result = nrc("run", STEREO, "--format", "json", "--no-save")
    assert result.exit_code == 0
    [run] = json.loads(result.stdout)
    assert {"name", "method", "plant", "seed", "metrics", "claims", "run_dir", "wall_s"} <= set(run)
    assert run["run_dir"] is None and run["method"] == "analytic-ik" and run["plant"] == "arm3"
    claim = run["claims"][0]
    assert set(claim) == {
        "metric",
        "op",
        "threshold",
        "estimate",
        "passed",
        "against",
        "status",
        "known",
        "judged",
        "over",
        "seeds",
        "method",
        "confidence",
        "bound",
        "n",
        "unit",
        "needed_n",
        "scale",
        "resolved",
        "why",
    }
    assert claim["status"] == "holds" and claim["known"] is None and claim["judged"] is True


def test_jsonl_and_csv_output():
    jl = nrc("run", STEREO, ROOT / "configs" / "analytic-ik-planar.yaml", "--format", "jsonl", "--no-save")
    lines = jl.stdout.strip().splitlines()
    assert jl.exit_code == 0 and len(lines) == 2 and json.loads(lines[1])["plant"] == "planar-arm"
    c = nrc("run", STEREO, "--format", "csv", "--no-save", "--set", "evaluate.n_targets=10")
    rows = list(csv.DictReader(io.StringIO(c.stdout)))
    assert len(rows) == 1 and float(rows[0]["pos_err_max_mm"]) < 1e-3 and rows[0]["passed"] == "True"


def test_failed_claim_exits_1(tmp_path):
    result = nrc("run", STEREO, "--no-save", "--set", "expect.pos_err_max_mm={lt: 0.0}")
    assert result.exit_code == 1
    assert "FAIL" in result.stdout


def test_same_seed_same_metrics_json(tmp_path):
    for out in ("a", "b"):
        assert (
            nrc("run", ROOT / "configs" / "analytic-ik-arm3-noisy-stereo.yaml", "--out", tmp_path / out).exit_code == 0
        )
    a, b = (next((tmp_path / o).glob("*/*")) / "metrics.json" for o in ("a", "b"))
    assert a.read_bytes() == b.read_bytes()


def test_missing_seed_is_drawn_recorded_and_printed(tmp_path, write):
    path = write("plant: {kind: planar-arm}\nevaluate: {n_targets: 20}\n", name="noseed.yaml")
    result = nrc("run", path, "--out", tmp_path / "runs")
    assert result.exit_code == 0
    assert "no seed given; drew seed" in result.stderr
    [folder] = (tmp_path / "runs" / "noseed").iterdir()
    seed = yaml.safe_load((folder / "spec.yaml").read_text())["seed"]
    assert isinstance(seed, int) and folder.name.endswith(f"-s{seed}")
    [(_, again)] = load(folder / "spec.yaml")  # the resolved spec reruns as it ran
    assert again.seed == seed


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (None, "no such file"),
        ("plant: {kind: arm3\n", "YAML syntax error"),
        ("", "the file is empty"),
        ("plant: {kind: arm3, l22: 1}\n", "unknown key 'l22' (did you mean 'l2'?)"),
        ("plant: {kind: arm4}\n", "unknown kind 'arm4' (did you mean 'arm3'?)"),
        ("plant: {kind: arm3, l3: 0}\n", "plant.l3: must be > 0, got 0"),
        ("plant: {kind: planar-arm, lengths: [1, 1, 1]}\n", "needs closed-form inverse kinematics"),
    ],
)
@pytest.mark.parametrize("command", ["run", "validate"])
def test_bad_input_one_line_exit_2(tmp_path, text, message, command):
    path = tmp_path / "bad.yaml"
    if text is not None:
        path.write_text(text)
    result = nrc(command, path, "--no-save") if command == "run" else nrc(command, path)
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and str(path) in lines[0]
    assert "Traceback" not in result.stderr


def test_bad_set_and_only_are_usage_errors():
    r = nrc("run", STEREO, "--set", "nokey", "--no-save")
    assert r.exit_code == 2 and "expected KEY.PATH=VALUE" in r.stderr
    r = nrc("run", SUITE, "--only", "dls-ik-arm", "--no-save")
    assert r.exit_code == 2 and "did you mean 'dls-ik-arm3'" in r.stderr
    r = nrc("run", STEREO, "--format", "xml")
    assert r.exit_code == 2


def test_only_picks_suite_entries():
    r = nrc("run", SUITE, "--only", "dls-ik-planar3", "--quick", "--no-save", "--format", "json")
    assert r.exit_code == 0, r.stderr
    assert [x["name"] for x in json.loads(r.stdout)] == ["dls-ik-planar3"]


def test_set_with_only_changes_only_the_experiments_named(tmp_path):
    """feedback-error's claims refer to pd-feedback, which has no lr: the --set must reach the
    one and leave the other as written."""
    r = nrc(
        "run", SUITE, "--only", "feedback-error", "--set", "method.lr=0.5", "--quick", "--out", tmp_path, "-f", "json"
    )
    assert r.exit_code == (0 if all(x["passed"] for x in json.loads(r.stdout)) else 1), r.stderr
    spec = {p.parent.parent.name: yaml.safe_load(p.read_text()) for p in tmp_path.glob("*/*/spec.yaml")}
    assert set(spec) == {"feedback-error", "pd-feedback"}
    assert spec["feedback-error"]["method"]["lr"] == 0.5 and "lr" not in spec["pd-feedback"]["method"]


def test_validate_lists_every_suite_entry():
    r = nrc("validate", SUITE, "--format", "json")
    assert r.exit_code == 0, r.stderr
    rows = json.loads(r.stdout)
    assert {row["name"] for row in rows} == {s.name for _, s in load(SUITE)}


def test_list_methods_and_plants_parse():
    methods = json.loads(nrc("list-methods", "--format", "json").stdout)
    by_name = {m["name"]: m for m in methods}
    assert {"analytic-ik", "dls-ik"} <= set(by_name)
    assert all(m["reference"] for m in methods)
    plants = json.loads(nrc("list-plants", "--format", "json").stdout)
    assert {p["name"] for p in plants} >= {"planar-arm", "arm3"}
    table = nrc("list-methods")
    assert table.exit_code == 0 and "eq. 8.2" in table.stdout


def test_schema_is_json_schema_of_the_spec():
    schema = json.loads(nrc("schema").stdout)
    assert schema["title"] == "ExperimentSpec" and "plant" in schema["properties"]
    assert json.loads(nrc("schema", "--suite").stdout)["title"] == "Suite"


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_every_config_validates_and_runs_quick(path: Path):
    r = nrc("run", path, "--quick", "--no-save", "--format", "json")
    runs = json.loads(r.stdout)  # an experiment's run, or a small suite's (a method beside its baselines)
    assert all(run["status"] == "ok" for run in runs), [run["error"] for run in runs]
    held = all(run["passed"] for run in runs)
    assert r.exit_code == (0 if held else 1), r.stderr  # the exit code says whether the claims held


# The quick smoke run of every suite entry is tests/test_api.py's wheel test: it runs the suite
# as a user gets it, bundled in the installed package, outside the repository.


REF_SUITE = """
experiments:
  - name: base
    seed: 1
    plant: {kind: planar-arm}
    evaluate: {n_targets: 50}
  - name: noisy
    seed: 1
    plant: {kind: planar-arm, sensor: {kind: direct, noise_m: 0.001}}
    evaluate: {n_targets: 50}
    expect:
      pos_err_mean_mm: {gt: {of: base, times: 1000}, le: {metric: pos_err_max_mm}}
"""


def test_claims_can_refer_to_other_runs_and_to_own_metrics(write, tmp_path):
    suite = write(REF_SUITE, name="refs.yaml")
    r = nrc("run", suite, "--format", "json", "--out", tmp_path)
    assert r.exit_code == 0, r.stdout + r.stderr
    base, noisy = json.loads(r.stdout)
    le, gt = noisy["claims"]  # in the order lt, le, gt, ge
    assert (
        gt["against"] == "1000 x base.pos_err_mean_mm" and gt["threshold"] == 1000 * base["metrics"]["pos_err_mean_mm"]
    )
    assert le["against"] == "pos_err_max_mm" and le["passed"]
    saved = json.loads((Path(noisy["run_dir"]) / "result.json").read_text())
    assert saved["claims"] == noisy["claims"]  # the saved result was brought up to date


def test_a_suite_shows_the_metrics_asked_for_side_by_side(write):
    r = nrc("run", write(REF_SUITE, name="refs.yaml"), "--no-save", "-m", "pos_err_mean_mm", "-m", "pos_err_max_mm")
    assert r.exit_code == 0, r.stderr
    table = r.stdout[r.stdout.index("metrics") :]
    assert "pos_err_max_mm" in table and "base" in table and "noisy" in table
    one = nrc("run", write(REF_SUITE, name="refs.yaml"), "--only", "base", "--no-save", "-m", "pos_err_max_mm")
    assert one.exit_code == 0 and "pos_err_max_mm" in one.stdout[one.stdout.index("metrics (") :]  # one experiment too
    r = nrc("run", write(REF_SUITE, name="refs.yaml"), "--no-save", "-m", "pos_err_mean")
    assert r.exit_code == 2 and "no experiment here reports it" in r.stderr and "pos_err_mean_mm" in r.stderr


def test_only_brings_in_the_runs_a_claim_refers_to(write):
    r = nrc("run", write(REF_SUITE, name="refs.yaml"), "--only", "noisy", "--no-save", "--format", "json")
    assert r.exit_code == 0 and "also running base" in r.stderr
    assert [x["name"] for x in json.loads(r.stdout)] == ["base", "noisy"]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ("of: base,", "refers to experiment 'bsae', which is not being run (did you mean 'base'?)"),
        ("metric: pos_err_max_mm}", "reports no metric 'pos_err_maxx_mm'"),
    ],
)
def test_bad_references_are_spec_errors(write, change, message):
    text = (
        REF_SUITE.replace("of: base,", "of: bsae,")
        if change.startswith("of")
        else REF_SUITE.replace("metric: pos_err_max_mm}", "metric: pos_err_maxx_mm}")
    )
    r = nrc("validate" if change.startswith("metric") else "run", write(text, name="refs.yaml"))
    assert r.exit_code == 2 and message in r.stderr


@pytest.mark.parametrize(("columns", "widest"), [("72", 72), ("", 160), ("wide", 160)])
def test_tables_off_a_terminal_are_as_wide_as_columns_says(columns, widest):
    r = CliRunner().invoke(app, ["run", str(ROOT / "configs" / "analytic-ik-planar.yaml"), "--no-save"],
                           env={"COLUMNS": columns})  # fmt: skip
    assert r.exit_code == 0
    lines = r.stdout.splitlines()
    assert max(map(len, lines)) <= widest and (widest == 160 or max(map(len, lines)) == widest)


def test_shell_completion_is_on():
    r = CliRunner().invoke(app, ["--show-completion", "bash"])
    assert r.exit_code == 0 and "complete" in r.stdout and "_NRC_COMPLETE" in r.stdout
    assert "--install-completion" in CliRunner().invoke(app, ["--help"]).stdout
