"""The ``nrc`` command line: the only module that prints or exits.

stdout carries results only (tables, or json/jsonl/csv with ``--format``); progress, notes and
errors go to stderr. Exit codes: 0 every claim held, 1 a claim failed or a run diverged,
2 bad spec or usage.
"""

from __future__ import annotations

import functools
import io
import json
import os
import re
import shlex
import signal
import sys
import threading
import time
from collections.abc import Callable
from contextlib import ExitStack, contextmanager, redirect_stdout
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from nrc_cli import __version__
from nrc_cli.errors import NrcError, SpecError, UsageError, did_you_mean

if TYPE_CHECKING:
    from rich.console import Console

    from nrc_cli.spec import ExperimentSpec


app = typer.Typer(
    name="nrc",
    help="Run, measure and compare the classic neural robot controllers (Kröse & van der Smagt, ch. 8).",
    add_completion=True,  # nrc --install-completion (bash, zsh, fish, PowerShell)
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: rendering it with rich costs more than importing typer
)


class Format(StrEnum):
    table = "table"
    json = "json"
    jsonl = "jsonl"
    csv = "csv"


FormatOpt = Annotated[Format, typer.Option("--format", "-f", help="Output format on stdout.")]


class Engine(StrEnum):
    local = "local"
    dask = "dask"


EngineOpt = Annotated[Engine, typer.Option("--engine", help="Where runs execute.")]
AddressOpt = Annotated[
    str | None,
    typer.Option(
        "--address",
        help="The Dask scheduler (tcp://HOST:8786); default DASK_SCHEDULER_ADDRESS, else a LocalCluster.",
    ),
]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks instead of one-line errors.")]


class Tracker(StrEnum):
    mlflow = "mlflow"


TrackOpt = Annotated[
    Tracker | None,
    typer.Option("--track", help="Also log each saved run to this tracker (the mlflow extra), as nrc export does."),
]
TrackingUriOpt = Annotated[
    str | None,
    typer.Option("--tracking-uri", help="Where MLflow keeps runs; default MLFLOW_TRACKING_URI, else ./mlruns."),
]
ExperimentOpt = Annotated[str, typer.Option("--experiment", help="The MLflow experiment the runs go to.")]


def _track(folders: list[Path], tracking_uri: str | None, experiment: str) -> None:
    """Log saved run or sweep folders to MLflow and say what was logged."""
    from nrc_cli import tracking

    logged = tracking.export(folders, tracking_uri, experiment)
    new = sum(e.new for e in logged)
    _say(f"mlflow: {new} run(s) logged, {len(logged) - new} there already (experiment {experiment!r})")


def _out() -> Console:
    """stdout's console (rich is imported by the commands that print, not by ``nrc --help``)."""
    from nrc_cli.tables import stdout_console

    return stdout_console()


def _err() -> Console:
    from rich.console import Console

    return Console(stderr=True)


#: The console of a progress bar on the screen, while one is: lines go above it, not through it.
_LIVE: list[Console] = []


def _say(message: str, style: str | None = None) -> None:
    """One line on stderr, never wrapped, never read as markup."""
    from rich.text import Text

    (_LIVE[-1] if _LIVE else _err()).print(Text(message, style=style or ""), soft_wrap=True, highlight=False)


