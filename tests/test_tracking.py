"""nrc's runs in a real local MLflow store (mlflow-skinny, a file store): what is logged is read
back with MLflow's own client, and exporting again logs nothing twice."""

from __future__ import annotations

import datetime
import json

import pytest
from mlflow.tracking import MlflowClient  # the mlflow extra (mlflow-skinny), part of the dev extra
from typer.testing import CliRunner

from nrc_cli.cli import app

from .conftest import ROOT

SOM = ROOT / "configs" / "som-jacobian.yaml"
PLANAR = ROOT / "configs" / "analytic-ik-planar.yaml"


@pytest.fixture(autouse=True)
def _no_telemetry(monkeypatch):
    monkeypatch.setenv("MLFLOW_DISABLE_TELEMETRY", "true")
    monkeypatch.setenv("MLFLOW_ALLOW_FILE_STORE", "true")
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def store(tmp_path):
    uri = (tmp_path / "mlruns").as_uri()
    client = MlflowClient(tracking_uri=uri)
    return uri, client


def test_a_run_is_logged_whole_and_once(tmp_path):
    quick = ["--set", "budget.trials=600", "--set", "method.shape=[3,4,2]", "--set", "evaluate.n_targets=50"]
    r = cli("run", SOM, *quick, "--seed", "2", "--out", tmp_path / "runs")
    assert r.exit_code in (0, 1), r.stderr
    uri, client = store(tmp_path)
    first = cli("export", tmp_path / "runs", "--to", "mlflow", "--tracking-uri", uri)
    assert first.exit_code == 0 and "1 run(s) logged, 0 there already" in first.stderr, first.stderr
    again = cli("export", tmp_path / "runs", "--tracking-uri", uri)
    assert "0 run(s) logged, 1 there already" in again.stderr
    eid = client.get_experiment_by_name("nrc").experiment_id
    [run] = client.search_runs([eid])
    folder = next((tmp_path / "runs" / "som-jacobian").iterdir())
    result = json.loads((folder / "result.json").read_text())
    assert run.data.tags["nrc.digest"] == result["digest"] and run.data.tags["nrc.seed"] == "2"
    assert run.data.params["method.shape"] == "[3, 4, 2]" and run.data.params["budget.trials"] == "600"
    assert run.data.metrics["pos_err_mean_mm"] == pytest.approx(result["metrics"]["pos_err_mean_mm"], rel=1e-12)
    for claim in result["claims"]:
        assert run.data.tags[f"claim.{claim['metric']}.{claim['op']}"] == claim["status"]
    curve = client.get_metric_history(run.info.run_id, "curve.pos_err_mean_mm")
    history = (folder / "history.csv").read_text().splitlines()
    assert len(curve) == len(history) - 1 and [m.step for m in curve] == sorted(m.step for m in curve)
    names = {a.path for a in client.list_artifacts(run.info.run_id)}
    assert {"spec.yaml", "result.json", "provenance.json", "figures"} <= names
    assert any(a.path.endswith(".png") for a in client.list_artifacts(run.info.run_id, "figures"))
    assert run.data.tags["nrc.command"].startswith("nrc run")
    made = json.loads((folder / "provenance.json").read_text())  # the run's own times, not the export's
    assert run.info.start_time // 1000 == int(datetime.datetime.fromisoformat(made["started"]).timestamp())


def test_run_and_sweep_track_as_they_go_a_sweep_a_parent_with_a_child_per_point(tmp_path):
    uri, client = store(tmp_path)
    r = cli("run", PLANAR, "--set", "evaluate.n_targets=30", "--out", tmp_path / "runs", "--track", "mlflow",
            "--tracking-uri", uri, "--experiment", "tour")  # fmt: skip
    assert r.exit_code == 0 and "1 run(s) logged" in r.stderr, r.stderr
    s = cli("sweep", PLANAR, "--grid", "evaluate.n_targets=20,30", "--seeds", "2", "--out", tmp_path / "sw",
            "--no-figures", "--track", "mlflow", "--tracking-uri", uri, "--experiment", "tour")  # fmt: skip
    assert s.exit_code == 0 and "7 run(s) logged" in s.stderr, s.stderr
    eid = client.get_experiment_by_name("tour").experiment_id
    [parent] = client.search_runs([eid], filter_string="tags.`nrc.sweep` != ''")
    points = client.search_runs([eid], filter_string=f"tags.`mlflow.parentRunId` = '{parent.info.run_id}'")
    assert sorted(p.data.params["evaluate.n_targets"] for p in points) == ["20", "30"]
    for p in points:
        seeds = client.search_runs([eid], filter_string=f"tags.`mlflow.parentRunId` = '{p.info.run_id}'")
        assert sorted(x.data.tags["nrc.seed"] for x in seeds) == ["3", "4"]
        assert p.data.metrics["success_rate"] == 1.0
    assert cli("run", PLANAR, "--no-save", "--track", "mlflow").exit_code == 2  # nothing saved to log


def test_without_mlflow_the_error_says_how_to_install_it(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_mlflow(name, *args, **kwargs):
        if name.startswith("mlflow"):
            raise ImportError(name)
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_mlflow)
    assert cli("run", PLANAR, "--set", "evaluate.n_targets=20", "--out", tmp_path).exit_code == 0
    r = cli("export", tmp_path)
    assert r.exit_code == 2 and "pip install 'nrc[mlflow]'" in r.stderr and len(r.stderr.strip().splitlines()) == 1
