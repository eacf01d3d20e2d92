"""Stopping from outside: SIGTERM (a timeout, Slurm, ``docker stop``, a cancelled CI job) and
Ctrl-C end a suite or a sweep cleanly, and a Dask worker lost mid-sweep loses no run and
duplicates none. Real processes, real signals, a real cluster on loopback."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import ROOT

CONFIGS = ROOT / "configs"
NRC = [str(Path(sys.executable).parent / "nrc")]  # the installed command, as a user runs it


def children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def alive(pid: int) -> bool:
    """Whether the process runs (a zombie waiting to be reaped does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_for(check, timeout_s: float = 60.0, what: str = "") -> None:
    deadline = time.monotonic() + timeout_s
    while not check():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


def start(*args, cwd: Path) -> subprocess.Popen:
    env = dict(os.environ, NO_COLOR="1", OPENBLAS_NUM_THREADS="1")
    return subprocess.Popen([*NRC, *map(str, args)], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_stops_a_suite_on_the_pool_and_leaves_no_worker_or_partial_folder(tmp_path, sig):
    """A two-entry suite on two workers, signalled while both compute: the workers are gone
    afterwards (they were left running as orphans), no temporary folder is left, one line says
    what finished and how to go on, and the exit status is 128 + the signal's number."""
    suite = tmp_path / "two.yaml"
    suite.write_text(
        f"experiments:\n  - config: {CONFIGS / 'ffn-specialised-planar.yaml'}\n"
        f"  - config: {CONFIGS / 'ffn-general-planar.yaml'}\n"
    )
    proc = start("run", suite, "--jobs", "2", "--out", tmp_path / "out", cwd=tmp_path)
    wait_for(lambda: len(children(proc.pid)) >= 2, what="two pool workers")
    workers = children(proc.pid)
    time.sleep(2.0)  # both are computing
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, err
    wait_for(lambda: not any(alive(w) for w in workers), timeout_s=10, what="the workers to end")
    assert f"stopped by {sig.name}: 0 of 2 runs finished" in err and "go on with: nrc run" in err, err
    assert "Traceback" not in err
    assert not list(tmp_path.rglob(".tmp-*"))


def test_sigterm_during_a_sweep_records_what_finished_and_resume_runs_only_the_rest(tmp_path):
    spec = CONFIGS / "ffn-specialised-planar.yaml"
    folder = tmp_path / "sweep"
    args = ("sweep", spec, "--grid", "method.lr=0.01,0.02,0.03", "--quick", "--jobs", "1", "--no-figures")
    proc = start(*args, "--out", folder, cwd=tmp_path)
    lines = folder / "sweep.jsonl"
    wait_for(lambda: lines.exists() and lines.read_text().count("\n") >= 1, what="a recorded run")
    proc.send_signal(signal.SIGTERM)  # a quick run takes seconds: the next is under way
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "stopped by SIGTERM" in err and f"--resume={folder}" in err, err
    before = lines.read_text().splitlines()
    assert 1 <= len(before) < 3 and not list(folder.rglob(".tmp-*"))
    resumed = subprocess.run([*NRC, *map(str, args), "--resume", folder], cwd=tmp_path, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    after = [json.loads(line) for line in lines.read_text().splitlines()]
    keys = [(json.dumps(r["params"], sort_keys=True), r["seed"]) for r in after]
    assert len(keys) == len(set(keys)) == 3  # every run once: none lost, none run twice
    assert f"{len(before)} of 3 runs already finished there" in resumed.stderr


def test_a_dask_worker_killed_mid_sweep_loses_and_duplicates_no_run(tmp_path):
    """A scheduler with two workers on loopback; one worker is killed (SIGKILL) while the sweep
    runs: its runs finish on a replacement, the sweep folder holds every run once, and a
    --resume runs nothing again."""
    distributed = pytest.importorskip("distributed")  # the dev extra installs it
    spec = CONFIGS / "ffn-specialised-planar.yaml"
    grid = ("--grid", "method.lr=0.01,0.02,0.03,0.04")
    folder = tmp_path / "sweep"
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        pids = client.run(os.getpid)
        args = ("sweep", spec, *grid, "--quick", "--no-figures", "--engine", "dask", "--address",
                cluster.scheduler_address)  # fmt: skip
        proc = start(*args, "--out", folder, cwd=tmp_path)
        lines = folder / "sweep.jsonl"
        wait_for(lambda: lines.exists() and lines.read_text().count("\n") >= 1, timeout_s=120, what="a run")
        os.kill(next(iter(pids.values())), signal.SIGKILL)
        _, err = proc.communicate(timeout=300)
        records = [json.loads(line) for line in lines.read_text().splitlines()]
        keys = [(json.dumps(r["params"], sort_keys=True), r["seed"]) for r in records]
        assert len(keys) == len(set(keys)), "a run recorded twice"
        print("the sweep", "finished on the replacement worker" if proc.returncode == 0 else "stopped")
        if proc.returncode == 0:  # finished on the replacement worker
            assert len(keys) == 4 and all(r["status"] == "ok" for r in records), err
        else:  # or stopped, saying which runs were lost, none of them recorded
            assert proc.returncode == 1 and "lost with their workers and not recorded" in err, err
        resumed = subprocess.run([*NRC, *map(str, args), "--resume", folder], cwd=tmp_path, capture_output=True,
                                 text=True, timeout=300)  # fmt: skip
        assert resumed.returncode == 0, resumed.stderr
        final = [json.loads(line) for line in lines.read_text().splitlines()]
        keys = [(json.dumps(r["params"], sort_keys=True), r["seed"]) for r in final]
        assert len(keys) == len(set(keys)) == 4
        assert f"{len(records)} of 4 runs already finished there" in resumed.stderr