@contextmanager
def _overall(total: int, on: bool):
    """On a terminal, a bar of the runs finished out of ``total`` (when they run on a pool, each
    without a bar of its own); yields a function to call as each finishes."""
    err = _err()
    if not (on and err.is_terminal):
        yield lambda: None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    columns = (SpinnerColumn(), TextColumn("runs"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=err, transient=True) as bar:
        task = bar.add_task("runs", total=total)
        _LIVE.append(bar.console)
        try:
            yield lambda: bar.advance(task)
        finally:
            _LIVE.pop()


def _fail(exc: NrcError, debug: bool) -> typer.Exit:
    if debug:
        raise exc
    for line in str(exc).splitlines() or [type(exc).__name__]:
        _say(line, "red")
    return typer.Exit(exc.exit_code)


def _emit(text_or_table, fmt: Format) -> None:
    if fmt is Format.table:
        _write_out(lambda: _out().print(text_or_table))
    else:
        _write_out(lambda: sys.stdout.write(text_or_table))


@contextmanager
def _guard(debug: bool):
    """What every command does with what goes wrong: a one-line error and the right exit code,
    a traceback only with --debug. A closed pipe (``nrc ... | head``) ends quietly with the status
    of a tool stopped by SIGPIPE."""
    try:
        yield
    except (typer.Exit, typer.Abort, KeyboardInterrupt):
        raise
    except BrokenPipeError:
        raise _closed_pipe() from None
    except NrcError as exc:
        raise _fail(exc, debug) from None
    except OSError as exc:
        if debug:
            raise
        _say(f"error: {_os_problem(exc)}", "red")
        raise typer.Exit(2) from None
    except MemoryError:
        if debug:
            raise
        _say("error: out of memory (lower the budget or evaluate.n_targets, or pass --max-memory)", "red")
        raise typer.Exit(2) from None
    except Exception as exc:  # a bug in nrc: say so in one line, keep the traceback for --debug
        if debug:
            raise
        _say(f"internal error: {type(exc).__name__}: {exc} (rerun with --debug for the traceback)", "red")
        raise typer.Exit(1) from None


class _Signalled(BaseException):
    """SIGTERM (or Ctrl-C) arrived while runs were under way: not an error of nrc's, so not an
    Exception that :func:`_guard` would report as one."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


@contextmanager
def _stops_cleanly(progress):
    """Ctrl-C and SIGTERM (a timeout, Slurm, ``docker stop``, a cancelled CI job) stop runs the
    same way: the exception unwinds through the engine, which ends its workers (and a Dask
    client's futures), and through every folder being written, which removes its temporary
    files; then one line says what had finished (``progress()``) and how to go on, and the
    command exits 128 + the signal's number (130, 143). A second signal while that cleaning
    goes on is ignored."""

    def handler(signum, frame):
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
        raise _Signalled(signum)

    old = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    except (_Signalled, KeyboardInterrupt) as exc:
        for sig in old:
            signal.signal(sig, signal.SIG_IGN)
        signum = exc.signum if isinstance(exc, _Signalled) else signal.SIGINT
        _say(f"stopped by {signal.Signals(signum).name}: {progress()}", "red")
        raise typer.Exit(128 + signum) from None
    finally:
        for sig, previous in old.items():
            signal.signal(sig, previous)


def _os_problem(exc: OSError) -> str:
    where = f"{exc.filename}: " if exc.filename else ""
    return f"{where}{exc.strerror or exc}"


def _closed_pipe() -> typer.Exit:
    """stdout's reader has gone: send the rest of stdout nowhere (so the flush at exit cannot
    fail again) and exit 128 + SIGPIPE, as a tool the signal stopped would."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, io.UnsupportedOperation):
        pass
    return typer.Exit(128 + signal.SIGPIPE)


@contextmanager
def _stdout_is_stderr():
    """While experiments run, whatever a library writes to stdout (LAPACK's XERBLA prints
    there, from C) goes to stderr: stdout carries results only."""
    sys.stdout.flush()
    try:
        fd = sys.stdout.fileno()
    except (OSError, ValueError, io.UnsupportedOperation):  # not a real file (a test's capture)
        with redirect_stdout(sys.stderr):
            yield
        return
    saved = os.dup(fd)
    try:
        os.dup2(sys.stderr.fileno(), fd)
        with redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, fd)
        os.close(saved)


def _write_out(write) -> None:
    """Write results to stdout; a full disk or a closed pipe is a one-line error."""
    try:
        write()
        sys.stdout.flush()
    except BrokenPipeError:
        raise _closed_pipe() from None
    except OSError as exc:
        _closed_pipe()  # the same: nothing more can be written there
        _say(f"error: cannot write the results to stdout: {exc.strerror or exc}", "red")
        raise typer.Exit(2) from None


def _parse_bytes(text: str) -> float:
    """'8GiB', '500 MB', '2e9' -> bytes."""
    units = {"": 1, "b": 1, "kb": 1e3, "mb": 1e6, "gb": 1e9, "tb": 1e12, "kib": 2**10, "mib": 2**20, "gib": 2**30}
    units |= {"k": 2**10, "m": 2**20, "g": 2**30, "tib": 2**40, "t": 2**40}
    m = re.fullmatch(r"\s*([0-9.]+(?:[eE][-+]?[0-9]+)?)\s*([A-Za-z]*)\s*", text)
    if not m or m.group(2).lower() not in units:
        raise typer.BadParameter(f"{text!r} is not a size such as 8GiB, 500MB or 2e9")
    value = float(m.group(1)) * units[m.group(2).lower()]
    if not value > 0:
        raise typer.BadParameter("must be above 0")
    return value


