"""Results as something to read or to pipe: rich tables, JSON, JSON lines, CSV.

Nothing here prints; ``cli.py`` does. The JSON shape of a run is ``RunResult.summary()``
(documented in the README) and stays stable.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from rich.console import Console, Group
from rich.table import Table
from rich.text import Text

from nrc_cli.jsonable import jsonable

if TYPE_CHECKING:  # a listing's table needs neither the runs nor the registries behind them
    from nrc_cli.results import Experiment, RunResult


class _Stdout(Console):
    """stdout's console: a closed pipe is left to the command line (rich would exit 1)."""

    def on_broken_pipe(self) -> None:
        raise BrokenPipeError


def stdout_console() -> Console:
    """The console the command line prints its tables on: off a terminal as wide as ``COLUMNS``
    says (a positive number), else 160 columns."""
    console = _Stdout(soft_wrap=False)
    if not console.is_terminal:
        console.width = columns()
    return console


def columns(default: int = 160) -> int:
    """The width ``COLUMNS`` asks for off a terminal (at least 20), or ``default``."""
    text = os.environ.get("COLUMNS", "").strip()
    return max(20, int(text)) if text.isdigit() and int(text) > 0 else default


def fmt_number(v: float | None) -> str:
    """Numbers for people: 4 significant digits, integers as integers."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if float(v).is_integer() and abs(v) < 1e15:
        return f"{int(v):d}"
    return f"{v:.4g}"


# -- generic rows (listings, validate) -----------------------------------------------------------
def rows_as_text(rows: Sequence[dict[str, Any]], fmt: str) -> str:
    """Rows of plain values as JSON (a list), JSON lines, or CSV (columns from the first row)."""
    if fmt == "json":
        return json.dumps(jsonable(list(rows)), indent=2) + "\n"
    if fmt == "jsonl":
        return "".join(json.dumps(jsonable(r)) + "\n" for r in rows)
    if fmt == "csv":
        buf = io.StringIO()
        columns = list(dict.fromkeys(k for r in rows for k in r))
        writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (";".join(map(str, v)) if isinstance(v, (list, tuple)) else v) for k, v in r.items()})
        return buf.getvalue()
    raise ValueError(f"unknown format {fmt!r}")


def rows_as_table(rows: Sequence[dict[str, Any]], title: str | None = None) -> Table:
    table = Table(title=title, title_justify="left", show_lines=False)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    for c in columns:
        table.add_column(c, overflow="fold")
    for r in rows:
        table.add_row(
            *(
                ", ".join(map(str, v)) if isinstance(v, (list, tuple)) else str(v)
                for v in (r.get(c, "") for c in columns)
            )
        )
    return table


# -- runs ----------------------------------------------------------------------------------------
def runs_as_text(results: Sequence[RunResult], fmt: str) -> str:
    """``json``: a list of run summaries; ``jsonl``: one per line; ``csv``: one row per run with a
    column per metric (the union over the runs)."""
    summaries = [r.summary() for r in results]
    if fmt in ("json", "jsonl"):
        return rows_as_text(summaries, fmt)
    rows = []
    for s in summaries:
        row = {k: s[k] for k in ("name", "digest", "method", "plant", "seed", "status", "passed", "wall_s", "run_dir")}
        row["claims_passed"] = sum(c["passed"] is True for c in s["claims"])
        row["claims"] = len(s["claims"])
        row.update(s["metrics"])
        rows.append(row)
    return rows_as_text(rows, "csv")


def _header(item: RunResult | Experiment, seeds: str) -> Text:
    """An experiment's first line: name, method on plant, seed(s), time, and its verdict."""
    s = item.spec
    status = {True: Text("PASS", style="bold green"), None: Text("PENDING", style="bold yellow")}.get(
        item.passed, Text("FAIL", style="bold red")
    )
    if item.quick:
        status = Text.assemble(status, (" (quick: claims shown, not judged)", "dim"))
    setup = f", set-up {item.digest[:8]}" if item.digest else ""
    where = f"{s.method.kind} on {s.plant.kind}, {seeds}{setup}, {item.wall_s:.2f} s"
    return Text.assemble((f"{s.name}", "bold"), "  ", (where, "dim"), "  ", status)


