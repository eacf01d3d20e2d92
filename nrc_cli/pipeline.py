"""The application: a suite or a sweep, from specs to judged, saved results, in one place.

Every face goes through it and only parses and presents: ``nrc run`` and ``nrc_cli.run`` (a
suite), ``nrc sweep`` and ``nrc_cli.sweep`` (a sweep), ``nrc report`` (saved runs, judged again
as a suite judges them). The steps:

- **plan** (:func:`plan`, :func:`plan_sweep`), of the specs ``spec.load_files`` read (the
  files, ``--set``, ``--only`` and what its claims refer to): the runs, one per seed (and grid point), each
  resolved once (seed drawn, budget filled in); refused before anything runs if one would need
  more memory or time than can be given; on resuming, the runs already finished are found.
- **execute** (:func:`execute`, :func:`execute_sweep`): on an engine (``engines``: in this
  process, a pool of processes, or Dask), telling the face through :class:`Hooks` (a run
  finished, saved or not, recorded or lost; a line a minute).
- **judge** (:func:`judge`): each experiment's runs grouped, its claims over the seeds and
  against the other experiments checked, before a run that refers to another is written.
- **save**: each run folder written once (``artifacts``), as soon as its claims are final, so a
  stopped suite keeps what had finished and ``--resume`` goes on from there.

Nothing here prints: the steps return what they found (warnings, drawn seeds) and call the
hooks; what is said, and how, is the face's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nrc_cli import artifacts, engines, runner
from nrc_cli import results as results_
from nrc_cli.errors import NrcError, RunFolderError, SpecError, UsageError
from nrc_cli.results import Experiment, RunResult
from nrc_cli.spec import ExperimentSpec, reference_problems


def _nothing(*args: Any) -> None:
    return None


@dataclass
class Hooks:
    """What a face is told while runs execute; each is optional.

    - ``one(spec)`` runs a spec in this process (with a progress bar, say; default
      ``runner.run``);
    - ``heartbeat(elapsed_s, names under way)``, every minute while runs are in flight on a pool;
    - ``finished(spec, result, count, total)``, as each run of a suite finishes;
    - ``saved(result, folder)``, ``unsaved(result, error)``, as each run folder is written or
      could not be (the result is kept; an error raised from ``unsaved`` stops everything);
    - ``recorded(point, seed, spec, record, count, total)``, as each run of a sweep is recorded;
    - ``lost(point, seed, error)``, a sweep's run lost with its worker (nothing is recorded)."""

    one: Callable[[ExperimentSpec], RunResult] | None = None
    heartbeat: Callable[[float, list[str]], None] | None = None
    finished: Callable[..., None] = _nothing
    saved: Callable[[RunResult, Path], None] = _nothing
    unsaved: Callable[[RunResult, Exception], None] = _nothing
    recorded: Callable[..., None] = _nothing
    lost: Callable[..., None] = _nothing


def preflight(runs: list[ExperimentSpec], limit: float, machine: bool = True) -> list[str]:
    """Refuse, before anything runs, the (resolved) runs that would need more memory than
    ``limit`` bytes or more time than nrc runs (one UsageError, a line each); return the
    warnings of those estimated to take long."""
    problems, warnings = [], []
    for spec in runs:
        why, warning = runner.preflight(spec, limit, machine)
        if why:
            problems.append(why)
        elif warning:
            warnings.append(warning)
    if problems:
        raise UsageError("\n".join(problems))
    return warnings


def workers(jobs: int | None, runs: int) -> int:
    """How many runs go at once: ``jobs`` (default the machine's cores), no more than there are."""
    return min(jobs or engines.cores(), runs) or 1


def _saved_run(result: RunResult, out: Path, command: str, hooks: Hooks, figures: bool = True) -> None:
    try:
        folder = artifacts.write_run(result, out, command, figures=figures)
    except (OSError, NrcError) as exc:
        hooks.unsaved(result, exc)
        return
    hooks.saved(result, folder)