@app.command()
def run(
    paths: Annotated[
        list[Path] | None,
        typer.Argument(
            help="Experiment or suite YAML files; none: the chapter's suite bundled with nrc.", show_default=False
        ),
    ] = None,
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
    out: Annotated[str, typer.Option("--out", help="Folder for run folders.")] = "runs",
    no_save: Annotated[bool, typer.Option("--no-save", help="Do not write run folders.")] = False,
    resume: Annotated[
        Path | None,
        typer.Option(
            "--resume",
            help="Skip the runs whose finished run folders are in this suite output, with the same resolved spec; "
            "new runs are saved there too unless --out says otherwise.",
        ),
    ] = None,
    max_memory: Annotated[
        str | None,
        typer.Option(
            "--max-memory",
            help="Refuse a run estimated to need more memory than this (8GiB, 500MB); default the memory available.",
        ),
    ] = None,
    strict: Annotated[
        bool,
        typer.Option(
            "--strict",
            help="Also exit 1 when a claim is unresolved (its estimate holds, its confidence bound does not) "
            "or a claim marked known now holds (time to remove the mark).",
        ),
    ] = False,
    verbose: Annotated[
        bool, typer.Option("--verbose", "-v", help="For several experiments, each one's metric table too.")
    ] = False,
    metric: Annotated[
        list[str] | None,
        typer.Option(
            "--metric",
            "-m",
            help="Also a table of this metric for each experiment (repeatable): a method and its baselines "
            "side by side.",
        ),
    ] = None,
    jobs: Annotated[
        int | None,
        typer.Option(
            "--jobs", "-j", min=1, max=1024, help="Runs at once, each in its own process; default the machine's cores."
        ),
    ] = None,
    engine: EngineOpt = Engine.local,
    address: AddressOpt = None,
    track: TrackOpt = None,
    tracking_uri: TrackingUriOpt = None,
    experiment: ExperimentOpt = "nrc",
    fmt: FormatOpt = Format.table,
    debug: DebugOpt = False,
) -> None:
    """Run experiments and check their claims (exit 0: every claim held or is a known deviation;
    1: a claim failed or a run diverged; under --quick claims are shown, not judged). With no
    path, the chapter's suite that comes with nrc (its experiments.yaml; `nrc init DIR` copies it
    to edit)."""
    from nrc_cli import artifacts, engines, pipeline, tables
    from nrc_cli import results as results_
    from nrc_cli import spec as spec_

    results, unsaved = [], []
    with _guard(debug):
        if not paths:
            from nrc_cli import bundled

            paths = [bundled.suite_path()]
        if not out.strip():
            raise UsageError("--out: give a folder for the run folders (or --no-save)")
        if track is not None and no_save:
            raise UsageError("--track logs the run folders: it needs them saved (leave out --no-save)")
        _check_engine(engine, address)
        limit = _parse_bytes(max_memory) if max_memory is not None else None
        specs = _load(paths, set_, seed, only)
        known = {m for _, spec in specs for m in spec_.reported_metrics(spec)}
        for name in metric or []:
            if name not in known:
                raise UsageError(f"--metric {name!r}: no experiment here reports it{did_you_mean(name, sorted(known))}")
        p = pipeline.plan(specs, quick=quick, limit=limit, resume=resume)
        for name, drawn in p.drawn:
            _say(f"{name}: no seed given; drew seed {drawn} (recorded in the run folder)")
        for warning in p.warnings:
            _say(f"{warning}; it says how far it is every minute", "yellow")
        if resume is not None:
            out = str(resume) if out == "runs" else out
            _say(f"--resume {resume}: {len(p.resumed)} of {len(p.runs)} runs already finished there; running the rest")
        if not no_save:
            try:
                artifacts.check_writable(Path(out))
            except OSError as exc:
                raise UsageError(f"--out {out}: cannot write run folders there: {_os_problem(exc)}") from None
        flags = _flags(only, set_, seed, quick, out, no_save, max_memory, fmt, strict, verbose, jobs, resume)
        command = shlex.join(["nrc", "run", *map(str, paths), *flags, *_engine_flags(engine, address)])
        todo = p.todo

        def so_far() -> str:
            ran = len(p.finished) - len(p.resumed)
            if no_save:
                return f"{ran} of {len(todo)} runs had finished; nothing was saved (--no-save)"
            saved = len(p.saved) - len(unsaved)
            if saved + len(p.resumed):  # go on from what the folder holds
                flags = _flags(only, set_, seed, quick, "runs", False, max_memory, fmt, strict, verbose, jobs, out)
            else:  # nothing there yet: the same command again
                flags = _flags(only, set_, seed, quick, out, False, max_memory, fmt, strict, verbose, jobs)
            again = shlex.join(["nrc", "run", *map(str, paths), *flags, *_engine_flags(engine, address)])
            return f"{saved} of {len(todo)} runs finished and saved in {out}; go on with: {again}"

        pooled = not engines.in_process(engine.value, pipeline.workers(jobs, len(todo)))

        def finished(spec, result, count, total) -> None:
            if pooled:
                _say(f"{spec.name}: finished in {result.wall_s:.1f} s ({count} of {total})")
            if result.status != "ok":
                expected = result.status == spec.expect_status
                _say(f"{spec.name}: {result.status}: {result.error}" + (" (expected)" * expected), "red")
            for warning in result.warnings:
                _say(f"{spec.name}: warning: {warning}", "yellow")
            tick()

        def unsaved_run(result, exc) -> None:
            if not isinstance(exc, OSError):
                raise exc
            _say(f"{result.spec.name}: could not save the run folder: {_os_problem(exc)}", "red")
            unsaved.append(result.spec.name)

        hooks = pipeline.Hooks(
            one=functools.partial(_run_with_progress, quick=quick),
            heartbeat=functools.partial(_heartbeat, total=len(p.runs), finished=lambda: len(p.finished)),
            finished=finished,
            saved=_saved,
            unsaved=unsaved_run,
        )
        with (
            _stops_cleanly(so_far),
            _stdout_is_stderr(),
            _overall(len(todo), pooled) as tick,
            _unless_lost(so_far),
        ):
            results = pipeline.execute(
                p,
                out=None if no_save else Path(out),
                command=command,
                engine=engine.value,
                jobs=jobs,
                address=address,
                hooks=hooks,
            )
    if fmt is Format.table:

        def write() -> None:
            console = _out()
            if len(results) == 1 or verbose:
                for r in results:
                    console.print(tables.seeds_table(r) if isinstance(r, results_.Experiment) else tables.run_table(r))
                    console.print()
            if len(results) > 1:
                console.print(tables.suite_table(results) if verbose else tables.claims_table(results))
                if not quick:
                    console.print(tables.sections_table(results))
            if metric:
                console.print(tables.metrics_table(results, metric))

        _write_out(write)
    else:
        _write_out(lambda: sys.stdout.write(tables.runs_as_text(results, fmt.value)))
    if unsaved:
        _say(f"error: {len(unsaved)} run(s) could not be saved: {', '.join(unsaved)} (their results are above)", "red")
        raise typer.Exit(2)
    if track is not None:
        with _guard(debug):
            runs = [x for r in results for x in (r.runs if isinstance(r, results_.Experiment) else [r])]
            _track([Path(r.run_dir) for r in runs if r.run_dir], tracking_uri, experiment)
    raise typer.Exit(_exit_code(results, strict))


