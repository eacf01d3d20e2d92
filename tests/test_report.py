"""nrc report: one self-contained HTML file, and its summary as Markdown."""

from __future__ import annotations

import base64
import html
import io
import json
import os
import re
import shutil
import subprocess
from html.parser import HTMLParser

import matplotlib.image
import pytest
from typer.testing import CliRunner

from nrc_cli.cli import app

from .conftest import ROOT

runner = CliRunner()
SUITE = """
experiments:
  - config: {root}/configs/visual-servo.yaml
    set: {{budget.trials: 10}}
  - config: {root}/configs/eye-in-hand.yaml
    set:
      budget.trials: 12
      seeds: 2
      expect:
        steps_steady: {{le: {{of: visual-servo}}, over: median}}
        success_rate: {{ge: 2.0, over: min, known: "a rate cannot exceed one; this claim is here to show the mark"}}
  - config: {root}/configs/ffn-specialised-planar.yaml
    set: {{budget.trials: 2000, expect: {{pos_err_mean_mm: {{lt: 1.0e6}}}}}}
"""
VOID = {"meta", "img", "br", "hr", "link", "input"}


class Page(HTMLParser):
    """The ids, internal links and images of a page, and whether its tags nest."""

    def __init__(self) -> None:
        super().__init__()
        self.ids, self.links, self.images, self.stack, self.errors = set(), [], [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href", "").startswith("#"):
            self.links.append(a["href"][1:])
        if tag == "img":
            self.images.append(a.get("src", ""))
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.errors.append(f"</{tag}> closes nothing open")


def nrc(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """A small suite's output (a baseline, a two-seed experiment with a known claim, a learner)
    and a small sweep folder."""
    tmp = tmp_path_factory.mktemp("report")
    suite = tmp / "suite.yaml"
    suite.write_text(SUITE.format(root=ROOT))
    r = nrc("run", suite, "--out", tmp / "runs", "--format", "json")
    assert r.exit_code in (0, 1) and r.stdout, r.stderr  # small budgets: some claims miss
    noisy = ROOT / "configs" / "analytic-ik-arm3-noisy-stereo.yaml"
    grid = ["--grid", "plant.sensor.noise_px=0.5,1.0", "--seeds", "2", "--metric", "pos_err_mean_mm"]
    sweep = nrc("sweep", noisy, *grid, "--out", tmp / "sweep")
    assert sweep.exit_code == 0, sweep.stderr
    report = tmp / "report.html"
    made = nrc("report", tmp / "runs", tmp / "sweep", "-o", report)
    assert made.exit_code == 0, made.stderr
    return tmp, json.loads(r.stdout), report


def test_the_report_parses_its_links_resolve_and_its_images_are_pngs(outputs):
    _, _, report = outputs
    text = report.read_text()
    page = Page()
    page.feed(text)
    assert not page.errors and page.stack == []
    assert page.links and all(link in page.ids for link in page.links)
    assert len(page.images) >= 4  # the experiments' figures and the sweep's plot
    for src in page.images:
        assert src.startswith("data:image/png;base64,")  # inlined: nothing to fetch
        png = base64.b64decode(src.split(",", 1)[1])
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and matplotlib.image.imread(io.BytesIO(png), format="png").size > 0
    assert not re.search(r"(src|href)=['\"]https?:", text)  # no network
    assert "<script" not in text


def test_the_report_shows_the_verdicts_the_suite_printed(outputs):
    _, runs, report = outputs
    text = html.unescape(report.read_text())
    for run in runs:
        assert f"id='exp-{run['name']}'" in text
    known = [c for r in runs for c in r["claims"] if c["status"] == "known"]
    assert known and "a rate cannot exceed one" in text
    assert "baseline" in text  # eye-in-hand beside the servo its claim refers to
    assert "Sweep" in text and "pos_err_mean_mm mean [min, max]" in text
    # how sure: each claim's confidence beside it, and the suite per section (the configs' sections)
    assert "How sure, per section" in text and "<td>8.1.1</td>" in text
    for c in (c for r in runs for c in r["claims"] if c["method"] != "none"):
        assert c["status"] in ("holds", "unresolved", "failed", "known")
    assert "no confidence statement" in text and "alt='section 8.1.1'" in text


def test_the_markdown_summary_is_the_suites_claims(outputs):
    tmp, runs, _ = outputs
    r = nrc("report", tmp / "runs", "--format", "md")
    assert r.exit_code == 0, r.stderr
    lines = [line for line in r.stdout.splitlines() if line.startswith("| `")]
    assert len(lines) == sum(len(x["claims"]) for x in runs)
    assert any("median of 2 seeds" in line for line in lines) and any(line.endswith("| known |") for line in lines)


def test_the_report_refuses_what_is_not_runs(tmp_path):
    r = nrc("report", tmp_path, "-o", tmp_path / "r.html")
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1


def test_every_image_loads_in_headless_chromium(outputs, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        assert not os.environ.get("CI"), "CI installs Chromium (.ci/run): it must be on the PATH there"
        pytest.skip("no Chromium on the PATH (.ci/run installs Debian's chromium)")
    _, _, report = outputs
    probe = """<script>
    window.__errors = [];
    window.addEventListener('error', e => window.__errors.push(String(e.message)));
    window.addEventListener('load', () => {
      const imgs = [...document.images];
      const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).length;
      document.body.setAttribute('data-check', JSON.stringify({images: imgs.length, bad, errors: window.__errors}));
    });
    </script>"""
    page = tmp_path / "probe.html"
    page.write_text(report.read_text().replace("<head>", "<head>" + probe, 1))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=10000", "--dump-dom"]  # fmt: skip
    dom = subprocess.run([chromium, *flags, page.as_uri()], capture_output=True, text=True, timeout=120).stdout
    found = re.search(r'data-check="([^"]*)"', dom)
    assert found, "the page did not finish loading in Chromium"
    check = json.loads(html.unescape(found.group(1)))
    assert check["images"] >= 4 and check["bad"] == 0 and check["errors"] == []


def test_a_report_is_written_whole_or_not_at_all(outputs, tmp_path):
    tmp, _, _ = outputs
    target = tmp_path / "nowhere" / "r.html"  # its folder does not exist
    r = nrc("report", tmp / "runs", "-o", target)
    assert r.exit_code == 2 and not target.exists() and not list(tmp_path.glob("**/.r.html.tmp"))
