"""The runner's divergence handling and the run folder's atomicity."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from nrc_cli import artifacts, plots, runner
from nrc_cli.cli import app
from nrc_cli.errors import RunFolderError, SpecError
from nrc_cli.methods.reaching.analytic_ik import AnalyticIK
from nrc_cli.spec import validate_spec

from .conftest import ROOT

SPEC = {
    "name": "t",
    "seed": 11,
    "plant": {"kind": "arm3"},
    "method": {"kind": "analytic-ik"},
    "evaluate": {"n_targets": 50},
    "expect": {"success_rate": {"ge": 1.0}},
}


def spec():
    return validate_spec(dict(SPEC), "<test>")


def test_resolve_fills_seed_and_budget():
    s = runner.resolve(validate_spec({**SPEC, "seed": None}, "<t>"))
    assert isinstance(s.seed, int) and s.budget.trials == 0


def test_non_finite_metrics_are_reported_as_diverged(monkeypatch):
    original = AnalyticIK.evaluate

    def broken(self, plant, rng, n):
        out = original(self, plant, rng, n)
        out.metrics["pos_err_mean_mm"] = float("nan")
        return out

    monkeypatch.setattr(AnalyticIK, "evaluate", broken)
    result = runner.run(spec())
    assert result.status == "diverged" and "pos_err_mean_mm" in result.error
    assert not result.passed
    assert result.summary()["metrics"]["pos_err_mean_mm"] is None  # JSON has no NaN
    cli = CliRunner().invoke(app, ["run", str(ROOT / "configs" / "analytic-ik-planar.yaml"), "--no-save"])
    assert cli.exit_code == 1 and "diverged" in cli.stderr


def test_interrupted_write_leaves_no_folder(tmp_path, monkeypatch):
    def boom(result):
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "figures", boom)
    result = runner.run(spec())
    with pytest.raises(KeyboardInterrupt):
        artifacts.write_run(result, tmp_path, "nrc run x")
    # nothing of it is left, not even its experiment's folder (SIGTERM while a finished run is written)
    assert list(tmp_path.iterdir()) == [] and result.run_dir is None
    (tmp_path / "t" / "kept").mkdir(parents=True)  # an experiment folder holding anything else stays
    with pytest.raises(KeyboardInterrupt):
        artifacts.write_run(result, tmp_path, "nrc run x")
    assert [p.name for p in (tmp_path / "t").iterdir()] == ["kept"]


def test_a_name_clash_never_overwrites(tmp_path):
    result = runner.run(spec())
    first = artifacts.write_run(result, tmp_path, "nrc run x", figures=False)
    second = artifacts.write_run(result, tmp_path, "nrc run x", figures=False)
    assert first != second and first.exists() and second.exists()
    assert artifacts.read_run(second).run_dir == str(second)


def test_history_round_trips(tmp_path):
    s = validate_spec({**SPEC, "method": {"kind": "dls-ik"}, "expect": {}}, "<t>")
    result = runner.run(s)
    folder = artifacts.write_run(result, tmp_path, "nrc run x")
    back = artifacts.read_run(folder)
    assert list(back.history) == ["iteration", "converged_fraction", "residual_median_mm"]
    for k, v in result.history.items():
        assert np.array_equal(back.history[k], v)
    assert (folder / "learning_curve.png").exists()
    with pytest.raises(RunFolderError, match=r"result\.json: is missing"):
        artifacts.read_run(tmp_path)


def test_a_run_folder_an_earlier_nrc_wrote_with_a_retired_key_still_reads(tmp_path):
    """``method.baselines`` is gone (the baselines are runs of their own); a run folder that
    holds it reads back without it, its metrics as they were measured."""
    import yaml

    s = validate_spec({**SPEC, "plant": {"kind": "rooms"}, "method": {"kind": "nearest-map"}, "expect": {}}, "<t>")
    folder = artifacts.write_run(runner.run(runner.resolve(s, quick=True)), tmp_path, "nrc run x", figures=False)
    data = yaml.safe_load((folder / "spec.yaml").read_text())
    data["method"]["baselines"] = True
    (folder / "spec.yaml").write_text(yaml.safe_dump(data))
    back = artifacts.read_run(folder)
    assert "baselines" not in back.spec.method.model_dump()
    with pytest.raises(SpecError, match="no longer a setting"):  # a spec given to run is refused it
        validate_spec(data, "<t>")