@contextmanager
def _unless_lost(so_far):
    """Runs go on until a worker process dies under them (killed, or out of memory): then one
    line says so and what had finished, and the command exits 1."""
    from nrc_cli import engines

    try:
        yield
    except Exception as exc:
        if not engines.lost(exc):
            raise
        _say(f"a worker process died ({type(exc).__name__}: {exc}): {so_far()}", "red")
        raise typer.Exit(1) from None


def _exit_code(results: list, strict: bool) -> int:
    """0 when every run passed (a known deviation or an unresolved claim does not fail it), 1
    otherwise; under --strict also 1 when a known claim now holds or a claim is unresolved,
    each said on stderr."""
    from nrc_cli import tables

    stale = [(r.spec.name, c) for r in results for c in r.claims if c.status == "now holds"]
    for name, c in stale:
        _say(
            f"{name}: the claim {c} is marked known but now holds (estimate {tables.fmt_number(c.estimate)}): "
            "remove the mark",
            "magenta",
        )
    unsure = [(r.spec.name, c) for r in results for c in r.claims if c.status == "unresolved"]
    if strict:
        for name, c in unsure:
            _say(f"{name}: the claim {c} is {c.sureness()}", "cyan")
    return 0 if all(r.passed for r in results) and not (strict and (stale or unsure)) else 1


def _saved(result, folder: Path) -> None:
    for stale in result.cleaned:
        _say(f"{result.spec.name}: removed {stale}, left by a run killed over a day ago")
    _say(f"{result.spec.name}: saved {folder}")


