"""Run identity: a digest of what determines a run (not its name, claims or seed; a file's
contents, not its path), runs grouped by name and digest wherever they are read back, and the
provenance of every run folder."""

from __future__ import annotations

import json
import shutil

from typer.testing import CliRunner

import nrc_cli as nrc
from nrc_cli.cli import app
from nrc_cli.spec import load, setup_differences, setup_digest

from .conftest import ROOT

STEREO = ROOT / "configs" / "analytic-ik-arm3-stereo.yaml"
DRAWN = ROOT / "configs" / "hopfield-map-drawn.yaml"


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_the_digest_is_the_set_up_not_the_name_claims_or_seed():
    [(_, base)] = load(STEREO)
    [(_, renamed)] = load(STEREO, ["name=other", "seed=9", "expect={}", "description=x"])
    [(_, noisier)] = load(STEREO, ["plant.sensor.noise_px=1"])
    assert setup_digest(base) == setup_digest(renamed) != setup_digest(noisier)
    assert setup_differences(base, noisier) == ["plant.sensor.noise_px: 0.0 → 1.0"]


def test_a_room_file_counts_by_its_contents_not_its_path(tmp_path):
    [(_, here)] = load(DRAWN)
    for f in ("office.txt", "kitchen.txt", "study.txt"):
        shutil.copy(ROOT / "configs" / "rooms" / f, tmp_path / f)
    moved = [f"plant.files=[{tmp_path / 'office.txt'}, {tmp_path / 'kitchen.txt'}, {tmp_path / 'study.txt'}]"]
    [(_, there)] = load(DRAWN, moved)
    assert setup_digest(here) == setup_digest(there)
    (tmp_path / "study.txt").write_text((tmp_path / "study.txt").read_text().replace(".", "#", 1))
    assert setup_digest(here) != setup_digest(there)


def test_two_set_ups_of_one_name_are_two_experiments_their_differences_spelled_out(tmp_path):
    runs = tmp_path / "runs"
    assert cli("run", STEREO, "--out", runs).exit_code == 0
    r = cli("run", STEREO, "--set", "plant.sensor.noise_px=1", "--seed", "7", "--out", runs)
    assert r.exit_code == 1  # 1 px of noise breaks the sub-micrometre claim: on purpose here
    folders = sorted((runs / "analytic-ik-arm3-stereo").iterdir())
    digests = [json.loads((f / "result.json").read_text())["digest"] for f in folders]
    assert len(set(digests)) == 2 and all(f.name.split("-")[2] == d[:8] for f, d in zip(folders, digests, strict=True))
    md = cli("report", runs, "--format", "md").stdout
    assert "4 claims over 2 experiments: 2 hold, 2 fail" in md
    assert all(f"analytic-ik-arm3-stereo [{d[:8]}]" in md for d in digests)
    page = tmp_path / "r.html"
    assert cli("report", runs, "-o", page).exit_code == 0
    assert (
        "plant.sensor.noise_px: 0.0 → 1.0" in page.read_text() or "plant.sensor.noise_px: 1.0 → 0.0" in page.read_text()
    )
    back = nrc.read_run(runs / "analytic-ik-arm3-stereo")
    assert len(back) == 2 and {r.spec.seed for r in back} == {1, 7}  # not one experiment "seeds 1, 7"
    same = cli("compare", runs, runs, "--format", "json")
    rows = json.loads(same.stdout)
    assert same.exit_code == 0 and {r["experiment"] for r in rows} == {
        f"analytic-ik-arm3-stereo [{d[:8]}]" for d in digests
    }


def test_every_run_folder_says_how_where_and_when_it_was_made(tmp_path):
    assert cli("run", STEREO, "--set", "evaluate.n_targets=50", "--out", tmp_path).exit_code == 0
    [made] = tmp_path.rglob("provenance.json")
    p = json.loads(made.read_text())
    assert p["command"].startswith("nrc run ") and "--set=evaluate.n_targets=50" in p["command"]
    assert p["nrc"] and p["host"] and p["started"] <= p["ended"]
    assert (p["commit"] is None) == (p["dirty"] is None)  # a checkout says both, an installed nrc neither
    if p["commit"]:
        assert len(p["commit"]) == 40 and isinstance(p["dirty"], bool)
