"""Experiments over several seeds: the runs, the statistics their claims are about, the pairing
of two multi-seed experiments by seed."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from nrc_cli.cli import app
from nrc_cli.confidence import judge

runner = CliRunner()

NOISY = """
  - name: {name}
    {seeds}
    plant: {{kind: planar-arm, sensor: {{kind: direct, noise_m: 0.001}}}}
    method: {{kind: analytic-ik}}
    evaluate: {{n_targets: 200}}
    expect: {expect}
"""


def suite(write, *entries: dict) -> str:
    text = "experiments:" + "".join(NOISY.format(**e) for e in entries)
    return write(text, "suite.yaml")


def nrc(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_a_multi_seed_experiment_runs_each_seed_and_judges_its_claims_over_them(write, tmp_path):
    path = suite(
        write,
        {
            "name": "m",
            "seeds": "seeds: 4",
            "expect": "{pos_err_mean_mm: {le: 5.0, over: median}, success_rate: {ge: 0.0, over: all}}",
        },
    )
    r = nrc("run", path, "--out", tmp_path, "--format", "json")
    assert r.exit_code == 0, r.stderr
    [exp] = json.loads(r.stdout)
    assert exp["seeds"] == [1, 2, 3, 4] and len(exp["per_seed"]) == 4
    values = [s["metrics"]["pos_err_mean_mm"] for s in exp["per_seed"]]
    assert len(set(values)) == 4  # the seed draws the noise and the targets
    agg = exp["aggregate"]["pos_err_mean_mm"]
    assert np.isclose(agg["median"], np.median(values)) and np.isclose(agg["std"], np.std(values))
    median, every = exp["claims"]
    assert median["over"] == "median" and median["seeds"] == 4 and np.isclose(median["estimate"], np.median(values))
    assert every["over"] == "all" and every["estimate"] == min(s["metrics"]["success_rate"] for s in exp["per_seed"])
    # each seed's run folder, under one experiment folder
    assert sorted(p.name.rsplit("-s", 1)[1] for p in (tmp_path / "m").iterdir()) == ["1", "2", "3", "4"]
    table = nrc("run", path, "--no-save", "--verbose")
    assert "mean ± std" in table.stdout and "[min, max]" in table.stdout and "median of 4 seeds" in table.stdout


def test_a_claim_against_another_multi_seed_experiment_pairs_the_runs_by_seed(write):
    path = suite(
        write,
        {"name": "a", "seeds": "seeds: [3, 4, 5]", "expect": "{}"},
        {"name": "b", "seeds": "seeds: [3, 4, 5]", "expect": "{pos_err_mean_mm: {le: {of: a}, over: all}}"},
        {"name": "c", "seeds": "seed: 4", "expect": "{pos_err_mean_mm: {le: {of: a}}}"},
    )
    r = nrc("run", path, "--no-save", "--format", "json")
    a, b, c = json.loads(r.stdout)
    assert r.exit_code == 0, r.stderr
    # the same specs and seeds: every seed equals its pair, so "b <= a on every seed" holds exactly
    assert b["claims"][0]["passed"] and b["claims"][0]["estimate"] == b["claims"][0]["threshold"]
    # a single-seed experiment is compared with the other's run of its own seed
    assert c["claims"][0]["threshold"] == a["per_seed"][1]["metrics"]["pos_err_mean_mm"]


def test_the_statistics_over_seeds():
    m, b = np.array([1.0, 2.0, 6.0]), np.array([1.5, 1.5, 1.5])
    assert judge("x_mm", "le", "median", m, b, paired=False)[:3] == (2.0, 1.5, False)
    assert judge("x_mm", "le", "min", m, b, paired=False)[:3] == (1.0, 1.5, True)
    assert judge("x_mm", "le", "all", m, b, paired=False)[:3] == (6.0, 1.5, False)  # the worst seed
    assert judge("x_mm", "ge", "all", m, b, paired=False)[:3] == (1.0, 1.5, False)
    # paired: the statistic of the per-seed margins, shown against the bound that makes it one test
    measured, bound, held, _ = judge("x_mm", "le", "median", np.array([1.0, 2.0, 6.0]), np.array([2.0, 1.0, 7.0]), True)
    assert measured == 2.0 and held and np.isclose(measured - bound, np.median([-1.0, 1.0, -1.0]))


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"name": "m", "seeds": "seeds: 3", "expect": "{pos_err_mean_mm: {le: 5.0, over: medain}}"}, "over"),
        ({"name": "m", "seeds": "seeds: 0", "expect": "{}"}, "seeds"),
        ({"name": "m", "seeds": "seeds: [1, 1]", "expect": "{}"}, "each seed once"),
        ({"name": "m", "seeds": "{seed: 9, seeds: [1, 2]}", "expect": "{}"}, "not among seeds"),
    ],
)
def test_bad_seeds_and_statistics_are_one_line_each(write, entry, message):
    if entry["seeds"].startswith("{"):
        entry = entry | {"seeds": "seed: 9\n    seeds: [1, 2]"}
    r = nrc("validate", suite(write, entry))
    assert r.exit_code == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_unpaired_seeds_are_refused(write):
    path = suite(
        write,
        {"name": "a", "seeds": "seeds: [3, 4, 5]", "expect": "{}"},
        {"name": "b", "seeds": "seeds: 3", "expect": "{pos_err_mean_mm: {le: {of: a}, over: all}}"},
        {"name": "c", "seeds": "seed: 9", "expect": "{pos_err_mean_mm: {le: {of: a}}}"},
    )
    r = nrc("validate", path)
    assert r.exit_code == 2
    assert "give both the same seeds" in r.stderr and "give this experiment one of them" in r.stderr


def test_a_method_whose_results_do_not_depend_on_the_seed_is_refused_several_seeds(write):
    spec = write(
        """
