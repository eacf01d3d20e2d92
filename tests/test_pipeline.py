"""The application layer: every face runs a suite through it, so the command line, the Python API
and every engine write the same run folders."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import nrc_cli as nrc
from nrc_cli import artifacts, pipeline, runner
from nrc_cli.cli import app
from nrc_cli.spec import load

from .conftest import ROOT

CLI = CliRunner()
#: A small suite with seeds and a claim against another experiment (judged before it is written).
SUITE = """
experiments:
  - config: {root}/configs/analytic-ik-planar.yaml
  - config: {root}/configs/dls-ik-planar3.yaml
    set: {{seeds: 2, expect.success_rate.over: min}}
  - config: {root}/configs/ffn-specialised-planar.yaml
    set:
      expect.pos_err_mean_mm: {{gt: {{of: analytic-ik-planar}}}}
"""
#: The claim's run first: it finishes before what it refers to has run.
REFERS_FIRST = """
experiments:
  - config: {root}/configs/ffn-specialised-planar.yaml
    set:
      expect.pos_err_mean_mm: {{gt: {{of: analytic-ik-planar}}}}
  - config: {root}/configs/analytic-ik-planar.yaml
"""
#: What a run folder's result.json may differ in between two runs of one spec: when and where.
WHERE_AND_WHEN = ("run_dir", "wall_s", "timings")


def nrc_cli(*args):
    return CLI.invoke(app, [str(a) for a in args])


def folders(out: Path) -> dict[str, Path]:
    return {f"{f.parent.name}/{f.name.split('-s')[-1]}": f for f in sorted(out.glob("*/*")) if artifacts.is_run(f)}


def assert_same_run_folders(a: Path, b: Path, files=("metrics.json", "spec.yaml", "history.csv"), arrays=True) -> None:
    """Every run folder of ``a`` has its twin in ``b``: ``files`` byte for byte, the same arrays,
    and result.json (metrics, claims and their verdicts) equal but for when and where it ran."""
    fa, fb = folders(a), folders(b)
    assert fa.keys() == fb.keys() and fa
    for key, x in fa.items():
        y = fb[key]
        for name in files:
            assert (x / name).read_bytes() == (y / name).read_bytes(), (key, name)
        rx, ry = (json.loads((f / "result.json").read_text()) for f in (x, y))
        assert {k: v for k, v in rx.items() if k not in WHERE_AND_WHEN} == {
            k: v for k, v in ry.items() if k not in WHERE_AND_WHEN
        }, key
        if not arrays:
            continue
        ax, ay = artifacts.read_run(x).arrays, artifacts.read_run(y).arrays
        assert ax.keys() == ay.keys(), key
        for k in ax:  # NaN where both have NaN (an unreachable target has no posture)
            np.testing.assert_array_equal(ax[k], ay[k], err_msg=f"{key}: {k}")


@pytest.fixture(scope="module")
def suite(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("suite") / "suite.yaml"
    path.write_text(SUITE.format(root=ROOT))
    return path


@pytest.fixture(scope="module")
def by_cli(suite, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("cli")
    r = nrc_cli("run", suite, "--quick", "--out", out)
    assert r.exit_code == 0, r.stderr
    return out


def test_the_command_line_and_the_api_on_two_processes_write_the_same_run_folders(suite, by_cli, tmp_path):
    results = nrc.run(suite, quick=True, save=True, out=tmp_path, jobs=2)
    assert [r.name for r in results] == ["analytic-ik-planar", "dls-ik-planar3", "ffn-specialised-planar"]
    assert_same_run_folders(by_cli, tmp_path)


def test_nrc_run_on_dask_writes_what_it_writes_in_process(suite, by_cli, tmp_path):
    pytest.importorskip("distributed")  # the dev extra installs it
    r = nrc_cli("run", suite, "--quick", "--engine", "dask", "--jobs", "2", "--out", tmp_path)
    assert r.exit_code == 0, r.stderr
    # Dask's workers run BLAS on one thread (distributed.nanny.pre-spawn-environ), a pool's on the
    # machine's cores: a learning curve may differ in its last digit, its metrics and claims do not
    assert_same_run_folders(by_cli, tmp_path, files=("metrics.json", "spec.yaml"), arrays=False)
    assert "--engine=dask" in next(tmp_path.glob("*/*/command.txt")).read_text()


def test_the_api_resumes_a_suite_output_running_only_what_it_lacks(suite, by_cli, tmp_path, monkeypatch):
    out = tmp_path / "out"
    shutil.copytree(by_cli, out)
    last = sorted((out / "dls-ik-planar3").iterdir())[-1]  # its second seed's
    seed = artifacts.read_run(last).spec.seed
    shutil.rmtree(last)
    ran = []
    real = runner.run

    def counted(spec, **kw):
        ran.append((spec.name, spec.seed))
        return real(spec, **kw)

    monkeypatch.setattr(runner, "run", counted)
    nrc.run(suite, quick=True, save=True, resume=out)
    assert ran == [("dls-ik-planar3", seed)]
    assert_same_run_folders(by_cli, out)


def test_a_run_that_refers_to_another_is_written_once_after_it_with_its_verdict(tmp_path):
    path = tmp_path / "suite.yaml"
    path.write_text(REFERS_FIRST.format(root=ROOT))
    plan = pipeline.plan(load(path), quick=True)
    finished, saved = [], []
    hooks = pipeline.Hooks(
        finished=lambda spec, *rest: finished.append((spec.name, list(saved))),
        saved=lambda r, folder: saved.append(r.spec.name),
    )
    pipeline.execute(plan, out=tmp_path / "out", jobs=1, hooks=hooks)
    # the claim's run waited, unwritten, for the run it refers to; then both were written, once
    assert finished == [("ffn-specialised-planar", []), ("analytic-ik-planar", [])]
    assert sorted(saved) == ["analytic-ik-planar", "ffn-specialised-planar"]
    [folder] = (tmp_path / "out" / "ffn-specialised-planar").iterdir()
    [claim] = json.loads((folder / "result.json").read_text())["claims"]
    assert claim["estimate"] is not None and claim["threshold"] is not None, claim


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_address_without_the_dask_engine_is_refused(command):
    args = [command, ROOT / "configs" / "analytic-ik-planar.yaml", "--address", "tcp://127.0.0.1:8786", "--quick"]
    r = nrc_cli(*args, *(["--grid", "evaluate.n_targets=20,30"] if command == "sweep" else ["--no-save"]))
    assert r.exit_code == 2 and "--address tcp://127.0.0.1:8786: names a Dask scheduler" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
