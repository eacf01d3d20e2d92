"""nrc compare: two sets of runs side by side, for checking that a change changed nothing."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from nrc_cli.cli import app

from .conftest import ROOT

runner = CliRunner()
NOISY = ROOT / "configs" / "analytic-ik-arm3-noisy-stereo.yaml"
PLANAR = ROOT / "configs" / "analytic-ik-planar.yaml"


def nrc(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_the_same_runs_compare_equal_and_a_changed_metric_fails(tmp_path):
    for side in ("a", "b"):
        assert nrc("run", NOISY, PLANAR, "--out", tmp_path / side, "--jobs", 1).exit_code in (0, 1)
    same = nrc("compare", tmp_path / "a", tmp_path / "b")
    assert same.exit_code == 0 and "equal" in same.stdout and "changed" not in same.stdout
    [folder] = (tmp_path / "b" / "analytic-ik-planar").iterdir()
    metrics = json.loads((folder / "metrics.json").read_text())
    metrics["pos_err_max_mm"] *= 1 + 1e-9
    (folder / "metrics.json").write_text(json.dumps(metrics))
    changed = nrc("compare", tmp_path / "a", tmp_path / "b", "--format", "json")
    assert changed.exit_code == 1
    [row] = [r for r in json.loads(changed.stdout) if r["status"] != "equal"]
    assert row["experiment"] == "analytic-ik-planar" and row["metric"] == "pos_err_max_mm"
    assert abs(row["rel_diff"] - 1e-9) < 1e-12
    assert nrc("compare", tmp_path / "a", tmp_path / "b", "--tolerance", 1e-6).exit_code == 0
    # one run folder against another
    [a_run] = (tmp_path / "a" / "analytic-ik-planar").iterdir()
    assert nrc("compare", a_run, folder).exit_code == 1


def test_a_run_on_one_side_only_is_a_difference(tmp_path):
    assert nrc("run", PLANAR, "--out", tmp_path / "a").exit_code == 0
    assert nrc("run", PLANAR, NOISY, "--out", tmp_path / "b", "--jobs", 1).exit_code in (0, 1)
    r = nrc("compare", tmp_path / "a", tmp_path / "b")
    assert r.exit_code == 1 and "only in B" in r.stdout


def test_compare_refuses_what_is_not_runs_in_one_line(tmp_path):
    (tmp_path / "empty").mkdir()
    for bad in (tmp_path / "empty", tmp_path / "missing"):
        r = nrc("compare", bad, bad)
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_compare_says_which_claims_changed_verdict_and_the_paired_difference(tmp_path):
    """The same seeds measured alike, judged against a threshold that one side's spec moved: the
    claim's verdict changed, and its paired difference over the seeds is exactly zero."""
    for side, le in (("a", 100.0), ("b", 1e-6)):
        spec = tmp_path / f"{side}.yaml"
        spec.write_text(
            "name: noisy\nseeds: 3\nplant: {kind: planar-arm, sensor: {kind: direct, noise_m: 0.001}}\n"
            f"method: {{kind: analytic-ik}}\nevaluate: {{n_targets: 100}}\n"
            f"expect: {{pos_err_mean_mm: {{le: {le}, over: mean}}}}\n"
        )
        nrc("run", spec, "--out", tmp_path / side)
    r = runner.invoke(app, ["compare", str(tmp_path / "a"), str(tmp_path / "b")], env={"COLUMNS": "200"})
    assert r.exit_code == 0, r.stdout  # the metrics are equal
    text = " ".join(r.stdout.split())
    assert "claims: 1 of 1 changed verdict" in text and "holds" in text and "failed" in text
    assert "0 [0, 0] (3 seeds)" in text
    same = nrc("compare", tmp_path / "a", tmp_path / "a")
    assert "1 claim: every verdict the same" in same.stdout


def test_a_claim_on_one_side_only_is_not_a_changed_verdict():
    from nrc_cli.compare import VerdictRow

    only_a = VerdictRow("e", "x <= 1", "holds", None)
    assert not only_a.changed and only_a.one_sided
    moved = VerdictRow("e", "x <= 1", "holds", "failed")
    assert moved.changed and not moved.one_sided