name: pd
seeds: 3
plant: {kind: arm3-dynamics}
method: {kind: pd-feedback, moves: {kind: moves, seed: 4}}
"""
    )
    r = nrc("validate", spec)
    assert r.exit_code == 2 and "do not depend on the seed" in r.stderr
    assert nrc("validate", write(spec.read_text().replace(", seed: 4", ""), "drawn.yaml")).exit_code == 0


def test_a_claim_whose_estimate_holds_but_not_its_bound_is_unresolved_and_fails_only_strict(write):
    first = suite(write, {"name": "m", "seeds": "seeds: 3", "expect": "{pos_err_mean_mm: {le: 100.0, over: mean}}"})
    r = nrc("run", first, "--no-save", "--format", "json")
    [claim] = json.loads(r.stdout)[0]["claims"]
    assert r.exit_code == 0 and claim["status"] == "holds" and claim["method"] == "t" and claim["scale"] == "log"
    assert claim["confidence"] == 0.95 and claim["n"] == 3 and claim["estimate"] < claim["bound"] < 100
    between = (claim["estimate"] + claim["bound"]) / 2  # the estimate is under it, its bound is not
    path = suite(
        write, {"name": "m", "seeds": "seeds: 3", "expect": f"{{pos_err_mean_mm: {{le: {between}, over: mean}}}}"}
    )
    r = nrc("run", path, "--no-save", "--format", "json")
    [claim] = json.loads(r.stdout)[0]["claims"]
    assert r.exit_code == 0 and claim["status"] == "unresolved" and claim["needed_n"] > 3
    table = nrc("run", path, "--no-save")
    assert "unresolved" in table.stdout and table.exit_code == 0
    strict = nrc("run", path, "--no-save", "--strict")
    said = " ".join(strict.stderr.split())
    assert strict.exit_code == 1 and "is unresolved: geometric mean of 3 seeds" in said
    assert f"about {claim['needed_n']} seeds would resolve it" in said


@pytest.mark.parametrize("where", ["claim", "suite"])
@pytest.mark.parametrize("value", [0.5, 1.0, 1.5, "high"])
def test_a_confidence_outside_a_half_and_one_is_a_spec_error(write, where, value):
    expect = "{pos_err_mean_mm: {le: 5.0, over: mean" + (f", confidence: {value}" if where == "claim" else "") + "}}"
    text = (
        ("confidence: " + str(value) + "\n" if where == "suite" else "")
        + "experiments:"
        + NOISY.format(name="m", seeds="seeds: 3", expect=expect)
    )
    r = nrc("validate", write(text, "suite.yaml"))
    assert r.exit_code == 2 and "confidence" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_a_suites_confidence_is_every_claims_that_states_none(write):
    expect = "{pos_err_mean_mm: {le: 100.0, over: mean}, success_rate: {ge: 0.5, over: mean, confidence: 0.8}}"
    text = "confidence: 0.99\nexperiments:" + NOISY.format(name="m", seeds="seeds: 3", expect=expect)
    r = nrc("run", write(text, "suite.yaml"), "--no-save", "--format", "json")
    assert [c["confidence"] for c in json.loads(r.stdout)[0]["claims"]] == [0.99, 0.8]
