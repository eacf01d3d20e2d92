"""nrc from Python: the command line's ``run``, ``sweep`` and run folders as functions and
objects, for notebooks and scripts.

    import nrc_cli as nrc

    result = nrc.run("configs/ffn-specialised-planar.yaml", set={"budget.trials": 20000}, seed=1)
    result.metrics["pos_err_mean_mm"], result.passed
    result.figures()["learning_curve"]          # a matplotlib Figure
    result                                      # in a notebook: its claims, metrics and main figure

Everything the command line accepts is accepted here, and refused with the same sentences: a
bad spec raises :class:`nrc_cli.errors.SpecError` (an :class:`~nrc_cli.errors.NrcError`) whose
text is what ``nrc validate`` prints. Paths may be ``str`` or ``Path``; ``set`` is a mapping of
dotted keys to values (``{"method.lr": 0.01}``) or the command line's ``"a.b=value"`` strings.
Nothing is written unless ``save=True`` (then run folders go to ``out``, as ``nrc run`` writes
them).
"""

from __future__ import annotations

import base64
import html
import io
import itertools
import json
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence, Sized
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from nrc_cli import artifacts, pipeline
from nrc_cli import spec as spec_mod
from nrc_cli.errors import SpecError, UsageError
from nrc_cli.results import Experiment, RunResult
from nrc_cli.spec import ExperimentSpec

PathLike = str | os.PathLike
Sets = Mapping[str, Any] | Iterable[str] | str | None

__all__ = ["Result", "Results", "SweepResult", "list_methods", "list_plants", "load", "read_run", "run", "sweep"]


# -- specs ---------------------------------------------------------------------------------------
def _set_strings(sets: Sets) -> list[str]:
    """``set`` as the command line's ``key=value`` strings (a value given from Python is written
    as JSON, which YAML reads back as the same value)."""
    if sets is None:
        return []
    if isinstance(sets, str):
        return [sets]
    if isinstance(sets, Mapping):
        out = []
        for k, v in sets.items():
            try:
                out.append(f"{k}={json.dumps(v)}")
            except (TypeError, ValueError) as exc:  # not JSON (an object), or an integer of thousands of digits
                raise SpecError([f"set: {k}: {exc}"]) from None
        return out
    return [str(s) for s in sets]


def load(path: PathLike, *, set: Sets = None, seed: int | None = None) -> ExperimentSpec | list[ExperimentSpec]:
    """Read and validate a spec file (an ``ExperimentSpec``) or a suite file (a list of them,
    its ``config:`` entries resolved), with ``set`` and ``seed`` applied as ``--set`` and
    ``--seed`` would be. Raises SpecError listing every problem."""
    specs, suite = _specs(path, set, seed, None)
    return specs if suite else specs[0]


def _specs(
    what: Any, sets: Sets, seed: int | None, seeds: int | Sequence[int] | None
) -> tuple[list[ExperimentSpec], bool]:
    """The experiments ``run`` was given (a path, a spec, a dict, or a list of specs), with the
    overrides applied; and whether it was a suite."""
    extra = _set_strings(sets) + (
        [f"seeds={json.dumps(seeds if isinstance(seeds, int) else list(seeds))}"] if seeds is not None else []
    )
    if isinstance(what, (str, os.PathLike)):
        path = Path(what)
        pairs = spec_mod.load(path, extra, seed)
        return [s for _, s in pairs], "experiments" in spec_mod.read_yaml(path)
    if isinstance(what, ExperimentSpec):
        data = what.model_dump(mode="json", exclude_unset=True)
    elif isinstance(what, Mapping):
        data = dict(what)
    elif isinstance(what, (list, tuple)) and all(isinstance(s, ExperimentSpec) for s in what):
        return [_override(s, extra, seed) for s in what], True
    else:
        raise UsageError(f"run: give a spec file's path, an ExperimentSpec or a dict, not {type(what).__name__}")
    return [_override_data(data, extra, seed, "<python>")], False


def _override(spec: ExperimentSpec, extra: list[str], seed: int | None) -> ExperimentSpec:
    if not extra and seed is None:
        return spec
    return _override_data(spec.model_dump(mode="json", exclude_unset=True), extra, seed, f"<{spec.name}>")