# -- a suite -------------------------------------------------------------------------------------
@dataclass
class Plan:
    """A suite's runs. ``runs[i]`` (resolved) is a run of ``experiments[owner[i]]``;
    ``finished`` holds the runs done so far (from the start, the ``resumed`` ones), ``saved``
    the ones written by this plan's execution; ``warnings`` says which runs are estimated to
    take long, ``drawn`` the runs whose seed was drawn (name, seed)."""

    experiments: list[ExperimentSpec]
    quick: bool
    owner: list[int] = field(default_factory=list)
    runs: list[ExperimentSpec] = field(default_factory=list)
    resumed: dict[int, RunResult] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    drawn: list[tuple[str, int]] = field(default_factory=list)
    finished: dict[int, RunResult] = field(default_factory=dict)
    saved: set[int] = field(default_factory=set)

    @property
    def todo(self) -> list[int]:
        """The runs still to execute, by index."""
        return [i for i in range(len(self.runs)) if i not in self.resumed]

    def _ready(self, i: int) -> bool:
        """Whether run i's claims are final: every experiment it refers to has finished."""
        names = {ref.of for _, ref in self.runs[i].refs() if ref.of is not None}
        return all(j in self.finished for j, e in enumerate(self.owner) if self.experiments[e].name in names)

    def _by_seed(self) -> dict[str, dict[int, dict[str, float]]]:
        """name -> seed -> metrics, of the experiments all of whose runs have finished."""
        out: dict[str, dict[int, dict[str, float]]] = {}
        for e, spec in enumerate(self.experiments):
            mine = [j for j, o in enumerate(self.owner) if o == e]
            if all(j in self.finished for j in mine):
                out[spec.name] = {self.finished[j].spec.seed: self.finished[j].metrics for j in mine}
        return out


def plan(
    specs: list[tuple[str, ExperimentSpec]],
    *,
    quick: bool = False,
    limit: float | None = None,
    resume: Path | None = None,
) -> Plan:
    """Plan a suite: every experiment's runs (one per seed), each resolved once. A run that
    would need more than ``limit`` bytes (default: the memory this machine has available) or
    more time than nrc runs is refused; with ``resume``, the runs that suite output holds
    finished with the same resolved spec are taken as done, their claims judged as this plan
    judges them."""
    if problems := reference_problems(specs):
        raise SpecError(problems)
    p = Plan([spec for _, spec in specs], quick)
    for e, spec in enumerate(p.experiments):
        for one in results_.per_seed_specs(spec):
            resolved = runner.resolve(one, quick=quick)
            if one.seed is None:
                p.drawn.append((str(resolved.name), resolved.seed))
            p.owner.append(e)
            p.runs.append(resolved)
    machine = limit is None
    p.warnings = preflight(p.runs, runner.available_memory() if machine else limit, machine)
    if resume is not None:
        p.resumed = finished_runs(resume, p.runs)
        for r in p.resumed.values():  # judged as this command judges (a --quick run shows its claims only)
            r.quick = quick
            r.claims = results_.check_claims(r.spec, r.metrics, judged=not quick)
    p.finished = dict(p.resumed)
    return p


def finished_runs(folder: Path, runs: list[ExperimentSpec]) -> dict[int, RunResult]:
    """The runs (by index) that a suite output already holds finished: a run folder of the
    same name whose resolved spec is the same (the newest such), read back. A folder that is
    not a suite output is a usage error; a damaged run folder is run again, not trusted."""
    if not folder.is_dir():
        raise UsageError(f"--resume {folder}: no such folder")
    if not any(artifacts.is_run(p) for p in folder.glob("*/*")):
        raise UsageError(f"--resume {folder}: not a suite's output (no run folders in it); give the --out of a run")
    found: dict[int, RunResult] = {}
    for i, spec in enumerate(runs):
        for candidate in sorted((folder / str(spec.name)).glob("*"), reverse=True):
            if not artifacts.is_run(candidate):
                continue
            try:
                old = artifacts.read_run(candidate)
            except RunFolderError:
                continue
            if old.spec == spec:
                found[i] = old
                break
    return found


