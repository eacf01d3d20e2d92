"""Sweeps: one experiment over a grid of settings and several seeds (``nrc sweep``).

Every grid point times every seed is an independent run. A sweep folder holds:

- ``sweep.json``: what was swept (the spec as resolved, the grid, the seeds), written first;
- ``sweep.jsonl``: one line per finished run (its point, seed, status, error, metrics),
  appended and flushed as each finishes, so a crash loses only the runs in flight and
  ``--resume`` reruns nothing finished;
- ``runs/``: each run's folder, as ``nrc run`` writes it (figures unless ``--no-figures``);
- ``<metric>-vs-<parameter>.png``: each chosen metric against each swept parameter, the mean
  over the seeds with their spread (min to max).
"""

from __future__ import annotations

import io
import itertools
import json
import math
import os
import re
from collections.abc import Iterable, Sized
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError
from pydantic import Field as PydField

from nrc_cli.artifacts import Metrics, Number
from nrc_cli.confidence import mean_interval
from nrc_cli.errors import SpecError, SweepFolderError, UsageError
from nrc_cli.files import FileProblem, folder_inside, read_text, write_inside
from nrc_cli.results import RunResult, jsonable
from nrc_cli.spec import ExperimentSpec, _checked_key, apply_sets, read_yaml, validate_spec, yaml_value

#: At most this many runs in one sweep (points x seeds): beyond it a grid is almost surely a typo.
MAX_RUNS = 100_000
SCHEMA_VERSION = 2  # 2: whether the runs are quick ones


@dataclass(frozen=True)
class Axis:
    """One ``--grid KEY=VALUES``: a dotted spec key and the values it takes."""

    key: str
    values: tuple[Any, ...]
    text: str


#: Keys a grid may not sweep, and why: the sweep sets them itself.
NOT_SWEPT = {
    "seed": "the seeds are the sweep's own: give --seeds N (the spec's seed and the ones after it)",
    "seeds": "the seeds are the sweep's own: give --seeds N (the spec's seed and the ones after it)",
    "name": "each point's run is named by the sweep (<spec>-p<index>)",
}
#: START:STOP:N, N evenly spaced numbers from START to STOP.
RANGE = re.compile(r"^\s*([-+]?[0-9.][0-9._eE+-]*)\s*:\s*([-+]?[0-9.][0-9._eE+-]*)\s*:\s*([0-9_]+)\s*$")


def axis(key: str, values: Iterable[Any], text: str) -> Axis:
    """An axis of the grid: ``key`` swept over ``values`` (any sequence, or an iterable that is
    read up to MAX_RUNS + 1 values); refused in one line if the key is one the sweep sets
    itself, or the values are none, too many, or given twice."""
    where = f"--grid {text!r}" if len(text) <= 80 else f"--grid {text[:77] + '...'!r}"
    try:
        key = _checked_key(str(key).strip(), where)
    except SpecError as exc:
        raise UsageError(str(exc)) from None
    if (why := NOT_SWEPT.get(key.split(".")[0])) is not None:
        raise UsageError(f"{where}: {key} cannot be swept: {why}")
    n = len(values) if isinstance(values, Sized) else None
    if n is None or n <= MAX_RUNS:
        values = tuple(itertools.islice(values, MAX_RUNS + 1))
        n = len(values)
    if n > MAX_RUNS:
        raise UsageError(
            f"{where}: {n if n <= MAX_RUNS + 1 else f'{n:,}'} values or more; a sweep makes at most {MAX_RUNS:,} runs"
        )
    if not n:
        raise UsageError(f"{where}: no values to sweep")
    if any(v is None for v in values):
        raise UsageError(f"{where}: an empty value")
    if len({json.dumps(v, sort_keys=True, default=repr) for v in values}) != n:
        raise UsageError(f"{where}: a value is given twice")
    return Axis(key, tuple(values), text)