def _override_data(data: dict, extra: list[str], seed: int | None, source: str) -> ExperimentSpec:
    sets = [spec_mod.parse_set(s) for s in extra] + ([("seed", seed)] if seed is not None else [])
    data = spec_mod.apply_sets(data, sets, source) if sets else data
    data.setdefault("name", "experiment")
    return spec_mod.validate_spec(data, source)  # the registries' checks included, as for a file


# -- running ---------------------------------------------------------------------------------------
def run(
    spec: PathLike | ExperimentSpec | Mapping[str, Any] | Sequence[ExperimentSpec],
    *,
    set: Sets = None,
    seed: int | None = None,
    seeds: int | Sequence[int] | None = None,
    quick: bool = False,
    save: bool = False,
    out: PathLike = "runs",
    jobs: int = 1,
    resume: PathLike | None = None,
) -> Result | Results:
    """Run an experiment (or a suite) and check its claims, as ``nrc run`` does; returns a
    :class:`Result` (a :class:`Results` list for a suite). ``seeds`` runs the experiment over
    several seeds (a count, from ``seed`` on, or a list); ``quick`` uses each method's smoke
    budget (claims shown, not judged); ``save`` writes run folders under ``out``; ``jobs``
    runs that many at once, each in its own process (``nrc run --jobs``); ``resume`` takes the
    runs a suite output already holds finished instead of running them again (and saves the
    rest there unless ``out`` says otherwise). A run that would need more memory or time than
    the machine can give is refused (a UsageError) before anything runs; one estimated to take
    long is warned about."""
    if seeds is not None and not isinstance(seeds, int) and seed is None:
        seed = next(iter(seeds))  # a list of seeds starts the experiment's own seed there
    specs, suite = _specs(spec, set, seed, seeds)
    p = pipeline.plan([(s.name, s) for s in specs], quick=quick, resume=None if resume is None else Path(resume))
    for warning in p.warnings:
        warnings.warn(warning, stacklevel=2)
    if resume is not None and str(out) == "runs":
        out = resume
    problems: list[str] = []

    def unsaved(
        r: RunResult, exc: Exception
    ) -> None:  # the results are kept and returned, as the command line keeps them
        why = f"could not save the run folder under {out}: {getattr(exc, 'strerror', None) or exc}"
        r.warnings.append(why)
        problems.append(f"{r.spec.name}: {why}")

    call = _call("run", spec, set=set, seed=seed, seeds=seeds, quick=quick)
    outcomes = pipeline.execute(
        p,
        out=Path(out) if save else None,
        command=f"python: {call}",
        jobs=jobs,
        hooks=pipeline.Hooks(unsaved=unsaved),
    )
    for problem in problems:
        warnings.warn(problem, stacklevel=2)
    wrapped = Results([Result(o, call) for o in outcomes])
    return wrapped if suite else wrapped[0]


def _call(function: str, what: Any, **settings: Any) -> str:
    """The Python call that made a run, for its provenance: ``nrc_cli.run('x.yaml', seed=7)``,
    with the settings given (those left at None or False are left out)."""
    shown = repr(str(what)) if isinstance(what, (str, os.PathLike)) else f"<{type(what).__name__}>"
    given = [f"{k}={_setting(v)}" for k, v in settings.items() if v is not None and v is not False]
    return f"nrc_cli.{function}({', '.join([shown, *given])})"


def _setting(value: Any) -> str:
    if isinstance(value, Mapping):
        return repr(dict(value))
    if isinstance(value, (list, tuple)) or (isinstance(value, Iterable) and not isinstance(value, str)):
        return repr(list(value))
    return repr(value)


