"""A report a person can open: one self-contained HTML file (``nrc report ... -o report.html``),
or its summary as Markdown (``--format md``, which is how the README's Results table is made).

Everything is read from what runs saved: run folders (grouped by experiment; an experiment
with runs of several seeds is judged over them exactly as the suite judges it), and sweep
folders (``sweep.json``). The HTML has no script and loads nothing: its figures are inlined as
``data:`` URIs, so it can be mailed, archived or opened offline.
"""

from __future__ import annotations

import base64
import html
import io
import math
import re
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path

from nrc_cli import plots
from nrc_cli.pipeline import judge_folders
from nrc_cli.results import Claim, Experiment, RunResult, sections
from nrc_cli.spec import OPS, setup_differences
from nrc_cli.tables import STATUS_ORDER, fmt_number

#: The claim symbols as a page prints them.
SYMBOL = {op: text.replace("<=", "≤").replace(">=", "≥") for op, text in OPS.items()}
#: How a claim's status reads in the summary (results.STATUSES).
VERDICT = {
    "holds": "yes",
    "unresolved": "unresolved",
    "failed": "**no**",
    "known": "known",
    "now holds": "now holds",
    "pending": "pending",
    "not judged": "not judged",
}


@dataclass
class Entry:
    """One experiment of the report: its runs (one per seed), their verdict, where its figures are."""

    name: str
    item: RunResult | Experiment
    folders: list[Path]

    @property
    def spec(self):
        return self.item.spec

    @property
    def claims(self) -> list[Claim]:
        return self.item.claims


@dataclass
class SweepEntry:
    folder: Path
    ident: dict
    rows: list[dict]
    metrics: list[str]
    pngs: list[Path] = field(default_factory=list)


def collect(paths: list[Path], notes: list[str] | None = None) -> tuple[list[Entry], list[SweepEntry]]:
    """The experiments and sweeps under ``paths`` (run folders, suite outputs, sweep folders);
    what is left out (a folder that is not a finished run) is said in ``notes``."""
    sweeps = [_sweep(path) for path in paths if (path / "sweep.json").is_file()]
    runs = [path for path in paths if not (path / "sweep.json").is_file()]
    entries = [Entry(name, item, folders) for name, item, folders in judge_folders(runs, notes)] if runs else []
    return entries, sweeps


def _sweep(folder: Path) -> SweepEntry:
    from nrc_cli import sweeps as sw

    ident = sw.read_sweep(folder).model_dump()  # validated, as every file nrc reads back
    records = sw.read_records(folder / "sweep.jsonl")
    seeds = ident["seeds"]
    metrics = (
        list(ident["spec"].get("expect", None) or {})
        or list(dict.fromkeys(m for r in records.values() for m in r["metrics"]))[:3]
    )
    grid = ident["grid"]
    points = [
        dict(zip([a["key"] for a in grid], combo, strict=True)) for combo in product(*(a["values"] for a in grid))
    ]
    rows = sw.aggregate_points(points, seeds, records, metrics)
    return SweepEntry(folder, ident, rows, metrics, sorted(folder.glob("*.png")))


# -- Markdown ---------------------------------------------------------------------------------------
def claim_text(c: Claim) -> str:
    value = "pending" if c.threshold is None else fmt_number(c.threshold)
    text = f"{c.metric} {SYMBOL[c.op]} {value}" + (f" ({c.against})" if c.against else "")
    if c.seeds > 1:
        text += f", {c.statistic}"
    return text


def summary_rows(entries: list[Entry]) -> list[tuple[str, str, str, str, str]]:
    """(experiment, claim, estimate, confidence, verdict) for every claim, and the outcome of
    runs that claim one (a divergence or a collapse shown on purpose)."""
    rows = []
    for e in entries:
        if e.spec.expect_status != "ok" or e.item.status != "ok":
            held = e.item.status == e.spec.expect_status
            rows.append(
                (e.name, f"status = {e.spec.expect_status}", f"{e.item.status}", "exact", "yes" if held else "**no**")
            )
        for c in e.claims:
            rows.append((e.name, claim_text(c), fmt_number(c.estimate), c.sureness(), VERDICT[c.status]))
    return rows


