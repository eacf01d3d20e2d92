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

import itertools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from nrc_cli.errors import SpecError, UsageError
from nrc_cli.results import RunResult, jsonable
from nrc_cli.spec import ExperimentSpec, _checked_key, _UniqueKeyLoader, apply_sets, read_yaml, validate_spec

#: At most this many runs in one sweep (points x seeds): beyond it a grid is almost surely a typo.
MAX_RUNS = 100_000
SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Axis:
    """One ``--grid KEY=VALUES``: a dotted spec key and the values it takes."""

    key: str
    values: tuple[Any, ...]
    text: str


def parse_grid(arg: str) -> Axis:
    """``key=v1,v2,v3`` (each a YAML scalar) or ``key=start:stop:n`` (n evenly spaced numbers,
    both ends included)."""
    where = f"--grid {arg!r}"
    key, sep, raw = arg.partition("=")
    if not sep or not raw.strip():
        raise UsageError(f"{where}: expected KEY=V1,V2,... or KEY=START:STOP:N, e.g. method.lr=0.01,0.03,0.1")
    try:
        key = _checked_key(key.strip(), where)
    except SpecError as exc:
        raise UsageError(str(exc)) from None
    parts = raw.split(":")
    if len(parts) == 3:
        try:
            start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise UsageError(f"{where}: a range is START:STOP:N with numbers and a whole N, got {raw!r}") from None
        if n < 1 or not (math.isfinite(start) and math.isfinite(stop)):
            raise UsageError(f"{where}: the range {raw!r} is empty; give N >= 1 points between finite ends")
        values = tuple(float(v) for v in np.linspace(start, stop, n)) if n > 1 else (start,)
        return Axis(key, values, arg)
    try:
        if raw.lstrip().startswith("["):  # a YAML list, for values that hold commas: [{kind: a, x: 1}, {kind: b}]
            listed = yaml.load(raw, Loader=_UniqueKeyLoader)
            if not isinstance(listed, list) or not listed:
                raise UsageError(f"{where}: a list of values is empty")
            values = tuple(listed)
        else:
            values = tuple(yaml.load(v, Loader=_UniqueKeyLoader) for v in raw.split(","))
    except yaml.YAMLError:
        raise UsageError(f"{where}: a value is not valid YAML") from None
    if any(v is None for v in values):
        raise UsageError(f"{where}: an empty value in {raw!r}")
    if len(set(map(repr, values))) != len(values):
        raise UsageError(f"{where}: a value is given twice")
    return Axis(key, values, arg)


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

    def runs(self) -> list[tuple[Point, int, ExperimentSpec]]:
        return [(p, s, p.spec.for_seed(s)) for p in self.points for s in self.seeds]

    def identity(self) -> dict[str, Any]:
        """What makes two sweeps the same (``sweep.json``; ``--resume`` checks it)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "spec": json.loads(self.base.model_dump_json()),
            "grid": [{"key": a.key, "values": list(a.values)} for a in self.axes],
            "seeds": self.seeds,
        }


def build(path: str | os.PathLike, grid: list[str], seeds: int | None, sets: list[tuple[str, Any, str]] = ()) -> Sweep:
    """The sweep of the experiment in ``path`` over ``grid`` (``--grid`` arguments) and
    ``seeds`` seeds (the spec's seed and the ones after it; default the spec's own seeds).
    Every point is validated; problems are one line each, blamed on the ``--grid`` that made
    them, with did-you-mean for an unknown key."""
    path = Path(path)
    data = read_yaml(path)
    if "experiments" in data:
        raise UsageError(f"{path}: is a suite; a sweep is of one experiment (name one of its config files)")
    if not grid:
        raise UsageError("give at least one --grid KEY=VALUES to sweep")
    axes = [parse_grid(g) for g in grid]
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
    sweep = Sweep(base, axes, seed_list)
    combos = list(itertools.product(*(a.values for a in axes)))
    if len(combos) * len(seed_list) > MAX_RUNS:
        raise UsageError(f"the sweep would make {len(combos) * len(seed_list):,} runs, more than {MAX_RUNS:,}")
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


def start(folder: Path, sweep: Sweep, resume: bool) -> dict[str, dict]:
    """Prepare the sweep folder; with ``resume``, check it is this sweep's and return the runs it
    already holds (key -> record). A folder of another sweep, or not a sweep's, is a UsageError."""
    ident = sweep.identity()
    head, lines = folder / "sweep.json", folder / "sweep.jsonl"
    if resume:
        if not head.is_file():
            raise UsageError(f"--resume {folder}: not a sweep folder (no sweep.json); give the --out of a sweep")
        try:
            old = json.loads(head.read_text())
        except (OSError, ValueError):
            raise UsageError(f"--resume {folder}: sweep.json cannot be read") from None
        if old != json.loads(json.dumps(ident, default=str)):
            raise UsageError(f"--resume {folder}: that folder holds another sweep (its spec, grid or seeds differ)")
        return read_records(lines)
    if lines.exists() and lines.stat().st_size:
        raise UsageError(f"--out {folder}: already holds a sweep; use --resume {folder} to go on with it")
    folder.mkdir(parents=True, exist_ok=True)
    tmp = head.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(ident, indent=2, default=str) + "\n")
    os.replace(tmp, head)
    return {}


def read_records(path: Path) -> dict[str, dict]:
    """The finished runs of ``sweep.jsonl`` (a last line cut short by a crash is left out)."""
    out: dict[str, dict] = {}
    if not path.exists():
        return out
    for line in path.read_text().splitlines():
        try:
            rec = json.loads(line)
            out[run_key(rec["params"], rec["seed"])] = rec
        except (ValueError, KeyError, TypeError):
            continue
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
    rows = []
    for p in sweep.points:
        recs = [records.get(run_key(p.params, s)) for s in sweep.seeds]
        ok = [r for r in recs if r and r["status"] == "ok"]
        row: dict[str, Any] = dict(p.params)
        row["seeds_ok"], row["seeds"] = len(ok), len(sweep.seeds)
        for m in metrics:
            v = np.array([r["metrics"].get(m) for r in ok if r["metrics"].get(m) is not None], float)
            stats = (v.mean(), v.std(), v.min(), v.max()) if v.size else (math.nan,) * 4
            for name, x in zip(("mean", "std", "min", "max"), stats, strict=True):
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
            path = folder / f"{m}-vs-{axis.key.replace('.', '_')}.png"
            tmp = path.with_suffix(".tmp.png")
            fig.savefig(tmp, dpi=100)
            plt.close(fig)
            os.replace(tmp, path)
            written.append(path)
    return written


def _short(v: Any) -> str:
    """A grid value for a label: a mapping as its values (``hopfield-map/hebb``), else as is."""
    return "/".join(str(x) for x in v.values()) if isinstance(v, dict) else str(v)