def sweep(
    spec: PathLike,
    grid: Mapping[str, Sequence[Any]] | Iterable[str],
    *,
    seeds: int | None = None,
    set: Sets = None,
    quick: bool = False,
    metrics: Sequence[str] | None = None,
    out: PathLike | None = None,
    jobs: int = 1,
) -> SweepResult:
    """Run a spec over the product of ``grid``'s values, as ``nrc sweep`` does (in this
    process, in order, unless ``jobs``); ``grid`` maps a dotted key to its values (or is the command line's
    ``"key=v1,v2"`` strings). Returns a :class:`SweepResult`: one row per point, each metric's
    mean, spread and range over the seeds. With ``out`` the sweep folder is written there too;
    ``jobs`` makes that many runs at once, each in its own process."""
    from nrc_cli import sweeps as sw

    if isinstance(grid, Mapping):  # Python values as they are: lists, mappings, text with commas
        axes = []
        for k, values in grid.items():
            if not isinstance(values, Sized):  # a generator: read once, up to the sweep's limit
                values = list(itertools.islice(values, sw.MAX_RUNS + 1))
            axes.append(sw.axis(k, values, f"{k}={_shown(values)}"))
    elif isinstance(grid, str):
        axes = [grid]
    else:
        axes = list(grid)
    overrides = [(*spec_mod.parse_set(s), f"--set {s}") for s in _set_strings(set)]
    plan = sw.build(Path(spec), axes, seeds, overrides, quick=quick)
    problems: list[str] = []

    def unsaved(r: RunResult, exc: Exception) -> None:
        problems.append(f"{r.spec.name}: could not save the run folder: {exc}")

    def lost(point: Any, s: int, exc: BaseException) -> None:
        problems.append(f"{plan.base.name}, point {point.index}, seed {s}: lost with its worker ({exc}); not recorded")

    call = _call("sweep", spec, grid=dict(grid) if isinstance(grid, Mapping) else grid, seeds=seeds, set=set,
                 quick=quick)  # fmt: skip
    with ExitStack() as stack:
        folder = None if out is None else stack.enter_context(sw.holding(Path(out)))
        sp = pipeline.plan_sweep(plan, folder)
        for warning in sp.warnings:
            warnings.warn(warning, stacklevel=2)
        # a run that fails is a row that says so, as on the command line
        pipeline.execute_sweep(
            sp,
            folder,
            command=f"python: {call}",
            jobs=jobs,
            hooks=pipeline.Hooks(unsaved=unsaved, lost=lost),
        )
    for problem in problems:
        warnings.warn(problem, stacklevel=2)
    names, rows = pipeline.sweep_rows(sp, metrics)
    return SweepResult(rows, names, list(sp.records.values()))