def markdown(entries: list[Entry], sweeps: list[SweepEntry]) -> str:
    """The summary as a Markdown table (what the README's Results section shows)."""
    rows = summary_rows(entries)
    claims = [c for e in entries for c in e.claims]
    counts = {s: sum(c.status == s for c in claims) for s in VERDICT}
    head = (
        f"{len(claims)} claims over {len(entries)} experiments: {counts['holds']} hold"
        + (f", {counts['unresolved']} unresolved" if counts["unresolved"] else "")
        + (f", {counts['known']} known deviations" if counts["known"] else "")
        + (f", {counts['failed']} fail" if counts["failed"] else "")
        + (f", {counts['now holds']} marked known now hold" if counts["now holds"] else "")
        + ".\n\n"
    )
    lines = ["| experiment | claim | estimate | confidence | held |", "| --- | --- | --- | --- | --- |"]
    lines += [f"| `{n}` | {_md(c)} | {_md(m)} | {_md(k)} | {v} |" for n, c, m, k, v in rows]
    out = head + "\n".join(lines) + "\n"
    for s in sweeps:
        out += f"\nSweep {_md(s.folder)}: {len(s.rows)} points x {len(s.ident['seeds'])} seeds.\n"
    return out


def _md(text: str) -> str:
    """Text for a Markdown table cell: every character Markdown would read as markup escaped."""
    return re.sub(r"([\\`*_{}\[\]<>()#+!|~])", r"\\\1", str(text))


# -- HTML -----------------------------------------------------------------------------------------------
CSS = """
body { font: 15px/1.45 system-ui, sans-serif; max-width: 72rem; margin: 2rem auto; padding: 0 1rem; color: #222; }
table { border-collapse: collapse; margin: 0.6rem 0 1.2rem; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: left; vertical-align: top; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.holds, .yes { color: #176f2c; } .failed, .no { color: #b00020; font-weight: bold; }
.known { color: #9a6700; } .unresolved { color: #0a6c80; } .now-holds { color: #8250df; }
.pending, .not-judged { color: #666; }
section { border-top: 2px solid #eee; margin-top: 2rem; }
img { max-width: 100%; border: 1px solid #eee; margin: 0.3rem 0; }
code { background: #f4f4f4; padding: 0 0.2rem; }
"""


def _id(name: str) -> str:
    return "exp-" + re.sub(r"[^A-Za-z0-9_-]", "-", name)


def _png(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _cls(status: str) -> str:
    return status.replace(" ", "-")


def html_page(entries: list[Entry], sweeps: list[SweepEntry], title: str = "nrc report") -> str:
    """The whole report: the summary (each experiment a link to its section), then each
    experiment (description, claims, its metrics beside those of the experiments its claims
    refer to, its figures), then each sweep (its aggregated table and plots)."""
    esc = html.escape
    names = {e.name for e in entries}
    out = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{esc(title)}</title>",
           f"<style>{CSS}</style></head><body>", f"<h1>{esc(title)}</h1>"]  # fmt: skip
    claims = [c for e in entries for c in e.claims]
    out.append(
        f"<p>{len(claims)} claims over {len(entries)} experiments: "
        + ", ".join(f"{sum(c.status == s for c in claims)} {s}" for s in VERDICT if any(c.status == s for c in claims))
        + "</p>"
    )
    out.append(
        "<h2 id='summary'>Summary</h2><p>Each claim's confidence is its own (a one-sided bound over its seeds, "
        "trials or km), not the suite's as a whole.</p><table><tr><th>experiment</th><th>claim</th>"
        "<th>estimate</th><th>confidence</th><th>status</th></tr>"
    )
    for e in entries:
        for c in e.claims:
            known = f" title='{esc(c.known)}'" if c.known else ""
            out.append(
                f"<tr><td><a href='#{_id(e.name)}'>{esc(e.name)}</a></td><td>{esc(claim_text(c))}</td>"
                f"<td class='num'>{esc(fmt_number(c.estimate))}</td><td>{esc(c.sureness())}</td>"
                f"<td class='{_cls(c.status)}'{known}>{esc(c.status)}</td></tr>"
            )
        if not e.claims:
            out.append(
                f"<tr><td><a href='#{_id(e.name)}'>{esc(e.name)}</a></td><td>status = {esc(e.spec.expect_status)}</td>"
                f"<td>{esc(e.item.status)}</td><td>exact</td><td class='{'holds' if e.item.passed else 'failed'}'>"
                f"{'holds' if e.item.passed else 'failed'}</td></tr>"
            )
    out.append("</table>")
    out.append(_sections_html(entries))
    if sweeps:
        out.append(
            "<p>Sweeps: "
            + ", ".join(f"<a href='#sweep-{i}'>{esc(str(s.folder))}</a>" for i, s in enumerate(sweeps))
            + "</p>"
        )
    for e in entries:
        out.append(_experiment(e, entries, names))
    for i, s in enumerate(sweeps):
        out.append(_sweep_html(i, s))
    out.append("</body></html>")
    return "\n".join(out)