def parse_grid(arg: str) -> Axis:
    """``key=v1,v2,v3`` (each a YAML value), ``key=[v1, v2]`` (a YAML list, for values that
    hold commas or colons: ``method=[{kind: a, x: 1}, {kind: b}]``), or ``key=start:stop:n``
    (n evenly spaced numbers, both ends included)."""
    where = f"--grid {arg!r}" if len(arg) <= 80 else f"--grid {arg[:77] + '...'!r}"
    key, sep, raw = arg.partition("=")
    if not sep or not raw.strip():
        raise UsageError(f"{where}: expected KEY=V1,V2,... or KEY=START:STOP:N, e.g. method.lr=0.01,0.03,0.1")
    try:
        if raw.lstrip().startswith("["):
            listed = yaml_value(raw, where)
            if not isinstance(listed, list):
                raise UsageError(f"{where}: expected a YAML list of values, [v1, v2, ...]")
            return axis(key, listed, arg)
        if m := RANGE.match(raw):
            try:
                start, stop, n = float(m[1]), float(m[2]), int(m[3])
            except ValueError:
                raise UsageError(f"{where}: a range is START:STOP:N with numbers and a whole N, got {raw!r}") from None
            if n < 1 or not (math.isfinite(start) and math.isfinite(stop)):
                raise UsageError(f"{where}: the range {raw!r} is empty; give N >= 1 points between finite ends")
            if n > MAX_RUNS:
                raise UsageError(f"{where}: {n:,} points; a sweep makes at most {MAX_RUNS:,} runs")
            return axis(key, [float(v) for v in np.linspace(start, stop, n)] if n > 1 else [start], arg)
        return axis(key, [yaml_value(v, where) for v in raw.split(",")], arg)
    except SpecError as exc:
        raise UsageError("\n".join(exc.problems)) from None


@dataclass
class Point:
    """A grid point: its index, its settings, and the spec it makes (named ``<spec>-p<index>``)."""

    index: int
    params: dict[str, Any]
    spec: ExperimentSpec