def _shown(values: Any) -> str:
    """A grid axis's values as text for its messages (its first few)."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        return repr(values)
    head = list(itertools.islice(values, 4))
    text = ",".join(json.dumps(v, default=repr) for v in head[:3])
    return text + (",..." if len(head) > 3 else "")


def read_run(folder: PathLike) -> Result | Results:
    """What ``Result.save`` or ``nrc run`` wrote, read back: a run folder (its spec, metrics,
    claims, history and arrays) as a :class:`Result`; an experiment's folder of seed runs as one
    Result over its seeds, judged as the suite judges them; a folder of several experiments (a
    suite's output, ``Results.save``'s) as :class:`Results`. Runs are one experiment when their
    name and set-up digest agree. Shows itself in a notebook as a fresh run does."""
    folder = Path(folder)
    if artifacts.is_run(folder):
        return Result(artifacts.read_run(folder))
    found = [Result(item) for _, item, _ in pipeline.judge_folders([folder])]
    return found[0] if len(found) == 1 else Results(found)


def list_methods() -> list[dict[str, Any]]:
    """The methods a spec can name, as ``nrc list-methods --format json`` lists them."""
    from nrc_cli import listing

    return listing.current()["methods"]


def list_plants() -> list[dict[str, Any]]:
    """The plants a spec can name, as ``nrc list-plants --format json`` lists them."""
    from nrc_cli import listing

    return listing.current()["plants"]


# -- results ---------------------------------------------------------------------------------------
class Result:
    """One experiment's outcome: a run, or (``seeds``) the runs of its seeds, with its claims.

    ``metrics`` (name -> float; over several seeds their mean), ``claims`` (a list of dicts:
    metric, op, value, measured, status, ...), ``passed`` (True, False, or None while pending),
    ``history`` (learning curves, numpy arrays; over seeds the first seed's), ``arrays`` (what
    the run folder's arrays.npz holds), ``runs`` (one Result per seed), ``figures()``,
    ``save(dir)``, ``to_pandas()``."""

    def __init__(self, outcome: RunResult | Experiment, call: str | None = None) -> None:
        self._outcome = outcome
        self._call = call or "nrc_cli.read_run(...)"  # the Python call that made it, for its provenance

    # what it measured
    @property
    def spec(self) -> ExperimentSpec:
        return self._outcome.spec

    @property
    def name(self) -> str:
        return str(self.spec.name)

    @property
    def metrics(self) -> dict[str, float]:
        return dict(self._outcome.metrics)

    @property
    def claims(self) -> list[dict[str, Any]]:
        return [c.as_dict() | {"text": str(c)} for c in self._outcome.claims]

    @property
    def passed(self) -> bool | None:
        return self._outcome.passed

    @property
    def status(self) -> str:
        return self._outcome.status

    @property
    def error(self) -> str | None:
        return self._outcome.error

    @property
    def warnings(self) -> list[str]:
        return list(self._outcome.warnings)

    @property
    def runs(self) -> list[Result]:
        o = self._outcome
        return [Result(r, self._call) for r in o.runs] if isinstance(o, Experiment) else [self]

    @property
    def _first(self) -> RunResult:
        o = self._outcome
        return o.runs[0] if isinstance(o, Experiment) else o

    @property
    def history(self) -> dict[str, Any]:
        return dict(self._first.history)

    @property
    def arrays(self) -> dict[str, Any]:
        return dict(self._first.arrays)

    @property
    def run_dir(self) -> str | None:
        return self._first.run_dir

    def figures(self) -> dict[str, Any]:
        """The run's figures (matplotlib Figures, by name: reach, learning_curve, ...), as its
        run folder's PNGs; over seeds, the first seed's."""
        from nrc_cli import plots

        return plots.figures(self._first)

    def save(self, folder: PathLike = "runs") -> Path:
        """Write the run folders (one per seed) under ``folder``, as ``nrc run`` does, and return
        the run's folder (over several seeds, the experiment's: ``folder/<name>``), which
        :func:`read_run` reads back."""
        command = f"python: {self._call}.save({str(folder)!r})"
        written = [artifacts.write_run(r._first, folder, command) for r in self.runs]
        return written[0] if len(written) == 1 else written[0].parent

    def to_pandas(self):
        """The metrics as a pandas DataFrame, one row per seed (pandas is not a dependency of
        nrc: install it to use this)."""
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError("to_pandas needs pandas (pip install pandas); nrc does not depend on it") from exc
        rows = [{"seed": r.spec.seed, **r.metrics} for r in self.runs]
        return pd.DataFrame(rows).set_index("seed")

    # how it shows itself
    def __repr__(self) -> str:
        verdict = {True: "passed", False: "FAILED", None: "pending"}[self.passed]
        seeds = (
            f", seeds {self._outcome.seeds}" if isinstance(self._outcome, Experiment) else f", seed {self.spec.seed}"
        )
        what = f"{self.spec.method.kind} on {self.spec.plant.kind}"
        return f"<nrc Result {self.name}: {what}{seeds}, {self.status}, {verdict}>"

    def _repr_html_(self) -> str:
        """A notebook's view: the verdict, the claims, the metrics and the main figure."""
        verdict = {True: "passed", False: "failed", None: "pending"}[self.passed]
        colour = {True: "#1a7f37", False: "#cf222e", None: "#9a6700"}[self.passed]
        parts = [
            f"<div><b>{html.escape(self.name)}</b>: {html.escape(self.spec.method.kind)} on "
            f"{html.escape(self.spec.plant.kind)}, {html.escape(_seed_text(self._outcome))} &mdash; "
            f"<span style='color:{colour}'><b>{verdict}</b></span> ({html.escape(self.status)})</div>"
        ]
        if self.error:
            parts.append(f"<div style='color:#cf222e'>{html.escape(self.error)}</div>")
        if self._outcome.claims:
            rows = "".join(
                f"<tr><td>{html.escape(str(c))}</td><td>{_num(c.estimate)}</td><td>{html.escape(c.status)}</td></tr>"
                for c in self._outcome.claims
            )
            parts.append(f"<table><tr><th>claim</th><th>measured</th><th>status</th></tr>{rows}</table>")
        rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{_num(v)}</td></tr>" for k, v in self.metrics.items())
        parts.append(f"<details open><summary>metrics</summary><table>{rows}</table></details>")
        for w in self.warnings:
            parts.append(f"<div style='color:#9a6700'>warning: {html.escape(w)}</div>")
        figure = _main_figure(self)
        if figure is not None:
            parts.append(figure)
        return "\n".join(parts)


