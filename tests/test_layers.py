"""The layers of nrc, written down in .importlinter, hold: no module imports one on a higher
layer (imports inside functions count) and no package has an import circle."""

from __future__ import annotations

import os
import shutil
import subprocess

from .conftest import ROOT


def test_the_import_contracts_hold():
    lint = shutil.which("lint-imports")
    assert lint, "lint-imports is not installed (the dev extra has import-linter)"
    r = subprocess.run([lint, "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[r.stdout.find("Broken contracts") :] or r.stdout + r.stderr
    assert "Contracts: 2 kept, 0 broken." in r.stdout


def test_a_lower_module_importing_a_face_breaks_the_layers(tmp_path):
    """The contract can fail: the same contract on a copy of the package in which
    ``nrc_cli.errors`` imports the command line."""
    copy = tmp_path / "nrc_cli"
    shutil.copytree(ROOT / "nrc_cli", copy, ignore=shutil.ignore_patterns("__pycache__"))
    errors = copy / "errors.py"
    errors.write_text(errors.read_text() + "\n\ndef _climb():\n    from nrc_cli import cli  # noqa: F401\n")
    shutil.copy(ROOT / ".importlinter", tmp_path / ".importlinter")
    env = os.environ | {"PYTHONPATH": str(tmp_path)}  # the copy, not the installed package
    r = subprocess.run(
        [shutil.which("lint-imports"), "--no-cache"], cwd=tmp_path, capture_output=True, text=True, env=env
    )
    assert r.returncode != 0 and "nrc_cli.errors is not allowed to import nrc_cli.cli" in r.stdout, r.stdout