@dataclass
class Sweep:
    """The spec, the grid, the seeds, and the runs to make."""

    base: ExperimentSpec
    axes: list[Axis]
    seeds: list[int]
    points: list[Point] = field(default_factory=list)
    quick: bool = False

    def runs(self) -> list[tuple[Point, int, ExperimentSpec]]:
        return [(p, s, p.spec.for_seed(s)) for p in self.points for s in self.seeds]

    def identity(self) -> dict[str, Any]:
        """What makes two sweeps the same (``sweep.json``; ``--resume`` checks it)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "spec": json.loads(self.base.model_dump_json()),
            "grid": [{"key": a.key, "values": list(a.values)} for a in self.axes],
            "seeds": self.seeds,
            "quick": self.quick,
        }


def build(
    path: str | os.PathLike,
    grid: list[str | Axis],
    seeds: int | None,
    sets: list[tuple[str, Any, str]] = (),
    quick: bool = False,
) -> Sweep:
    """The sweep of the experiment in ``path`` over ``grid`` (``--grid`` arguments, or axes
    made by :func:`axis`) and ``seeds`` seeds (the spec's seed and the ones after it; default
    the spec's own seeds), at each method's quick budget with ``quick``. The number of runs is
    checked before any point is made; every point is validated; problems are one line each,
    blamed on the ``--grid`` that made them, with did-you-mean for an unknown key."""
    path = Path(path)
    data = read_yaml(path)
    if "experiments" in data:
        raise UsageError(f"{path}: is a suite; a sweep is of one experiment (name one of its config files)")
    if not grid:
        raise UsageError("give at least one --grid KEY=VALUES to sweep")
    axes = [g if isinstance(g, Axis) else parse_grid(g) for g in grid]
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise UsageError(f"--grid: {next(k for k in keys if keys.count(k) > 1)} is swept twice")
    if seeds is not None and not 1 <= seeds <= 1000:
        raise UsageError(f"--seeds {seeds}: give 1..1000 seeds")
    data = apply_sets(data, [(k, v) for k, v, _ in sets], str(path))
    data.setdefault("name", path.stem)
    base = validate_spec(data, str(path), [(k, origin) for k, _, origin in sets])
    first = base.seed if base.seed is not None else 1
    seed_list = list(range(first, first + seeds)) if seeds else (base.seed_list() or [first])
    base = base.model_copy(update={"seeds": None, "seed": seed_list[0]})
    sweep = Sweep(base, axes, seed_list, quick=quick)
    runs = math.prod(len(a.values) for a in axes) * len(seed_list)
    if runs > MAX_RUNS:
        sizes = " x ".join(f"{len(a.values):,}" for a in axes)
        raise UsageError(
            f"the sweep would make {runs:,} runs ({sizes} points x {len(seed_list)} seeds), more than {MAX_RUNS:,}"
        )
    combos = itertools.product(*(a.values for a in axes))
    problems: list[str] = []
    for i, combo in enumerate(combos):
        params = dict(zip(keys, combo, strict=True))
        point = apply_sets(data, list(params.items()), str(path))
        point["name"] = f"{base.name}-p{i:03d}"
        point["seeds"], point["seed"] = None, seed_list[0]
        blame = [(a.key, f"--grid {a.text}") for a in axes] + [(k, origin) for k, _, origin in sets]
        try:
            sweep.points.append(Point(i, params, validate_spec(point, str(path), blame)))
        except SpecError as exc:
            problems.extend(p for p in exc.problems if p not in problems)
    if problems:
        raise SpecError(problems)
    return sweep


# -- the sweep folder ---------------------------------------------------------------------------------
def run_key(params: dict[str, Any], seed: int) -> str:
    return json.dumps([params, seed], sort_keys=True, default=str)


class _File(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class GridAxis(_File):
    key: str
    values: list[Any] = PydField(min_length=1)


class SweepFile(_File):
    """sweep.json: what was swept (``Sweep.identity``), written first."""

    schema_version: int
    spec: dict[str, Any]
    grid: list[GridAxis] = PydField(min_length=1)
    seeds: list[int] = PydField(min_length=1)
    quick: bool = False


class SweepLine(_File):
    """A line of sweep.jsonl: one finished run (``record``)."""

    point: int
    params: dict[str, Any]
    seed: int
    status: Literal["ok", "diverged", "collapsed", "stalled", "error"]
    error: str | None
    metrics: Metrics
    wall_s: Number
    run_dir: str | None


#: The largest sweep.json or sweep.jsonl read back.
MAX_FILE_BYTES = 512 * 2**20


def _damaged(path: Path, exc: ValidationError, line: int | None = None) -> SweepFolderError:
    err = exc.errors(include_url=False)[0]
    where = ".".join(str(p) for p in err["loc"]) or "top level"
    shown = repr(err.get("input"))
    shown = shown if len(shown) <= 60 else shown[:57] + "..."
    at = f"{path}:{line}" if line else str(path)
    return SweepFolderError(at, f"{where}: {err['msg'][0].lower() + err['msg'][1:]}, got {shown}")


def read_sweep(folder: Path) -> SweepFile:
    """A sweep folder's sweep.json, validated; SweepFolderError naming the file and the problem."""
    head = folder / "sweep.json"
    try:
        data = json.loads(read_text(head, MAX_FILE_BYTES, "sweep.json"))
    except FileProblem as exc:
        raise SweepFolderError(head, exc.problem) from None
    except ValueError as exc:
        raise SweepFolderError(head, f"is not JSON: {exc}") from None
    if isinstance(data, dict) and data.get("schema_version") not in (None, SCHEMA_VERSION):
        raise SweepFolderError(head, f"was written by another version of nrc (schema {data['schema_version']!r})")
    try:
        return SweepFile.model_validate(data)
    except ValidationError as exc:
        raise _damaged(head, exc) from None


def start(folder: Path, sweep: Sweep, resume: bool) -> dict[str, dict]:
    """Prepare the sweep folder; with ``resume``, check it is this sweep's and return the runs it
    already holds (key -> record). A folder of another sweep, or not a sweep's, is a UsageError.
    Call it holding the folder (:func:`holding`)."""
    ident = json.loads(json.dumps(sweep.identity(), default=str))
    head, lines = folder / "sweep.json", folder / "sweep.jsonl"
    if resume:
        if not head.is_file():
            raise UsageError(f"--resume {folder}: not a sweep folder (no sweep.json); give the --out of a sweep")
        old = read_sweep(folder).model_dump()
        if {**old, "quick": ident["quick"]} == ident and old["quick"] != ident["quick"]:
            flag = "with --quick" if old["quick"] else "without --quick"
            raise UsageError(f"--resume {folder}: its runs were made {flag} (each method's budget); resume it {flag}")
        if old != ident:
            raise UsageError(f"--resume {folder}: that folder holds another sweep (its spec, grid or seeds differ)")
        return read_records(lines)
    if lines.exists() and lines.stat().st_size:
        raise UsageError(f"--out {folder}: already holds a sweep; use --resume {folder} to go on with it")
    SweepFile.model_validate(ident)  # what is written is what read_sweep takes back
    write_inside(folder, "sweep.json", json.dumps(ident, indent=2) + "\n")
    return {}


@contextmanager
def holding(folder: Path):
    """Hold the sweep folder while runs are recorded in it: a second sweep into the same folder
    at the same time is refused (its records would be interleaved with this one's). The hold is
    a file naming this process; one left by a process that no longer runs is taken over."""
    try:
        folder = folder_inside(folder)
        folder_inside(folder, "runs")  # where its run folders go: inside it, whatever link was planted
    except FileProblem as exc:
        raise UsageError(f"--out {exc}") from None
    lock = folder / ".sweep.lock"
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o644)
            break
        except FileExistsError:
            try:
                pid = int(lock.read_text().strip() or 0)
            except (OSError, ValueError):
                pid = 0
            if pid and pid != os.getpid() and _running(pid):
                raise UsageError(
                    f"--out {folder}: another sweep (process {pid}) is recording in this folder; wait for it to "
                    "end, or give another --out"
                ) from None
            lock.unlink(missing_ok=True)  # left by a sweep that was killed
    else:
        raise UsageError(f"--out {folder}: cannot take the folder's hold ({lock})")
    with os.fdopen(fd, "w") as fh:
        fh.write(f"{os.getpid()}\n")
    try:
        yield folder
    finally:
        lock.unlink(missing_ok=True)


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def read_records(path: Path) -> dict[str, dict]:
    """The finished runs of ``sweep.jsonl``, each line validated (a last line cut short by a
    crash is left out; any other damaged line is a SweepFolderError naming it)."""
    out: dict[str, dict] = {}
    if not path.exists():
        return out
    try:
        text = read_text(path, MAX_FILE_BYTES, "sweep.jsonl")
    except FileProblem as exc:
        raise SweepFolderError(path, exc.problem) from None
    lines = text.split("\n")
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            rec = SweepLine.model_validate_json(line).model_dump()
        except ValidationError as exc:
            cut = n == len(lines) or any(e["type"] == "json_invalid" for e in exc.errors())
            if cut:  # a line the machine did not finish writing (append ends it before the next)
                continue
            raise _damaged(path, exc, n) from None
        out[run_key(rec["params"], rec["seed"])] = rec
    return out