def _flags(
    only, set_, seed, quick, out, no_save, max_memory, fmt, strict=False, verbose=False, jobs=None, resume=None
) -> list[str]:
    flags = [f"--only={o}" for o in only or []] + [f"--set={s}" for s in set_ or []]
    flags += [f"--seed={seed}"] if seed is not None else []
    flags += ["--quick"] if quick else []
    flags += ["--strict"] if strict else []
    flags += ["--verbose"] if verbose else []
    flags += [f"--jobs={jobs}"] if jobs is not None else []
    flags += [f"--resume={resume}"] if resume is not None else []
    flags += [f"--out={out}"] if str(out) != "runs" else []
    flags += ["--no-save"] if no_save else []
    flags += [f"--max-memory={max_memory}"] if max_memory is not None else []
    flags += [f"--format={fmt.value}"] if fmt is not Format.table else []
    return flags


def _check_engine(engine: Engine, address: str | None) -> None:
    if address and engine is Engine.local:
        raise UsageError(f"--address {address}: names a Dask scheduler; give it with --engine dask")


def _engine_flags(engine: Engine, address: str | None) -> list[str]:
    return ([f"--engine={engine.value}"] if engine is not Engine.local else []) + (
        [f"--address={address}"] if address else []
    )


def _load(paths: list[Path], sets: list[str] | None, seed: int | None, only: list[str] | None):
    """The experiments to run or check (``spec.load_files``), saying which ``--only`` brought in."""
    from nrc_cli import spec as spec_

    specs, also = spec_.load_files(paths, sets or [], seed, only or [])
    for name in also:
        _say(f"also running {name} (a claim refers to it)")
    return specs


def _heartbeat(elapsed: float, running: list[str], total: int, finished: Callable[[], int]) -> None:
    """While runs are in flight on a pool: a line a minute, so a long suite or sweep is never
    silent (the runs in one process beat from ``_run_with_progress``, whatever phase they are in)."""
    _say(
        f"{finished()} of {total} runs finished after {elapsed:.0f} s; under way: {', '.join(running[:4])}"
        + (f" and {len(running) - 4} more" if len(running) > 4 else "")
    )


def _run_with_progress(spec: ExperimentSpec, quick: bool):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from nrc_cli import engines, runner
    from nrc_cli import methods as methods_

    err = _err()
    columns = (
        SpinnerColumn(),
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
    )
    unit = methods_.METHODS.get(spec.method.kind).budget_unit
    start = last = time.monotonic()
    with Progress(*columns, console=err, transient=True, disable=not err.is_terminal) as bar:
        task = bar.add_task(f"{spec.name} ({spec.method.kind})", total=None)

        def progress(done: int, total: int) -> None:
            nonlocal last
            bar.update(task, completed=done, total=total)
            now = time.monotonic()
            if not err.is_terminal and now - last >= engines.HEARTBEAT_S:
                last = now
                share = f" ({100 * done / total:.0f}%)" if total else ""
                _say(f"{spec.name}: {done:,} of {total:,} {unit}{share} after {now - start:.0f} s")

        def beat() -> None:  # a line a minute whatever the run is doing (measuring reports no progress)
            nonlocal last
            while not stop.wait(engines.HEARTBEAT_S / 4):
                now = time.monotonic()
                if not err.is_terminal and now - last >= engines.HEARTBEAT_S:
                    last = now
                    _say(f"{spec.name}: still running after {now - start:.0f} s")

        stop = threading.Event()
        ticker = threading.Thread(target=beat, daemon=True)
        ticker.start()
        try:
            return runner.run(spec, quick=quick, progress=progress)
        finally:
            stop.set()
            ticker.join()


@app.command()
def validate(
    paths: Annotated[list[Path], typer.Argument(help="Experiment or suite YAML files.", show_default=False)],
    only: Annotated[
        list[str] | None, typer.Option("--only", help="Validate only the experiments of this name (repeatable).")
    ] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="Override a spec value: a.b.c=value (YAML).")] = None,
    seed: Annotated[int | None, typer.Option("--seed", help="Seed for every experiment.", min=0)] = None,
    fmt: FormatOpt = Format.table,
    debug: DebugOpt = False,
) -> None:
    """Check specs without running them (exit 0: valid; 2: a problem, one line each on stderr)."""
    from nrc_cli import spec as spec_
    from nrc_cli import tables

    with _guard(debug):
        specs = _load(paths, set_, seed, only)
        if problems := spec_.reference_problems(specs):
            raise SpecError(problems)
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
        _emit(tables.rows_as_table(rows, "valid") if fmt is Format.table else tables.rows_as_text(rows, fmt.value), fmt)


