"""The ``nrc`` command line: the only module that prints or exits.

stdout carries results only (tables, or json/jsonl/csv with ``--format``); progress, notes and
errors go to stderr. Exit codes: 0 every claim held, 1 a claim failed or a run diverged,
2 bad spec or usage.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.text import Text

from nrc_cli import __version__, artifacts, report, runner
from nrc_cli.errors import NrcError, SpecError, UsageError, did_you_mean
from nrc_cli.methods import METHODS
from nrc_cli.plants import PLANTS
from nrc_cli.results import check_claims
from nrc_cli.spec import ExperimentSpec, Suite, load, reference_problems

app = typer.Typer(
    name="nrc",
    help="Run, measure and compare the classic neural robot controllers (Kröse & van der Smagt, ch. 8).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


class Format(StrEnum):
    table = "table"
    json = "json"
    jsonl = "jsonl"
    csv = "csv"


FormatOpt = Annotated[Format, typer.Option("--format", "-f", help="Output format on stdout.")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks instead of one-line errors.")]


def _out() -> Console:
    console = Console(soft_wrap=False)
    if not console.is_terminal:
        console.width = 160
    return console


def _err() -> Console:
    return Console(stderr=True)


def _say(message: str, style: str | None = None) -> None:
    """One line on stderr, never wrapped, never read as markup."""
    _err().print(Text(message, style=style or ""), soft_wrap=True, highlight=False)


def _fail(exc: NrcError, debug: bool) -> typer.Exit:
    if debug:
        raise exc
    for line in str(exc).splitlines() or [type(exc).__name__]:
        _say(line, "red")
    return typer.Exit(exc.exit_code)


def _emit(text_or_table, fmt: Format) -> None:
    if fmt is Format.table:
        _out().print(text_or_table)
    else:
        sys.stdout.write(text_or_table)
        sys.stdout.flush()


def _load_all(
    paths: list[Path], sets: list[str], seed: int | None, only: list[str] | None = None
) -> list[tuple[str, ExperimentSpec]]:
    """Every experiment of every file (``sets`` applied to those named in ``only``, if given);
    every problem in every file is reported before exiting."""
    specs, problems = [], []
    for path in paths:
        try:
            specs.extend(load(path, sets, seed, only or None))
        except NrcError as exc:
            problems.extend(str(exc).splitlines())
    if problems:
        raise SpecError(problems)
    return specs


@app.command()
def run(
    paths: Annotated[list[Path], typer.Argument(help="Experiment or suite YAML files.", show_default=False)],
    only: Annotated[
        list[str] | None, typer.Option("--only", help="Run only the experiments of this name (repeatable).")
    ] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            help="Override a spec value: a.b.c=value (YAML); repeatable. With --only, only in the experiments named.",
        ),
    ] = None,
    seed: Annotated[
        int | None, typer.Option("--seed", help="Seed for every experiment (overrides the spec's).", min=0)
    ] = None,
    quick: Annotated[
        bool, typer.Option("--quick", help="Use each method's quick budget (seconds): a smoke run.")
    ] = False,
    out: Annotated[Path, typer.Option("--out", help="Folder for run folders.")] = Path("runs"),
    no_save: Annotated[bool, typer.Option("--no-save", help="Do not write run folders.")] = False,
    fmt: FormatOpt = Format.table,
    debug: DebugOpt = False,
) -> None:
    """Run experiments and check their claims (exit 0: all held; 1: a claim failed or a run diverged)."""
    try:
        specs = _load_all(paths, set_ or [], seed, only)
        specs = _select(specs, only or [])
        if problems := reference_problems(specs):
            raise SpecError(problems)
        results = []
        command = shlex.join(["nrc", "run", *map(str, paths), *_flags(only, set_, seed, quick, out, no_save, fmt)])
        for _source, spec in specs:
            if spec.seed is None:
                spec = runner.resolve(spec, quick=quick)
                _say(f"{spec.name}: no seed given; drew seed {spec.seed} (recorded in the run folder)")
            result = _run_with_progress(spec, quick)
            if result.status != "ok":
                expected = result.status == spec.expect_status
                _say(f"{spec.name}: {result.status}: {result.error}" + (" (expected)" * expected), "red")
            if not no_save:
                folder = artifacts.write_run(result, out, command)
                _say(f"{spec.name}: saved {folder}")
            results.append(result)
        _resolve_references(results)
    except NrcError as exc:
        raise _fail(exc, debug) from None
    except OSError as exc:
        if debug:
            raise
        _say(f"error: {exc}", "red")
        raise typer.Exit(2) from None
    except Exception as exc:  # a bug in nrc: say so in one line, keep the traceback for --debug
        if debug:
            raise
        _say(f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", "red")
        raise typer.Exit(1) from None
    if fmt is Format.table:
        console = _out()
        for r in results:
            console.print(report.run_table(r))
            console.print()
        if len(results) > 1:
            console.print(report.suite_table(results))
    else:
        _emit(report.runs_as_text(results, fmt.value), fmt)
    raise typer.Exit(0 if all(r.passed for r in results) else 1)


def _flags(only, set_, seed, quick, out, no_save, fmt) -> list[str]:
    flags = [f"--only={o}" for o in only or []] + [f"--set={s}" for s in set_ or []]
    flags += [f"--seed={seed}"] if seed is not None else []
    flags += ["--quick"] if quick else []
    flags += [f"--out={out}"] if str(out) != "runs" else []
    flags += ["--no-save"] if no_save else []
    flags += [f"--format={fmt.value}"] if fmt is not Format.table else []
    return flags


def _select(specs: list[tuple[str, ExperimentSpec]], only: list[str]) -> list[tuple[str, ExperimentSpec]]:
    """The experiments named by --only, and the ones their claims refer to."""
    if not only:
        return specs
    by_name = {s.name: s for _, s in specs}
    missing = [o for o in only if o not in by_name]
    if missing:
        raise UsageError(
            "\n".join(f"--only {m!r}: no experiment of that name{did_you_mean(m, by_name)}" for m in missing)
        )
    wanted, todo = set(only), list(only)
    while todo:
        for _, ref in by_name[todo.pop()].refs():
            if ref.of in by_name and ref.of not in wanted:
                wanted.add(ref.of)
                todo.append(ref.of)
                _say(f"also running {ref.of} (a claim refers to it)")
    return [(src, s) for src, s in specs if s.name in wanted]


def _resolve_references(results: list) -> None:
    """Check claims that compare with other runs, now that every run has been measured, and
    bring the saved result.json files up to date."""
    others = {r.spec.name: r.metrics for r in results}
    for r in results:
        if r.spec.refs():
            r.claims = check_claims(r.spec, r.metrics, others)
            if r.run_dir:
                artifacts.update_result(r)


def _run_with_progress(spec: ExperimentSpec, quick: bool):
    err = _err()
    columns = (
        SpinnerColumn(),
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=err, transient=True, disable=not err.is_terminal) as bar:
        task = bar.add_task(f"{spec.name} ({spec.method.kind})", total=None)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        return runner.run(spec, quick=quick, progress=progress)


@app.command()
def validate(
    paths: Annotated[list[Path], typer.Argument(help="Experiment or suite YAML files.", show_default=False)],
    set_: Annotated[list[str] | None, typer.Option("--set", help="Override a spec value: a.b.c=value (YAML).")] = None,
    fmt: FormatOpt = Format.table,
    debug: DebugOpt = False,
) -> None:
    """Check specs without running them (exit 0: valid; 2: a problem, one line each on stderr)."""
    try:
        specs = _load_all(paths, set_ or [], None)
    except NrcError as exc:
        raise _fail(exc, debug) from None
    rows = [
        {
            "source": src,
            "name": s.name,
            "method": s.method.kind,
            "plant": s.plant.kind,
            "claims": len(s.expect),
            "valid": True,
        }
        for src, s in specs
    ]
    _emit(report.rows_as_table(rows, "valid") if fmt is Format.table else report.rows_as_text(rows, fmt.value), fmt)


@app.command("list-methods")
def list_methods(fmt: FormatOpt = Format.table) -> None:
    """The registered methods, the plants each works on, and their references."""
    rows = [
        {"name": e.name, "plants": list(e.plants), "learns": e.learns, "summary": e.summary, "reference": e.reference}
        for e in METHODS
    ]
    _emit(report.rows_as_table(rows, "methods") if fmt is Format.table else report.rows_as_text(rows, fmt.value), fmt)


@app.command("list-plants")
def list_plants(fmt: FormatOpt = Format.table) -> None:
    """The registered plants and the methods that work on each."""
    rows = [
        {
            "name": p.name,
            "summary": p.summary,
            "methods": [m.name for m in METHODS if p.name in m.plants],
            "reference": p.reference,
        }
        for p in PLANTS
    ]
    _emit(report.rows_as_table(rows, "plants") if fmt is Format.table else report.rows_as_text(rows, fmt.value), fmt)


@app.command()
def schema(
    suite: Annotated[bool, typer.Option("--suite", help="The schema of a suite file instead of a spec.")] = False,
) -> None:
    """Print the JSON Schema of an experiment spec (or a suite), for YAML editors."""
    model = Suite if suite else ExperimentSpec
    sys.stdout.write(json.dumps(model.model_json_schema(), indent=2) + "\n")


@app.callback(invoke_without_command=True)
def _main(
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
) -> None:
    if version:
        typer.echo(f"nrc {__version__}")
        raise typer.Exit(0)


def main() -> None:
    """Console-script entry point: a closed pipe (``nrc ... | head``) ends quietly."""
    try:
        app()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        sys.exit(1)