def _seed_text(o: RunResult | Experiment) -> str:
    return f"seeds {', '.join(map(str, o.seeds))}" if isinstance(o, Experiment) else f"seed {o.spec.seed}"


def _num(v: Any) -> str:
    if v is None:
        return "&ndash;"
    try:
        return f"{float(v):.4g}"
    except (TypeError, ValueError):
        return html.escape(str(v))


def _main_figure(result: Result) -> str | None:
    """The run's first figure as an inline PNG (none for a run that drew none)."""
    try:
        figures = result.figures()
    except Exception as exc:  # a figure that cannot be drawn must not hide the table: say why instead
        why = html.escape(f"{type(exc).__name__}: {exc}")
        return f"<div style='color:#9a6700'>the figures could not be drawn: {why}</div>"
    if not figures:
        return None
    name, fig = next(iter(figures.items()))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    data = base64.b64encode(buf.getvalue()).decode()
    return f"<div><img alt='{html.escape(name)}' src='data:image/png;base64,{data}'/></div>"


class Results(list):
    """The outcomes of a suite, in its order (a list of :class:`Result`); ``passed`` is True
    when every experiment passed; ``[name]`` finds one by name too."""

    def __getitem__(self, key):
        if isinstance(key, str):
            for r in self:
                if r.name == key:
                    return r
            raise KeyError(f"no experiment named {key!r} in these results")
        return super().__getitem__(key)

    @property
    def passed(self) -> bool | None:
        verdicts = [r.passed for r in self]
        return False if False in verdicts else (None if None in verdicts else True)

    def save(self, folder: PathLike = "runs") -> Path:
        """Write every experiment's run folders under ``folder`` (as ``nrc run --out`` does) and
        return ``folder``, which :func:`read_run` reads back as these Results."""
        for r in self:
            r.save(folder)
        return Path(folder)

    def to_pandas(self):
        """Every experiment's metrics, one row per experiment and seed."""
        import pandas as pd

        return pd.concat({r.name: r.to_pandas() for r in self}, names=["experiment"])

    def _repr_html_(self) -> str:
        rows = "".join(
            f"<tr><td>{html.escape(r.name)}</td><td>{html.escape(str(c))}</td><td>{_num(c.estimate)}</td>"
            f"<td>{html.escape(c.status)}</td></tr>"
            for r in self
            for c in r._outcome.claims
        )
        return f"<table><tr><th>experiment</th><th>claim</th><th>measured</th><th>status</th></tr>{rows}</table>"


class SweepResult:
    """A sweep's table: ``rows`` (one dict per grid point: the parameters, ``seeds_ok`` and
    ``seeds``, and each metric's ``<name>_mean``, ``_std``, ``_min``, ``_max`` over the seeds),
    ``metrics``, ``records`` (one per run)."""

    def __init__(self, rows: list[dict[str, Any]], metrics: list[str], records: list[dict[str, Any]]) -> None:
        self.rows, self.metrics, self.records = rows, metrics, records

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.rows)

    def __repr__(self) -> str:
        return f"<nrc SweepResult: {len(self.rows)} points, metrics {self.metrics}>"

    def _repr_html_(self) -> str:
        if not self.rows:
            return "<i>an empty sweep</i>"
        keys = list(self.rows[0])
        head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
        body = "".join(
            "<tr>"
            + "".join(f"<td>{_num(r[k]) if isinstance(r[k], float) else html.escape(str(r[k]))}</td>" for k in keys)
            + "</tr>"
            for r in self.rows
        )
        return f"<table><tr>{head}</tr>{body}</table>"