@app.command("sweep")
def sweep_cmd(
    path: Annotated[Path, typer.Argument(help="The experiment spec to sweep.", show_default=False)],
    grid: Annotated[
        list[str] | None,
        typer.Option(
            "--grid", help="KEY=V1,V2,... or KEY=START:STOP:N (N points, both ends); repeatable: the product is swept."
        ),
    ] = None,
    seeds: Annotated[
        int | None, typer.Option("--seeds", help="Seeds per point: the spec's seed and the ones after it.")
    ] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="Override a spec value first: a.b.c=value.")] = None,
    metric: Annotated[
        list[str] | None,
        typer.Option("--metric", "-m", help="A metric to report and plot (repeatable); default the spec's claims."),
    ] = None,
    jobs: Annotated[int | None, typer.Option("--jobs", "-j", min=1, max=1024, help="Runs at once.")] = None,
    engine: EngineOpt = Engine.local,
    address: AddressOpt = None,
    out: Annotated[str | None, typer.Option("--out", help="The sweep folder; default sweeps/<spec name>.")] = None,
    resume: Annotated[
        Path | None, typer.Option("--resume", help="Go on with the sweep in this folder: rerun nothing finished.")
    ] = None,
    quick: Annotated[bool, typer.Option("--quick", help="Each method's quick budget.")] = False,
    no_figures: Annotated[bool, typer.Option("--no-figures", help="Write no PNGs (run folders and plots).")] = False,
    track: TrackOpt = None,
    tracking_uri: TrackingUriOpt = None,
    experiment: ExperimentOpt = "nrc",
    fmt: FormatOpt = Format.table,
    debug: DebugOpt = False,
) -> None:
    """Run one experiment over a grid of settings times several seeds, each run independent and
    recorded as it finishes (exit 0: every run finished; 1: one failed or diverged)."""
    from nrc_cli import pipeline, tables
    from nrc_cli import spec as spec_
    from nrc_cli import sweeps as sw

    with _guard(debug), ExitStack() as stack:
        _check_engine(engine, address)
        overrides = [(*spec_.parse_set(a), f"--set {a}") for a in set_ or []]
        sweep = sw.build(path, grid or [], seeds, overrides, quick=quick)
        if out is not None and not out.strip():
            raise UsageError("--out: give a folder for the sweep (or leave it out: sweeps/<spec name>)")
        if resume is not None and out is not None and Path(out) != resume:
            raise UsageError("--out and --resume name different folders; a resumed sweep stays in its folder")
        for name in metric or []:
            if name not in (known := spec_.reported_metrics(sweep.base)):
                raise UsageError(
                    f"--metric {name!r}: {sweep.base.method.kind} reports no such metric{did_you_mean(name, known)}"
                )
        folder = stack.enter_context(sw.holding(resume or Path(out or Path("sweeps") / str(sweep.base.name))))
        sp = pipeline.plan_sweep(sweep, folder, resume is not None)
        todo = sp.todo
        if resume is not None:
            _say(f"--resume {folder}: {sp.total - len(todo)} of {sp.total} runs already finished there")
        for warning in sp.warnings:
            _say(f"{warning}; it says how far it is every minute", "yellow")
        command = shlex.join(
            ["nrc", "sweep", str(path), *(f"--grid={g}" for g in grid or []), *(f"--set={a}" for a in set_ or [])]
            + ([f"--seeds={seeds}"] if seeds else [])
            + (["--quick"] if quick else [])
        )
        lines = folder / "sweep.jsonl"
        recorded = [0]

        def so_far() -> str:
            again = [
                "nrc",
                "sweep",
                str(path),
                *(f"--grid={g}" for g in grid or []),
                *(f"--set={a}" for a in set_ or []),
            ]
            again += [f"--seeds={seeds}"] if seeds else []
            again += ["--quick"] if quick else []
            again += _engine_flags(engine, address)
            again += ["--no-figures"] if no_figures else []
            again += [f"--resume={folder}"]
            return (
                f"{recorded[0]} of {len(todo)} runs finished and recorded in {lines}; go on with: {shlex.join(again)}"
            )

        def shown(point) -> str:
            return ", ".join(f"{k}={v}" for k, v in point.params.items())

        def lost_run(point, seed, exc) -> None:
            _say(f"{shown(point)}, seed {seed}: lost with its worker ({type(exc).__name__}: {exc})", "red")

        def unsaved_run(result, exc) -> None:
            if not isinstance(exc, OSError):
                raise exc
            _say(f"{result.spec.name}: could not save the run folder: {_os_problem(exc)}", "red")

        def recorded_run(point, seed, spec, rec, count, total) -> None:
            recorded[0] += 1
            bad = rec["status"] not in ("ok", spec.expect_status)
            why = f": {rec['error']}" if bad else ""
            _say(f"{shown(point)}, seed {seed}: {rec['status']}{why} ({count} of {total})", "red" if bad else None)

        hooks = pipeline.Hooks(
            one=functools.partial(_run_with_progress, quick=quick),
            heartbeat=functools.partial(_heartbeat, total=len(sp.todo), finished=lambda: recorded[0]),
            unsaved=unsaved_run,
            recorded=recorded_run,
            lost=lost_run,
        )
        with _stops_cleanly(so_far), _stdout_is_stderr():
            lost = pipeline.execute_sweep(
                sp,
                folder,
                command=command,
                engine=engine.value,
                jobs=jobs,
                address=address,
                figures=not no_figures,
                hooks=hooks,
            )
        records = sp.records
        metrics, rows = pipeline.sweep_rows(sp, metric)
        if not no_figures and metrics:
            for png in sw.plot(sweep, rows, metrics, folder):
                _say(f"wrote {png}")
        if fmt is Format.table:
            table = tables.sweep_table(sweep, rows, metrics)
            _write_out(lambda: _out().print(table))
        else:
            _write_out(lambda: sys.stdout.write(tables.rows_as_text(rows, fmt.value)))
        failed = sum(r["status"] not in ("ok", sweep.base.expect_status) for r in records.values())
        if lost:
            _say(f"{len(lost)} of {len(todo)} runs were lost with their workers and not recorded: {so_far()}", "red")
    if track is not None:
        with _guard(debug):
            _track([folder], tracking_uri, experiment)
    raise typer.Exit(1 if failed or lost else 0)