def run_table(result: RunResult) -> Group:
    """One run: each metric with its value and, where the spec claims something, the claim."""
    s = result.spec
    header = _header(result, f"seed {s.seed}")
    table = Table()
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("claim")
    table.add_column("confidence")
    table.add_column("", justify="center")
    claims: dict[str, list] = {}
    for c in result.claims:
        claims.setdefault(c.metric, []).append(c)
    for name, value in result.metrics.items():
        cs = claims.get(name, [])
        mark = "" if not cs else _mark(cs)
        table.add_row(name, fmt_number(value), Text("  and  ".join(map(str, cs))), _sureness(cs), mark)
    for name, cs in claims.items():
        if name not in result.metrics:
            table.add_row(name, "-", "  and  ".join(map(str, cs)), "", "[red]FAILED[/]")
    for name, value in result.timings.items():
        table.add_row(
            Text(name, style="dim"),
            Text(fmt_number(value), style="dim"),
            Text("timing, not a metric", style="dim"),
            "",
            "",
        )
    if result.status != "ok":
        colour, note = ("green", " (as the spec expects)") if result.status == s.expect_status else ("red", "")
        table.caption = f"[{colour}]{result.status}: {result.error}{note}[/]"
    return Group(header, table)


def seeds_table(exp: Experiment) -> Group:
    """A multi-seed experiment: each metric as mean +- std and [min, max] over the seeds, with
    its claims judged over them."""
    s = exp.spec
    header = _header(exp, f"seeds {seed_text(exp.seeds)}")
    table = Table()
    columns = (("metric", "left"), ("mean ± std", "right"), ("[min, max]", "right"), ("claim", "left"))
    for col, just in (*columns, ("confidence", "left")):
        table.add_column(Text(col), justify=just)
    table.add_column("", justify="center")
    claims: dict[str, list] = {}
    for c in exp.claims:
        claims.setdefault(c.metric, []).append(c)
    agg = exp.aggregate()
    for name, a in agg.items():
        cs = claims.get(name, [])
        table.add_row(
            name,
            f"{fmt_number(a['mean'])} ± {fmt_number(a['std'])}",
            Text(f"[{fmt_number(a['min'])}, {fmt_number(a['max'])}]"),
            Text("  and  ".join(f"{c}, estimate {fmt_number(c.estimate)}" for c in cs)),
            _sureness(cs),
            _mark(cs) if cs else "",
        )
    for name, cs in claims.items():
        if name not in agg:
            table.add_row(name, "-", "-", "  and  ".join(map(str, cs)), "", "[red]FAILED[/]")
    odd = [r for r in exp.runs if r.status != s.expect_status]
    if odd:
        table.caption = "[red]" + "; ".join(f"seed {r.spec.seed}: {r.status}: {r.error}" for r in odd) + "[/]"
    return Group(header, table)


def seed_text(seeds: Sequence[int]) -> str:
    """1..5 for a run of consecutive seeds, else the list."""
    seeds = list(seeds)
    if len(seeds) > 2 and seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}..{seeds[-1]}"
    return ", ".join(map(str, seeds))


#: How each claim status shows in a table (results.STATUSES).
STATUS_STYLE = {
    "holds": "[green]ok[/]",
    "unresolved": "[cyan]unresolved[/]",
    "failed": "[red]FAILED[/]",
    "known": "[yellow]known[/]",
    "now holds": "[magenta]now holds[/]",
    "pending": "[yellow]pending[/]",
    "not judged": "[dim]not judged[/]",
}


def _sureness(claims: Sequence) -> Text:
    """How sure each of a metric's claims is (``Claim.sureness``), one per line."""
    return Text("\n".join(c.sureness() for c in claims))


def _mark(claims: Sequence) -> str:
    """The worst status of a metric's claims, styled."""
    order = ("failed", "now holds", "known", "unresolved", "pending", "not judged", "holds")
    return STATUS_STYLE[min((c.status for c in claims), key=order.index)]


def run_outcome(result: RunResult) -> str:
    """The run as one styled word: pass, fail, pending, or how it ended (diverged, ...)."""
    if result.passed:
        return "[green]pass[/]" + (" [dim](quick)[/]" if result.quick else "")
    if result.passed is None:
        return "[yellow]pending[/]"
    return f"[red]{result.status if result.status != result.spec.expect_status else 'fail'}[/]"