def execute(
    p: Plan,
    *,
    out: Path | None = None,
    command: str = "",
    engine: str = "local",
    jobs: int | None = None,
    address: str | None = None,
    hooks: Hooks | None = None,
) -> list[RunResult | Experiment]:
    """Run what the plan has still to do on ``engine`` (``jobs`` at once; ``address`` a Dask
    scheduler), writing each run folder under ``out`` (None: nothing is written) once its
    claims are final; return each experiment's outcome, judged, in the suite's order."""
    hooks = hooks or Hooks()
    todo = p.todo
    with engines.executor(engine, workers(jobs, len(todo)), address) as pool:
        outcomes = engines.run_all([p.runs[i] for i in todo], pool, p.quick, one=hooks.one, heartbeat=hooks.heartbeat)
        for k, result in outcomes:
            i = todo[k]
            p.finished[i] = result
            hooks.finished(p.runs[i], result, len(p.finished), len(p.runs))
            if out is not None:
                _save_ready(p, out, command, hooks)
    return judge(p)


def _save_ready(p: Plan, out: Path, command: str, hooks: Hooks) -> None:
    """Write every finished run whose claims are now final, with those claims (a run that
    refers to another experiment waits for it)."""
    by_seed = None
    for i in sorted(set(p.finished) - set(p.resumed) - p.saved):
        if not p._ready(i):
            continue
        result = p.finished[i]
        if any(ref.of is not None for _, ref in result.spec.refs()):
            if by_seed is None:
                by_seed = p._by_seed()
            result.claims = results_.check_run_claims(result, by_seed)
        p.saved.add(i)
        _saved_run(result, out, command, hooks)


def judge(p: Plan) -> list[RunResult | Experiment]:
    """Each experiment's outcome, in the suite's order: its run, or its runs over its seeds;
    the claims that compare with other experiments checked, and those over the seeds."""
    outcomes = results_.group_runs(p.experiments, p.owner, [p.finished[i] for i in range(len(p.runs))])
    results_.resolve_references(outcomes)
    return outcomes


def judge_saved(saved: dict[str, list[RunResult]]) -> list[RunResult | Experiment]:
    """Runs read back from their folders (experiment name -> its runs, in the order of their
    seeds), judged as the suite that made them judges: each experiment's outcome, a run or its
    runs over their seeds, in the order given."""
    experiments, owner, runs = [], [], []
    for e, mine in enumerate(saved.values()):
        spec = mine[0].spec
        if len(mine) > 1:
            spec = spec.model_copy(update={"seeds": [r.spec.seed for r in mine]})
        experiments.append(spec)
        owner += [e] * len(mine)
        runs += mine
    p = Plan(experiments, quick=False, owner=owner, runs=[r.spec for r in runs])
    p.finished = dict(enumerate(runs))
    by_seed = p._by_seed()
    for i, r in p.finished.items():  # a single run is judged afresh (a run over seeds by its experiment)
        if not experiments[owner[i]].multi_seed:
            r.claims = results_.check_run_claims(r, by_seed)
    return judge(p)


def judge_folders(paths: list[Path], notes: list[str] | None = None) -> list[tuple[str, Any, list[Path]]]:
    """The runs saved under ``paths`` (run folders, suite outputs, a sweep's runs), read back and
    judged (:func:`judge_saved`): (experiment, its outcome, its run folders in the order of their
    seeds) in the order the experiments were first saved. Runs make one experiment when their
    name and set-up digest agree; where one name has several set-ups, each is an experiment of
    its own, called by its name and digest (``artifacts.labels``). What is left out (a folder
    that is not a finished run) is said in ``notes``."""
    runs: dict[artifacts.RunKey, Path] = {}
    for path in paths:
        runs |= artifacts.find_runs(path, skipped=notes)  # says in one line what a path that holds no runs is
    by_setup: dict[tuple[str, str], list[tuple[int | None, Path]]] = {}
    for (name, digest, seed), folder in runs.items():
        by_setup.setdefault((name, digest), []).append((seed, folder))
    label = artifacts.labels(by_setup)
    read = {label[k]: sorted(v, key=lambda x: x[0] or 0) for k, v in by_setup.items()}
    order = sorted(read, key=lambda name: min(f.name for _, f in read[name]))
    judged = judge_saved({name: [artifacts.read_run(f) for _, f in read[name]] for name in order})
    return [(name, item, [f for _, f in read[name]]) for name, item in zip(order, judged, strict=True)]