def record(point: Point, seed: int, result: RunResult | BaseException) -> dict[str, Any]:
    """A run's line of ``sweep.jsonl``: its result, or the error it raised."""
    if isinstance(result, BaseException):
        return {
            "point": point.index,
            "params": point.params,
            "seed": seed,
            "status": "error",
            "error": f"{type(result).__name__}: {result}",
            "metrics": {},
            "wall_s": 0.0,
            "run_dir": None,
        }
    return {
        "point": point.index,
        "params": point.params,
        "seed": seed,
        "status": result.status,
        "error": result.error,
        "metrics": jsonable(result.metrics),
        "wall_s": result.wall_s,
        "run_dir": result.run_dir,
    }


def append(path: Path, rec: dict[str, Any]) -> None:
    """One line, appended and flushed to the disk before the next run is recorded. A last line
    cut short (the machine went down while writing it) is ended first, so it stays one bad line
    that :func:`read_records` leaves out, not the start of this one."""
    SweepLine.model_validate(json.loads(json.dumps(rec, default=str)))  # what read_records takes back
    with path.open("a+b") as fh:
        fh.seek(0, os.SEEK_END)
        cut = False
        if fh.tell():
            fh.seek(-1, os.SEEK_END)
            cut = fh.read(1) != b"\n"
        fh.write((b"\n" if cut else b"") + (json.dumps(rec, default=str) + "\n").encode())
        fh.flush()
        os.fsync(fh.fileno())