def claims_table(results: Sequence[RunResult]) -> Table:
    """The suite's verdict, one line per claim: experiment, claim, estimate, how sure it is (its
    one-sided bound at its confidence over its seeds, trials or km; an unresolved claim's seeds
    needed), status, time (a run that claims nothing but its outcome has one line for that).
    The confidence is each claim's own, not the suite's as a whole."""
    table = Table(title="claims", title_justify="left")
    for col in ("experiment", "claim", "estimate", "confidence", "status", "wall (s)"):
        table.add_column(col, justify="right" if col in ("estimate", "wall (s)") else "left", overflow="fold")
    for r in results:
        rows = [(str(c), fmt_number(c.estimate), c.sureness(), STATUS_STYLE[c.status]) for c in r.claims]
        if r.status != "ok" or r.spec.expect_status != "ok" or not rows:
            expected = r.status == r.spec.expect_status or (r.quick and r.status == "ok")
            outcome = f"status = {r.spec.expect_status}"
            exact = "exact: every seed" if expected and not r.quick else ""
            rows.insert(0, (outcome, r.status, exact, "[green]ok[/]" if expected else f"[red]{r.status}[/]"))
        for i, (claim, estimate, sure, status) in enumerate(rows):
            table.add_row(
                str(r.spec.name) if i == 0 else "",
                Text(claim),
                estimate,
                Text(sure),
                status,
                f"{r.wall_s:.2f}" if i == 0 else "",
            )
    return table


def sections_table(results: Sequence[RunResult]) -> Table:
    """How sure the suite is, a line per chapter section: its claims by status, and the
    interquartile mean of its experiments' normalised margins (how far on their side of their
    thresholds, per unit of threshold, clipped to ±1) with its 95% bootstrap interval over the
    experiments. Each claim's confidence is its own: twenty claims that hold at 95% may hold one
    by luck."""
    from nrc_cli.results import sections

    table = Table(title="how sure, per section", title_justify="left")
    for col in ("section", "experiments", *STATUS_ORDER, "IQM of margins [95%]"):
        table.add_column(col, justify="left" if col == "section" else "right")
    for s in sections(list(results)):
        interval = "" if s.low is None else f" [{s.low:+.2f}, {s.high:+.2f}]"
        table.add_row(
            s.name,
            str(s.experiments),
            *(str(s.counts.get(k, 0)) for k in STATUS_ORDER),
            "" if s.iqm is None else f"{s.iqm:+.2f}{interval}",
        )
    return table


#: The statuses a section's line counts, in its columns' order.
STATUS_ORDER = ("holds", "unresolved", "failed", "known", "now holds")


def suite_table(results: Sequence[RunResult]) -> Table:
    """One line per run: what held and what did not."""
    table = Table(title="summary", title_justify="left")
    for col in ("experiment", "set-up", "method", "plant", "seed", "claims", "status", "wall (s)"):
        table.add_column(col, justify="right" if col in ("seed", "claims", "wall (s)") else "left")
    from nrc_cli.results import Experiment

    for r in results:
        held = sum(c.status in ("holds", "now holds") for c in r.claims)
        failed = [
            f"{c} (estimate {fmt_number(c.estimate)}, {c.status})"
            for c in r.claims
            if c.status in ("failed", "known", "now holds", "unresolved")
        ]
        status = run_outcome(r)
        if failed:
            status += "\n[dim]" + "\n".join(failed) + "[/]"
        table.add_row(
            str(r.spec.name),
            r.digest[:8],
            r.spec.method.kind,
            r.spec.plant.kind,
            seed_text(r.seeds) if isinstance(r, Experiment) else str(r.spec.seed),
            f"{held}/{len(r.claims)}",
            status,
            f"{r.wall_s:.2f}",
        )
    return table