# -- a sweep -------------------------------------------------------------------------------------
@dataclass
class SweepPlan:
    """A sweep's runs still to make (point, seed, spec), the records its folder already holds
    (key -> record), and the warnings of runs estimated to take long."""

    sweep: Any
    todo: list[tuple[Any, int, ExperimentSpec]]
    records: dict[str, dict]
    warnings: list[str]
    total: int


def plan_sweep(sweep: Any, folder: Path | None, resume: bool = False) -> SweepPlan:
    """Plan a sweep (``sweeps.build``'s) into ``folder`` (held by ``sweeps.holding``; None:
    nothing is written): the folder prepared, or on ``resume`` checked to be this sweep's and
    its finished runs left out; the runs refused or warned about as a suite's are."""
    from nrc_cli import sweeps as sw

    records = sw.start(folder, sweep, resume) if folder is not None else {}
    runs = sweep.runs()
    todo = [(point, seed, spec) for point, seed, spec in runs if sw.run_key(point.params, seed) not in records]
    warnings = preflight([runner.resolve(spec, quick=sweep.quick) for _, _, spec in todo], runner.available_memory())
    return SweepPlan(sweep, todo, records, warnings, len(runs))


def execute_sweep(
    sp: SweepPlan,
    folder: Path | None,
    *,
    command: str = "",
    engine: str = "local",
    jobs: int | None = None,
    address: str | None = None,
    figures: bool = True,
    hooks: Hooks | None = None,
) -> list[str]:
    """Make the sweep's runs on ``engine``, each recorded (``sweep.jsonl``) and its run folder
    written (``runs/``) as it finishes; a run that raised is recorded as the error it raised, one
    lost with its worker is not recorded (a resumed sweep makes it again). ``sp.records`` holds
    every record after; returns the names of the runs lost."""
    from nrc_cli import sweeps as sw

    hooks = hooks or Hooks()
    specs = [spec for _, _, spec in sp.todo]
    lost: list[str] = []
    with engines.executor(engine, workers(jobs, len(specs)), address) as pool:
        outcomes = engines.run_all(
            specs, pool, sp.sweep.quick, one=hooks.one, heartbeat=hooks.heartbeat, keep_going=True
        )
        for count, (k, result) in enumerate(outcomes, 1):
            point, seed, spec = sp.todo[k]
            if engines.lost(result):  # its worker went away: not a result, so nothing is recorded
                lost.append(spec.name)
                hooks.lost(point, seed, result)
                continue
            if folder is not None and not isinstance(result, BaseException):
                _saved_run(result, folder / "runs", command, hooks, figures)
            rec = sw.record(point, seed, result)
            if folder is not None:
                sw.append(folder / "sweep.jsonl", rec)
            sp.records[sw.run_key(point.params, seed)] = rec
            hooks.recorded(point, seed, spec, rec, count, len(sp.todo))
    return lost


def sweep_rows(sp: SweepPlan, metrics: list[str] | None = None) -> tuple[list[str], list[dict[str, Any]]]:
    """The sweep's table: the metrics it reports (``metrics``, default those its spec claims
    something about, else the first three measured), and a row per grid point with each metric
    over the seeds (``sweeps.aggregate``)."""
    from nrc_cli import sweeps as sw

    names = list(metrics or sw.default_metrics(sp.sweep, sp.records))
    return names, sw.aggregate(sp.sweep, sp.records, names)
