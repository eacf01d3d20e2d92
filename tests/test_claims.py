"""Claims the suite judges honestly: known deviations, claims that now hold, smoke runs that
show claims without judging them."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from nrc_cli.artifacts import read_run
from nrc_cli.cli import app

runner = CliRunner()

# The analytic controller on the planar arm is exact: its error is ~1e-13 mm.
SPEC = """
name: exact
seed: 1
plant: {kind: planar-arm}
method: {kind: analytic-ik}
evaluate: {n_targets: 100}
expect:
  pos_err_max_mm: %s
"""
KNOWN = "the closed form is exact, so a bound below zero cannot hold; this marks it as documented"


def nrc(*args):
    return runner.invoke(app, [str(a) for a in args])


def claims(result) -> list[dict]:
    return [c for r in json.loads(result.stdout) for c in r["claims"]]


def test_a_known_deviation_is_checked_and_shown_but_does_not_fail_the_exit_code(write, tmp_path):
    spec = write(SPEC % f"{{lt: -1.0, known: {KNOWN!r}}}")
    r = nrc("run", spec, "--out", tmp_path, "--format", "json")
    assert r.exit_code == 0, r.stderr
    [c] = claims(r)
    assert c["status"] == "known" and c["passed"] is False and c["known"] == KNOWN and c["estimate"] < 1e-9
    [folder] = (tmp_path / "exact").iterdir()
    assert read_run(folder).claims[0].status == "known"  # and so it is saved
    table = nrc("run", spec, "--no-save")
    assert table.exit_code == 0 and "known" in table.stdout


def test_a_known_claim_that_now_holds_says_so_and_fails_under_strict(write):
    spec = write(SPEC % f"{{lt: 1.0, known: {KNOWN!r}}}")
    r = nrc("run", spec, "--no-save", "--format", "json")
    assert r.exit_code == 0 and claims(r)[0]["status"] == "now holds"
    strict = nrc("run", spec, "--no-save", "--strict")
    assert strict.exit_code == 1
    assert "marked known but now holds" in strict.stderr and "remove the mark" in strict.stderr


def test_an_unmarked_failing_claim_still_fails(write):
    r = nrc("run", write(SPEC % "{lt: -1.0}"), "--no-save", "--format", "json")
    assert r.exit_code == 1 and claims(r)[0]["status"] == "failed"


def test_known_needs_its_sentence(write):
    for bad in ("''", "yes", "'too short'"):
        r = nrc("validate", write(SPEC % f"{{lt: 1.0, known: {bad}}}"))
        assert r.exit_code == 2, (bad, r.stdout)
        assert len(r.stderr.strip().splitlines()) == 1 and "known" in r.stderr


def test_quick_shows_claims_without_judging_them(write):
    spec = write(SPEC % "{lt: -1.0}")  # would fail if judged
    r = nrc("run", spec, "--no-save", "--quick", "--format", "json")
    assert r.exit_code == 0, r.stderr
    [run] = json.loads(r.stdout)
    assert run["quick"] is True and run["passed"] is True
    assert run["claims"][0]["status"] == "not judged" and run["claims"][0]["estimate"] < 1e-9
    assert "not judged" in nrc("run", spec, "--no-save", "--quick").stdout


def test_quick_still_fails_a_run_that_diverges_unexpectedly(write):
    spec = write(
        """
name: wild
seed: 1
plant: {kind: arm3-dynamics}
method: {kind: feedback-error, lr: 60.0}
budget: {trials: 20}
"""
    )
    r = nrc("run", spec, "--no-save", "--quick", "--format", "json")
    assert r.exit_code == 1 and json.loads(r.stdout)[0]["status"] == "diverged"
    expected = write(spec.read_text() + "expect_status: diverged\n", "expected.yaml")
    assert nrc("run", expected, "--no-save", "--quick").exit_code == 0


def test_a_suite_prints_one_line_per_claim_and_verbose_adds_the_metric_tables(write):
    suite = write(
        """
experiments:
  - {name: a, seed: 1, plant: {kind: planar-arm}, method: {kind: analytic-ik}, evaluate: {n_targets: 50},
     expect: {pos_err_max_mm: {lt: 0.001}, success_rate: {ge: 1.0}}}
  - {name: b, seed: 1, plant: {kind: planar-arm}, method: {kind: analytic-ik}, evaluate: {n_targets: 50}}
""",
        "suite.yaml",
    )
    r = nrc("run", suite, "--no-save")
    assert r.exit_code == 0, r.stderr
    assert "claims" in r.stdout and "pos_err_max_mm < 0.001" in r.stdout and "success_rate >= 1" in r.stdout
    assert "pos_err_mean_mm" not in r.stdout  # the metric tables are for --verbose
    verbose = nrc("run", suite, "--no-save", "--verbose")
    assert "pos_err_mean_mm" in verbose.stdout and "summary" in verbose.stdout