def metrics_table(results: Sequence[RunResult | Experiment], metrics: Sequence[str]) -> Table:
    """``nrc run -m``: a line per experiment, each metric named (over several seeds, its mean ±
    std); blank where the experiment's method does not report it."""
    from nrc_cli.results import Experiment

    table = Table(title="metrics (over several seeds: mean ± std)", title_justify="left")
    for col in ("experiment", "method", "seed", *metrics):
        table.add_column(col, justify="left" if col in ("experiment", "method") else "right")
    for r in results:
        if isinstance(r, Experiment):
            agg = r.aggregate()
            cells = [f"{fmt_number(agg[m]['mean'])} ± {fmt_number(agg[m]['std'])}" if m in agg else "" for m in metrics]
        else:
            cells = [fmt_number(r.metrics[m]) if m in r.metrics else "" for m in metrics]
        seeds = seed_text(r.seeds) if isinstance(r, Experiment) else str(r.spec.seed)
        table.add_row(str(r.spec.name), r.spec.method.kind, seeds, *cells)
    return table


def compare_table(rows: Sequence[dict[str, Any]], title: str) -> Table:
    """``nrc compare``: each metric on both sides, and how far apart."""
    table = Table(title=Text(title), title_justify="left")
    for col in ("experiment", "seed", "metric", "A", "B", "difference", "status"):
        table.add_column(col, justify="right" if col in ("seed", "A", "B", "difference") else "left")
    style = {"equal": "green", "within": "yellow", "changed": "red", "only in A": "red", "only in B": "red"}
    for r in rows:
        diff = "" if r["abs_diff"] is None else f"{fmt_number(r['abs_diff'])} ({fmt_number(100 * r['rel_diff'])}%)"
        table.add_row(
            r["experiment"],
            "-" if r["seed"] is None else str(r["seed"]),
            r["metric"],
            fmt_number(r["a"]) if r["a"] is not None else "-",
            fmt_number(r["b"]) if r["b"] is not None else "-",
            diff,
            Text(r["status"], style=style[r["status"]]),
        )
    return table


def verdicts_table(rows: Sequence[Any], title: str) -> Table:
    """``nrc compare``: claims whose verdict differs between the two sides (or every claim), with
    the mean paired difference B - A of the claim's metric over the seeds both ran and its 95%
    t-interval."""
    table = Table(title=Text(title), title_justify="left")
    for col in ("experiment", "claim", "A", "B", "B - A over the same seeds [95%]"):
        table.add_column(col, justify="left", overflow="fold")
    for r in rows:
        if r.diff is None:
            paired = ""
        elif r.low is None:
            paired = f"{fmt_number(r.diff)} (1 seed)"
        else:
            paired = f"{fmt_number(r.diff)} [{fmt_number(r.low)}, {fmt_number(r.high)}] ({r.seeds} seeds)"
        table.add_row(r.experiment, Text(r.claim), r.a or "-", r.b or "-", paired)
    return table


def sweep_table(sweep, rows: Sequence[dict[str, Any]], metrics: Sequence[str]) -> Table:
    """``nrc sweep``: a line per grid point, each metric over its seeds as mean ± std [min, max]
    and the 95% interval of its mean (on the metric's scale: geometric for a positive quantity,
    logit for a rate)."""
    table = Table(title=Text(f"{sweep.base.name}: {len(rows)} points x {len(sweep.seeds)} seeds"), title_justify="left")
    for a in sweep.axes:
        table.add_column(a.key, justify="right")
    table.add_column("seeds ok", justify="right")
    for m in metrics:
        table.add_column(Text(f"{m}\nmean ± std [min, max]"), justify="right")
        table.add_column(Text(f"{m}\n95% interval"), justify="right")
    for r in rows:
        cells = [str(r[a.key]) for a in sweep.axes] + [f"{r['seeds_ok']}/{r['seeds']}"]
        for m in metrics:
            mean, std, lo, hi = (r[f"{m}_{k}"] for k in ("mean", "std", "min", "max"))
            cells.append(Text(f"{fmt_number(mean)} ± {fmt_number(std)} [{fmt_number(lo)}, {fmt_number(hi)}]"))
            low, high = r.get(f"{m}_low", math.nan), r.get(f"{m}_high", math.nan)
            cells.append(Text("" if math.isnan(low) else f"[{fmt_number(low)}, {fmt_number(high)}]"))
        table.add_row(*cells)
    return table