class ReportFormat(StrEnum):
    html = "html"
    md = "md"


@app.command("export")
def export_cmd(
    paths: Annotated[
        list[Path], typer.Argument(help="Run folders, suite outputs (--out) or sweep folders.", show_default=False)
    ],
    to: Annotated[Tracker, typer.Option("--to", help="The tracker to log the runs to.")] = Tracker.mlflow,
    tracking_uri: TrackingUriOpt = None,
    experiment: ExperimentOpt = "nrc",
    debug: DebugOpt = False,
) -> None:
    """Log saved runs to MLflow: each run folder one MLflow run (its resolved spec as params, its
    metrics, learning curves as stepped metrics, claims as tags, its figures as artifacts), a
    sweep a parent run with a child per point; a run logged before is not logged again."""
    with _guard(debug):
        _track(paths, tracking_uri, experiment)


@app.command("report")
def report_cmd(
    paths: Annotated[
        list[Path], typer.Argument(help="Run folders, suite outputs (--out) or sweep folders.", show_default=False)
    ],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write the report here; default report.html (md: stdout).")
    ] = None,
    fmt: Annotated[ReportFormat, typer.Option("--format", "-f", help="html: the whole report; md: its summary.")] = (
        ReportFormat.html
    ),
    title: Annotated[str, typer.Option("--title", help="The report's title.")] = "nrc report",
    debug: DebugOpt = False,
) -> None:
    """One self-contained HTML file of what runs measured (the summary of claims, each
    experiment with its baselines and figures, each sweep), or its summary as Markdown."""
    from nrc_cli import files, pages

    with _guard(debug):
        notes: list[str] = []
        entries, sweeps = pages.collect(paths, notes)
        for note in notes:
            _say(note, "yellow")
        text = pages.markdown(entries, sweeps) if fmt is ReportFormat.md else pages.html_page(entries, sweeps, title)
        if output is None and fmt is ReportFormat.md:
            _write_out(lambda: sys.stdout.write(text))
            return
        target = output or Path("report.html")
        try:
            files.write_file(target, text)  # a new path or a regular file only, written whole
        except files.FileProblem as exc:
            raise UsageError(f"-o {exc}") from None
        except OSError as exc:
            raise UsageError(f"-o {target}: cannot write the report: {_os_problem(exc)}") from None
        _say(f"wrote {target} ({len(entries)} experiments, {len(sweeps)} sweeps, {len(text) / 1e6:.1f} MB)")


