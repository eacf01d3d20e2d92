from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def write(tmp_path):
    """Write a YAML file under tmp_path and return its path."""

    def _write(text: str, name: str = "spec.yaml") -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        return path

    return _write


@pytest.fixture(autouse=True)
def _no_columns(monkeypatch):
    """The tests see nrc's own width off a terminal: pytest-xdist's workers set COLUMNS=80, which
    nrc's tables follow (tests/test_cli.py sets it where that is the point)."""
    monkeypatch.delenv("COLUMNS", raising=False)
