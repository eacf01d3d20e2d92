"""nrc sweep: a grid times seeds, recorded as each run finishes, on a process pool or on Dask,
resumable after a crash."""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from nrc_cli.cli import app

from .conftest import ROOT

runner = CliRunner()
NOISY = ROOT / "configs" / "analytic-ik-arm3-noisy-stereo.yaml"
GRID = ["--grid", "plant.sensor.noise_px=0.5,1.0,2.0", "--grid", "evaluate.n_targets=50:150:3", "--seeds", "5"]


def nrc(*args):
    return runner.invoke(app, [str(a) for a in args])


def sweep_csv(tmp_path: Path, name: str, *extra) -> str:
    r = nrc("sweep", NOISY, *GRID, "--out", tmp_path / name, "--no-figures", "--format", "csv", *extra)
    assert r.exit_code == 0, r.stderr
    return r.stdout


def test_a_3x3x5_sweep_is_the_same_on_every_engine(tmp_path):
    local = sweep_csv(tmp_path, "local", "--jobs", "2")
    assert len(local.strip().splitlines()) == 1 + 9  # a header and a line per grid point
    assert local == sweep_csv(tmp_path, "one", "--jobs", "1")
    assert local == sweep_csv(tmp_path, "dask", "--engine", "dask", "--jobs", "2")  # a LocalCluster
    lines = (tmp_path / "local" / "sweep.jsonl").read_text().splitlines()
    assert len(lines) == 45 and all(json.loads(line)["status"] == "ok" for line in lines)
    # each point's 95% interval of its mean over its 5 seeds (an error: on the log scale)
    for row in csv.DictReader(io.StringIO(local)):
        low, mean, high = (float(row[f"pos_err_mean_mm_{k}"]) for k in ("low", "mean", "high"))
        assert low < mean < high and float(row["pos_err_mean_mm_min"]) < high


def test_a_sweep_on_a_scheduler_and_a_worker_started_on_loopback(tmp_path):
    pytest.importorskip("distributed")
    info = tmp_path / "scheduler.json"
    bin_dir = Path(sys.executable).parent
    env = os.environ | {"DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    scheduler = subprocess.Popen(
        [bin_dir / "dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
         "--scheduler-file", info],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
    )  # fmt: skip
    worker = None
    try:
        for _ in range(200):
            if info.exists() and info.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        worker = subprocess.Popen(
            [bin_dir / "dask", "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
        )  # fmt: skip
        on_cluster = sweep_csv(tmp_path, "cluster", "--engine", "dask", "--address", address)
    finally:
        for proc in (worker, scheduler):
            if proc is not None:
                proc.terminate()
                proc.wait(timeout=30)
    assert on_cluster == sweep_csv(tmp_path, "local")


def test_a_killed_sweep_resumes_losing_nothing_and_rerunning_nothing(tmp_path):
    """A real crash: the sweep is killed (SIGKILL) once some runs are recorded; the resumed sweep
    runs only the rest, and ends with the table of an uninterrupted sweep."""
    spec = ROOT / "configs" / "ffn-specialised-planar.yaml"
    grid = ["--grid", "method.lr=0.001,0.003", "--grid", "budget.trials=300,400,500", "--seeds", "2",
            "--set", "evaluate.n_targets=100"]  # fmt: skip
    out = tmp_path / "killed"
    cmd = [sys.executable, "-c", "from nrc_cli.cli import main; main()", "sweep", spec, *grid, "--jobs", "1",
           "--out", out, "--no-figures", "--format", "csv"]  # fmt: skip
    proc = subprocess.Popen([str(c) for c in cmd], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    lines = out / "sweep.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not lines.exists() or len(lines.read_text().splitlines()) < 3):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    recorded = len(lines.read_text().splitlines())
    assert 3 <= recorded < 12, "the sweep should have been killed halfway"
    r = nrc("sweep", spec, *grid, "--jobs", "1", "--resume", out, "--no-figures", "--format", "csv")
    assert r.exit_code == 0, r.stderr
    assert f"{recorded} of 12 runs already finished there" in r.stderr
    keys = [
        (json.dumps(x["params"], sort_keys=True), x["seed"]) for x in map(json.loads, lines.read_text().splitlines())
    ]
    assert len(keys) == 12 and len(set(keys)) == 12  # nothing lost, nothing run twice
    whole = nrc("sweep", spec, *grid, "--jobs", "1", "--out", tmp_path / "whole", "--no-figures", "--format", "csv")
    assert r.stdout == whole.stdout


def test_a_run_that_diverges_is_recorded_and_the_others_go_on(tmp_path):
    spec = ROOT / "configs" / "feedback-error.yaml"
    r = nrc("sweep", spec, "--grid", "method.lr=0.3,60", "--set", "budget.trials=6", "--set", "method.window_s=3",
            "--set", "method.test_s=3", "--out", tmp_path / "s", "--no-figures", "--format", "jsonl")  # fmt: skip
    assert r.exit_code == 1
    recs = [json.loads(line) for line in (tmp_path / "s" / "sweep.jsonl").read_text().splitlines()]
    assert {x["params"]["method.lr"]: x["status"] for x in recs} == {0.3: "ok", 60: "diverged"}
    assert "diverged" in r.stderr and next(x["error"] for x in recs if x["status"] == "diverged")


def test_a_sweep_writes_a_plot_per_metric_and_parameter(tmp_path):
    r = nrc("sweep", NOISY, "--grid", "plant.sensor.noise_px=0.5,1.0", "--seeds", "2", "--metric",
            "pos_err_mean_mm", "--out", tmp_path / "p")  # fmt: skip
    assert r.exit_code == 0, r.stderr
    png = tmp_path / "p" / "pos_err_mean_mm-vs-plant_sensor_noise_px.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "mean ± std [min, max]" in r.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--grid", "method.lrr=0.1,0.2"], "did you mean"),
        (["--grid", "plant.sensor.noise_px=1:2:0"], "is empty"),
        (["--grid", "plant.sensor.noise_px=1,2", "--seeds", "0"], "--seeds 0"),
        (["--grid", "plant.sensor.noise_px"], "expected KEY=V1,V2"),
        ([], "at least one --grid"),
    ],
)
def test_bad_sweeps_are_one_line_each(tmp_path, args, message):
    spec = ROOT / "configs" / "ffn-specialised-planar.yaml" if "lrr" in str(args) else NOISY
    r = nrc("sweep", spec, *args, "--out", tmp_path / "bad")
    assert r.exit_code == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_resume_refuses_a_folder_that_is_not_this_sweep(tmp_path):
    r = nrc("sweep", NOISY, "--grid", "plant.sensor.noise_px=1,2", "--resume", tmp_path)
    assert r.exit_code == 2 and "not a sweep folder" in r.stderr
    assert (
        nrc("sweep", NOISY, "--grid", "plant.sensor.noise_px=1,2", "--out", tmp_path / "s", "--no-figures").exit_code
        == 0
    )
    other = nrc("sweep", NOISY, "--grid", "plant.sensor.noise_px=1,3", "--resume", tmp_path / "s")
    assert other.exit_code == 2 and "another sweep" in other.stderr
    again = nrc("sweep", NOISY, "--grid", "plant.sensor.noise_px=1,2", "--out", tmp_path / "s")
    assert again.exit_code == 2 and "--resume" in again.stderr