def _sections_html(entries: list[Entry]) -> str:
    """How sure the suite is, per chapter section: its claims by status, the interquartile
    mean of its experiments' normalised margins with its bootstrap interval, and a figure of
    each claim's estimate and confidence bound beside its threshold."""
    esc = html.escape
    order = STATUS_ORDER
    parts = [
        "<h2 id='sections'>How sure, per section</h2><p>Margins: how far each claim's estimate is on its side "
        "of its threshold, per unit of threshold, clipped to ±1; per experiment the median of its claims', per "
        "section their interquartile mean with a 95% bootstrap interval over the experiments.</p><table><tr>"
        "<th>section</th><th>experiments</th>"
        + "".join(f"<th>{s}</th>" for s in order)
        + "<th>IQM of margins</th></tr>"
    ]
    summary = sections([e.item for e in entries])
    for s in summary:
        interval = "" if s.low is None else f" [{s.low:+.2f}, {s.high:+.2f}]"
        iqm = "" if s.iqm is None else f"{s.iqm:+.2f}{interval}"
        cells = "".join(f"<td class='num'>{s.counts.get(k, 0)}</td>" for k in order)
        parts.append(f"<tr><td>{esc(s.name)}</td><td class='num'>{s.experiments}</td>{cells}<td>{esc(iqm)}</td></tr>")
    parts.append("</table>")
    for s in summary:
        rows = [
            (f"{e.name}: {c.metric}", c)
            for e in entries
            if (e.spec.section or "-") == s.name
            for c in e.claims
            if c.margin is not None
        ]
        if rows:
            fig = plots.claims_figure(rows, f"section {s.name}: estimates and their confidence bounds")
            buffer = io.BytesIO()
            fig.savefig(buffer, format="png", dpi=90)
            data = "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")
            parts.append(f"<figure><img src='{data}' alt='section {esc(s.name)}'></figure>")
    return "\n".join(parts)


def _experiment(e: Entry, entries: list[Entry], names: set[str]) -> str:
    esc = html.escape
    spec = e.spec
    seeds = e.item.seeds if isinstance(e.item, Experiment) else [spec.seed]
    parts = [f"<section id='{_id(e.name)}'><h2>{esc(e.name)}</h2>"]
    parts.append(f"<p><code>{esc(spec.method.kind)}</code> on <code>{esc(spec.plant.kind)}</code>, "
                 f"seed{'s' if len(seeds) > 1 else ''} {esc(', '.join(map(str, seeds)))}; status {esc(e.item.status)}. "
                 f"<a href='#summary'>back to the summary</a></p>")  # fmt: skip
    if spec.description:
        parts.append(f"<p>{esc(spec.description)}</p>")
    parts.append(_setup_html(e, entries))
    if e.claims:
        parts.append("<table><tr><th>claim</th><th>estimate</th><th>confidence</th><th>status</th><th>note</th></tr>")
        for c in e.claims:
            parts.append(
                f"<tr><td>{esc(claim_text(c))}</td><td class='num'>{esc(fmt_number(c.estimate))}</td>"
                f"<td>{esc(c.sureness())}</td>"
                f"<td class='{_cls(c.status)}'>{esc(c.status)}</td><td>{esc(c.known or '')}</td></tr>"
            )
        parts.append("</table>")
    refs = [r.of for _, r in spec.refs() if r.of and r.of != e.name and r.of in names]
    baselines = [x for x in entries if x.name in dict.fromkeys(refs)]
    cols = [e, *baselines]
    metrics = list(_metrics(e.item))
    heads = "".join(f"<th>{'' if x is e else 'baseline '}<a href='#{_id(x.name)}'>{esc(x.name)}</a></th>" for x in cols)
    parts.append(f"<table><tr><th>metric</th>{heads}</tr>")
    for m in metrics:
        parts.append(
            f"<tr><td>{esc(m)}</td>" + "".join(f"<td class='num'>{esc(_value(x.item, m))}</td>" for x in cols) + "</tr>"
        )
    parts.append("</table>")
    pngs = sorted(e.folders[0].glob("*.png"))
    if pngs:
        note = f" (seed {seeds[0]})" if len(seeds) > 1 else ""
        for p in pngs:
            parts.append(
                f"<figure><img src='{_png(p)}' alt='{esc(p.stem)}{note}'>"
                f"<figcaption>{esc(p.stem)}{note}</figcaption></figure>"
            )
    parts.append("</section>")
    return "\n".join(parts)


