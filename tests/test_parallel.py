"""A suite on a pool of processes gives what it gives one run after the other."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from nrc_cli.cli import app

from .conftest import ROOT

runner = CliRunner()
SUITE = """
experiments:
  - config: {root}/configs/ffn-specialised-planar.yaml
    set: {{budget.trials: 3000}}
  - config: {root}/configs/analytic-ik-arm3-noisy-stereo.yaml
  - config: {root}/configs/eye-in-hand.yaml
    set: {{budget.trials: 12}}
  - config: {root}/configs/som-jacobian.yaml
    set: {{budget.trials: 400, expect: {{}}}}
  - config: {root}/configs/feedback-error.yaml
    set: {{budget.trials: 6, method.window_s: 3, method.test_s: 3, expect: {{}}}}
"""


def nrc(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_jobs_2_prints_in_the_suites_order_and_writes_the_same_metrics_as_jobs_1(write, tmp_path):
    suite = write(SUITE.format(root=ROOT), "suite.yaml")
    outs = {}
    for jobs in (1, 2):
        r = nrc("run", suite, "--jobs", jobs, "--out", tmp_path / f"j{jobs}", "--format", "json")
        assert r.exit_code in (0, 1), r.stderr
        outs[jobs] = json.loads(r.stdout)
        if jobs == 2:
            assert r.stderr.count("finished in") == 5  # one line per finished run
    names = [run["name"] for run in outs[1]]
    assert names == [run["name"] for run in outs[2]] and len(names) == 5
    for a, b in zip(outs[1], outs[2], strict=True):
        assert a["metrics"] == b["metrics"] and a["claims"] == b["claims"] and a["status"] == b["status"]
    for name in names:
        [one], [two] = ((tmp_path / f"j{j}" / name).iterdir() for j in (1, 2))
        assert (one / "metrics.json").read_bytes() == (two / "metrics.json").read_bytes()


def test_resume_runs_only_what_the_output_lacks(write, tmp_path):
    suite = write(SUITE.format(root=ROOT), "suite.yaml")
    out = tmp_path / "out"
    first = nrc("run", suite, "--out", out, "--format", "json")
    before = {r["name"]: r["metrics"] for r in json.loads(first.stdout)}
    import shutil

    shutil.rmtree(out / "eye-in-hand")  # as if the suite had been killed before this one finished
    again = nrc("run", suite, "--resume", out, "--format", "json")
    assert again.exit_code == first.exit_code, again.stderr
    assert "4 of 5 runs already finished there" in again.stderr
    assert again.stderr.count("saved") == 1 and "eye-in-hand: saved" in again.stderr
    assert {r["name"]: r["metrics"] for r in json.loads(again.stdout)} == before
    assert len(list((out / "ffn-specialised-planar").iterdir())) == 1  # nothing finished was run again
    # a changed spec is not the same run: it runs again
    changed = nrc(
        "run", suite, "--resume", out, "--set", "evaluate.n_targets=300", "--only", "analytic-ik-arm3-noisy-stereo"
    )
    assert "0 of 1 runs already finished" in changed.stderr


def test_resume_refuses_a_folder_that_is_not_a_suite_output(write, tmp_path):
    suite = write(SUITE.format(root=ROOT), "suite.yaml")
    for bad in (tmp_path / "missing", tmp_path):
        r = nrc("run", suite, "--resume", bad)
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