@app.command("compare")
def compare_cmd(
    a: Annotated[Path, typer.Argument(help="A run folder, or a folder of run folders (a suite's --out).")],
    b: Annotated[Path, typer.Argument(help="The other one.")],
    tolerance: Annotated[
        float,
        typer.Option(
            "--tolerance", min=0.0, help="Relative difference still counted as the same; default 0 (bit for bit)."
        ),
    ] = 0.0,
    show_all: Annotated[bool, typer.Option("--all", help="Show every metric, not only those that differ.")] = False,
    fmt: FormatOpt = Format.table,
    debug: DebugOpt = False,
) -> None:
    """Every metric of two sets of runs side by side, matched by experiment and seed (exit 0: all
    equal within --tolerance; 1: a metric changed, or a run or metric is on one side only)."""
    from nrc_cli import compare, tables

    with _guard(debug):
        rows, runs = compare.compare(a, b)
        statuses = [r.status(tolerance) for r in rows]
        data = [
            {
                "experiment": r.experiment,
                "seed": r.seed,
                "metric": r.metric,
                "a": r.a,
                "b": r.b,
                "abs_diff": r.abs_diff,
                "rel_diff": r.rel_diff,
                "status": st,
            }
            for r, st in zip(rows, statuses, strict=True)
        ]
        counts = {k: statuses.count(k) for k in ("equal", "within", "changed", "only in A", "only in B")}
        line = f"{len(rows)} metrics of {runs} runs: " + ", ".join(f"{v} {k}" for k, v in counts.items() if v)
        if fmt is Format.table:
            shown = [d for d in data if show_all or d["status"] != "equal"]
            table = tables.compare_table(shown, f"{a}  vs  {b}")

            def write() -> None:
                from rich.text import Text

                console = _out()
                if shown:
                    console.print(table)
                console.print(Text(line))
                judged = compare.verdicts(a, b)
                moved = [v for v in judged if v.changed or v.one_sided]
                if moved or show_all:
                    changed = sum(v.changed for v in judged)
                    alone = sum(v.one_sided for v in judged)
                    title = f"claims: {changed} of {len(judged)} changed verdict" + (
                        f", {alone} on one side only" if alone else ""
                    )
                    console.print(tables.verdicts_table(judged if show_all else moved, title))
                else:
                    console.print(Text(f"{len(judged)} claim{'s' * (len(judged) != 1)}: every verdict the same"))

            _write_out(write)
        else:
            _write_out(lambda: sys.stdout.write(tables.rows_as_text(data, fmt.value)))
    raise typer.Exit(1 if counts["changed"] or counts["only in A"] or counts["only in B"] else 0)


@app.command("list-methods")
def list_methods(fmt: FormatOpt = Format.table) -> None:
    """The registered methods, the plants each works on, and their references."""
    from nrc_cli import listing, tables

    rows = listing.current()["methods"]
    _emit(tables.rows_as_table(rows, "methods") if fmt is Format.table else tables.rows_as_text(rows, fmt.value), fmt)


@app.command("list-plants")
def list_plants(fmt: FormatOpt = Format.table) -> None:
    """The registered plants and the methods that work on each."""
    from nrc_cli import listing, tables

    rows = listing.current()["plants"]
    _emit(tables.rows_as_table(rows, "plants") if fmt is Format.table else tables.rows_as_text(rows, fmt.value), fmt)


@app.command()
def init(
    folder: Annotated[Path, typer.Argument(help="Where to copy the suite and its configs.", show_default=False)],
    debug: DebugOpt = False,
) -> None:
    """Copy the chapter's suite (experiments.yaml) and its configs/ that come with nrc into
    FOLDER, to edit and run there (nothing already there is overwritten)."""
    from nrc_cli import bundled

    with _guard(debug):
        written = bundled.init(folder)
        _say(f"wrote {len(written)} files to {folder}: run them with  nrc run {folder / 'experiments.yaml'}")


@app.command()
def schema(
    suite: Annotated[bool, typer.Option("--suite", help="The schema of a suite file instead of a spec.")] = False,
) -> None:
    """Print the JSON Schema of an experiment spec (or a suite), for YAML editors."""
    from nrc_cli import listing

    sys.stdout.write(json.dumps(listing.current()["suite_schema" if suite else "schema"], indent=2) + "\n")


@app.callback(invoke_without_command=True)
def _main(
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
) -> None:
    if version:
        typer.echo(f"nrc {__version__}")
        raise typer.Exit(0)


def main() -> None:
    """Console-script entry point: a closed pipe (``nrc ... | head``) ends quietly with the status
    of a tool stopped by SIGPIPE (141), whichever command it hit."""
    try:
        app()
    except BrokenPipeError:
        _closed_pipe()
        sys.exit(128 + signal.SIGPIPE)