# -- aggregation ------------------------------------------------------------------------------------
def aggregate(sweep: Sweep, records: dict[str, dict], metrics: list[str]) -> list[dict[str, Any]]:
    """Per grid point: its settings, how many seeds finished ok, and each metric's mean, std,
    min and max over those seeds."""
    return aggregate_points([p.params for p in sweep.points], sweep.seeds, records, metrics)


def aggregate_points(
    points: list[dict[str, Any]], seeds: list[int], records: dict[str, dict], metrics: list[str]
) -> list[dict[str, Any]]:
    """:func:`aggregate` over grid points given by their settings (a sweep read back from its
    folder has no specs): each metric's mean, std, min and max over the seeds that finished ok,
    and ``low``/``high``, the 95% interval of its mean (:func:`nrc_cli.confidence.mean_interval`);
    NaN where no seed of a point finished ok (the interval: where fewer than two did)."""
    rows = []
    for params in points:
        recs = [records.get(run_key(params, s)) for s in seeds]
        ok = [r for r in recs if r and r["status"] == "ok"]
        row: dict[str, Any] = dict(params)
        row["seeds_ok"], row["seeds"] = len(ok), len(seeds)
        for m in metrics:
            v = np.array([r["metrics"].get(m) for r in ok if r["metrics"].get(m) is not None], float)
            stats = (v.mean(), v.std(), v.min(), v.max(), *mean_interval(m, v)) if v.size else (math.nan,) * 6
            for name, x in zip(("mean", "std", "min", "max", "low", "high"), stats, strict=True):
                row[f"{m}_{name}"] = float(x)
        rows.append(row)
    return rows


def default_metrics(sweep: Sweep, records: dict[str, dict]) -> list[str]:
    """The metrics a sweep reports by default: those the spec claims something about, else the
    first three the runs measured."""
    if sweep.base.expect:
        return list(sweep.base.expect)
    seen = dict.fromkeys(m for r in records.values() for m in r.get("metrics", {}))
    return list(seen)[:3]


def plot(sweep: Sweep, rows: list[dict[str, Any]], metrics: list[str], folder: Path) -> list[Path]:
    """``<metric>-vs-<parameter>.png`` for each metric and swept parameter: the mean over the
    seeds against the parameter, one line per setting of the other parameters, bars from the
    seeds' min to max."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for m in metrics:
        for axis in sweep.axes:
            others = [a.key for a in sweep.axes if a.key != axis.key]
            numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in axis.values)
            fig, ax = plt.subplots(figsize=(6, 4))
            groups: dict[str, list[dict]] = {}
            for r in rows:  # a line per setting of the other parameters (settings may be mappings)
                groups.setdefault(json.dumps([r[k] for k in others], sort_keys=True, default=str), []).append(r)
            for group in list(groups.values())[:8]:
                label = [group[0][k] for k in others]
                group = sorted(group, key=lambda r: axis.values.index(r[axis.key]))
                x = [r[axis.key] if numeric else axis.values.index(r[axis.key]) for r in group]
                mean = np.array([r[f"{m}_mean"] for r in group])
                lo, hi = (
                    mean - np.array([r[f"{m}_min"] for r in group]),
                    np.array([r[f"{m}_max"] for r in group]) - mean,
                )
                name = ", ".join(f"{k}={_short(v)}" for k, v in zip(others, label, strict=True)) or None
                ax.errorbar(x, mean, yerr=[lo, hi], marker="o", capsize=3, label=name)
            if not numeric:
                ax.set_xticks(range(len(axis.values)), [_short(v) for v in axis.values], fontsize=7)
            ax.set_xlabel(axis.key)
            ax.set_ylabel(m)
            ax.set_title(f"{sweep.base.name}\nmean over {len(sweep.seeds)} seeds, bars from min to max", fontsize=9)
            if len(groups) > 1:
                ax.legend(fontsize=7)
            fig.tight_layout()
            buf = io.BytesIO()
            fig.savefig(buf, format="png", dpi=100)
            plt.close(fig)
            written.append(write_inside(folder, f"{m}-vs-{axis.key.replace('.', '_')}.png", buf.getvalue()))
    return written


def _short(v: Any) -> str:
    """A grid value for a label: a mapping as its values (``hopfield-map/hebb``), else as is."""
    return "/".join(str(x) for x in v.values()) if isinstance(v, dict) else str(v)