def _setup_html(e: Entry, entries: list[Entry]) -> str:
    """What the experiment ran as: its set-up digest and budget as run, how and where its first
    run was made (provenance.json), and how it differs from the other set-ups of its name."""
    esc = html.escape
    spec = e.spec
    first = e.item.runs[0] if isinstance(e.item, Experiment) else e.item
    made = first.provenance
    lines = [
        f"set-up <code>{esc(e.item.digest[:12])}</code>; budget as run: budget.trials = "
        f"{esc(str(spec.budget.trials))}, evaluate.n_targets = {esc(str(spec.evaluate.n_targets))}"
        + (" (quick)" if e.item.quick else "")
    ]
    if made.get("command"):
        lines.append(f"made by <code>{esc(str(made['command']))}</code>")
    if made:
        commit = made.get("commit")
        where = f"nrc {made.get('nrc', '?')}" + (f" at {str(commit)[:12]}" if commit else "")
        where += " (with local changes)" if made.get("dirty") else ""
        lines.append(f"{esc(where)} on {esc(str(made.get('host', '?')))}, {esc(str(made.get('started', '?')))}"
                     f" to {esc(str(made.get('ended', '?')))}")  # fmt: skip
    for other in entries:
        if other is not e and other.spec.name == spec.name:
            diff = setup_differences(other.spec, spec)
            lines.append(
                f"differs from <a href='#{_id(other.name)}'>{esc(other.name)}</a> in: "
                + "; ".join(f"<code>{esc(d)}</code>" for d in diff)
            )
    return "<p>" + "<br>".join(lines) + "</p>"


def _metrics(item) -> dict[str, None]:
    if isinstance(item, Experiment):
        return dict.fromkeys(item.aggregate())
    return dict.fromkeys(item.metrics)


def _value(item, m: str) -> str:
    if isinstance(item, Experiment):
        a = item.aggregate().get(m)
        return (
            "-"
            if a is None
            else f"{fmt_number(a['mean'])} ± {fmt_number(a['std'])} [{fmt_number(a['min'])}, {fmt_number(a['max'])}]"
        )
    return fmt_number(item.metrics.get(m))


def _sweep_html(i: int, s: SweepEntry) -> str:
    esc = html.escape
    keys = [a["key"] for a in s.ident.get("grid", [])]
    parts = [f"<section id='sweep-{i}'><h2>Sweep {esc(str(s.folder))}</h2>",
             f"<p>{esc(s.ident.get('spec', {}).get('name', ''))}: {len(s.rows)} points x "
             f"{len(s.ident.get('seeds', []))} seeds. <a href='#summary'>back to the summary</a></p>",
             "<table><tr>" + "".join(f"<th>{esc(k)}</th>" for k in keys) + "<th>seeds ok</th>"
             + "".join(f"<th>{esc(m)} mean [min, max]</th>" for m in s.metrics) + "</tr>"]  # fmt: skip
    for r in s.rows:
        cells = (
            "".join(f"<td class='num'>{esc(str(r.get(k)))}</td>" for k in keys)
            + f"<td>{r['seeds_ok']}/{r['seeds']}</td>"
        )
        for m in s.metrics:
            mean, lo, hi = r[f"{m}_mean"], r[f"{m}_min"], r[f"{m}_max"]
            shown = "-" if math.isnan(mean) else f"{fmt_number(mean)} [{fmt_number(lo)}, {fmt_number(hi)}]"
            cells += f"<td class='num'>{esc(shown)}</td>"
        parts.append(f"<tr>{cells}</tr>")
    parts.append("</table>")
    for p in s.pngs:
        parts.append(
            f"<figure><img src='{_png(p)}' alt='{esc(p.stem)}'><figcaption>{esc(p.stem)}</figcaption></figure>"
        )
    parts.append("</section>")
    return "\n".join(parts)
