"""The README true by test: its short ``console`` examples are run and what they print is compared
with what the README shows, by structure (the rows and columns of a table, the error sentences,
the exit code) with numbers, times and digests masked. A change that alters what nrc prints in
these examples must update the README.

The examples run (under 10 s in all), named by their command; each must still be in the README:
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from typer.testing import CliRunner

from nrc_cli.cli import app

from .conftest import ROOT

#: command -> its exit code: the README's examples this test runs.
EXAMPLES = {
    "nrc run configs/analytic-ik-arm3-stereo.yaml": 0,
    "nrc run bad.yaml": 2,
}


def console_blocks(text: str) -> list[list[str]]:
    return [block.splitlines() for block in re.findall(r"```console\n(.*?)```", text, flags=re.S)]


def commands(block: list[str]) -> list[tuple[str, list[str]]]:
    """A block's commands, each with the lines shown after it."""
    out: list[tuple[str, list[str]]] = []
    for line in block:
        if line.startswith("$ "):
            out.append((line[2:].split("  #")[0].strip(), []))
        elif out:
            out[-1][1].append(line)
    return out


def shape(lines: list[str]) -> list[str]:
    """Lines as their structure: numbers, times and hex digests masked, runs of spaces and of a
    table's rules one space, blank lines dropped; sorted, since stdout and stderr interleave."""
    out = []
    for line in lines:
        line = re.sub(r"\b\d{8}-\d{6}-[0-9a-f]{8}-s\d+\b", "RUN", line)
        line = re.sub(r"\b[0-9a-f]{8,12}\b", "HEX", line)
        line = re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?", "N", line)
        line = re.sub(r"[ ─━]+", " ", line).strip()
        if line:
            out.append(line)
    return sorted(out)


README = (ROOT / "README.md").read_text()
SHOWN = {cmd: shown for block in console_blocks(README) for cmd, shown in commands(block)}
FILES = {cmd[4:]: shown for cmd, shown in SHOWN.items() if cmd.startswith("cat ")}


@pytest.mark.parametrize("command", list(EXAMPLES))
def test_a_readme_example_prints_what_the_readme_shows(command, tmp_path, monkeypatch):
    assert command in SHOWN, f"the README no longer shows {command!r}: update EXAMPLES"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "configs").symlink_to(ROOT / "configs")
    for name, content in FILES.items():  # what a `$ cat FILE` of the README shows
        Path(name).write_text("\n".join(content) + "\n")
    r = CliRunner().invoke(app, shlex.split(command)[1:], env={"COLUMNS": "200"})
    assert r.exit_code == EXAMPLES[command], r.output
    assert shape((r.stdout + r.stderr).splitlines()) == shape(SHOWN[command])
