"""Run folders: ``runs/<name>/<YYYYmmdd-HHMMSS>-s<seed>/`` written atomically, and read back.

Everything is written into a hidden temporary folder beside the final one and renamed into
place at the end, so an interrupted run leaves no folder that looks finished (and a user's
earlier runs are never touched: a name clash gets a ``-2``, ``-3`` suffix). A run killed
outright (SIGKILL, a power cut) leaves its hidden ``.tmp-*`` folder behind; the next run of the
same name removes those older than a day.

:func:`read_run` reads a folder back and raises :class:`~nrc_cli.errors.RunFolderError`, naming
the file and what is wrong with it, for anything it cannot trust.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import shutil
import time
import uuid
from collections.abc import Iterable
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    RootModel,
    Strict,
    StrictBool,
    StrictInt,
    StrictStr,
    ValidationError,
    model_validator,
)

from nrc_cli.errors import RunFolderError, UsageError
from nrc_cli.files import FileProblem, folder_inside, read_bytes, read_text
from nrc_cli.results import Claim, RunResult, jsonable, upgrade_claim
from nrc_cli.spec import ExperimentSpec, format_errors, setup_digest

#: A hidden temporary folder older than this is a leftover of a killed run, not one under way.
STALE_S = 24 * 3600

FILES = (
    "spec.yaml",
    "command.txt",
    "versions.json",
    "provenance.json",
    "metrics.json",
    "timings.json",
    "result.json",
    "history.csv",
    "arrays.npz",
)
#: What a finished run folder holds (``arrays.npz`` too when the run produced arrays): the one
#: definition of a run folder, for reading one back, comparing, reporting and resuming.
RUN_FILES = ("result.json", "metrics.json", "spec.yaml", "versions.json", "history.csv")


def is_run(folder: str | os.PathLike) -> bool:
    """Whether ``folder`` is a finished run folder (it holds every file of RUN_FILES)."""
    return all((Path(folder) / f).is_file() for f in RUN_FILES)


RunKey = tuple[str, str, int | None]


def find_runs(root: Path, what: str = "", skipped: list[str] | None = None) -> dict[RunKey, Path]:
    """(experiment, set-up digest, seed) -> run folder, for a run folder, a folder of them (a
    suite's output, two levels down at most) or a sweep folder (its ``runs/``); of several runs
    of one experiment, set-up and seed, the newest. A path that is neither is a UsageError
    naming it; a damaged result.json a RunFolderError naming it. A folder that holds some of a
    run's files but not all is not a finished run: it is left out, and said in ``skipped``."""
    label = f"{what}: {root}" if what else str(root)
    if not root.is_dir():
        what = "is a file, not a run folder" if root.exists() else "no such folder"
        raise UsageError(f"{label}: {what} (nor a suite's output or a sweep folder)")
    base = root / "runs" if (root / "sweep.json").is_file() and (root / "runs").is_dir() else root
    inside = [base] if is_run(base) else sorted(base.glob("*/*")) + sorted(base.glob("*"))
    candidates = [p for p in inside if is_run(p)]
    for p in inside:
        if p.is_dir() and not is_run(p) and any((p / f).is_file() for f in RUN_FILES):
            if skipped is not None:
                skipped.append(f"{p}: left out: no {' or '.join(f for f in RUN_FILES if not (p / f).is_file())}")
    if not candidates:
        raise UsageError(
            f"{label}: not a run folder, a suite's output or a sweep folder (no metrics.json, result.json)"
        )
    out: dict[RunKey, Path] = {}
    for folder in sorted(candidates, key=lambda p: p.name):
        summary = read_summary(folder)
        out[(summary.name, summary.digest or digest_of(folder), summary.seed)] = folder  # the newest wins
    return out


def digest_of(folder: Path) -> str:
    """The set-up digest of a run saved before result.json held it, from its spec.yaml."""
    return setup_digest(read_spec(folder))


def labels(keys: Iterable[tuple[str, str]]) -> dict[tuple[str, str], str]:
    """What an experiment of a set-up is called where runs of several set-ups meet: its name,
    or, where one name has several set-ups, the name with the digest's first 8 digits."""
    keys = list(dict.fromkeys(keys))
    setups: dict[str, int] = {}
    for name, _ in keys:
        setups[name] = setups.get(name, 0) + 1
    return {(name, d): name if setups[name] == 1 else f"{name} [{d[:8]}]" for name, d in keys}


# -- the files of a run folder, as one model each: what writes a file checks it, what reads it back
#    validates it, so a damaged file is one sentence naming it ------------------------------------
Number = Annotated[float, Strict(), Field(allow_inf_nan=False)]
#: A metric as metrics.json and result.json hold it: a finite number, or null (not measured).
Metrics = dict[str, Number | None]


class ResultFile(BaseModel):
    """result.json: a run's summary (``RunResult.summary``), the stable shape of ``--format json``.
    Each value strictly of its type (a metric is a number, not text that reads as one)."""

    model_config = ConfigDict(extra="forbid")

    schema_version: StrictInt
    name: StrictStr
    digest: StrictStr = ""  # absent before schema 4: read_run works it out from spec.yaml
    method: StrictStr
    plant: StrictStr
    seed: StrictInt | None
    seeds: list[StrictInt]
    status: Literal["ok", "diverged", "collapsed", "stalled"]
    error: StrictStr | None
    passed: StrictBool | None
    quick: StrictBool = False
    metrics: Metrics
    claims: list[Claim]
    warnings: list[StrictStr] = Field(default_factory=list)
    timings: dict[str, Number | None] = Field(default_factory=dict)
    run_dir: StrictStr | None
    wall_s: Number

    @model_validator(mode="before")
    @classmethod
    def _schema_2(cls, data: Any) -> Any:
        """A run saved before schema 3 names a claim's threshold ``value`` and its estimate ``measured``."""
        if isinstance(data, dict) and isinstance(data.get("claims"), list):
            return {**data, "claims": [upgrade_claim(c) for c in data["claims"]]}
        return data


def _checked(model, data: Any, path: Path):
    """``data`` validated by ``model``, or a RunFolderError naming the file and the first problem."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        where = ".".join(str(p) for p in err["loc"]) or "top level"
        value = err.get("input")
        shown = repr(value) if len(repr(value)) <= 60 else repr(value)[:57] + "..."
        raise RunFolderError(path, f"{where}: {err['msg'][0].lower() + err['msg'][1:]}, got {shown}") from None


class MetricsFile(RootModel[Metrics]):
    """metrics.json: metric name -> a finite number or null."""

    model_config = ConfigDict(strict=True)


def to_json(obj: Any) -> str:
    return json.dumps(jsonable(obj), indent=2, sort_keys=True) + "\n"


def spec_yaml(spec: ExperimentSpec) -> str:
    """The resolved spec as YAML (every default written out), loadable by ``nrc run``."""
    return yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False)


def check_writable(out: str | os.PathLike) -> None:
    """Make sure run folders can be written under ``out`` (created if need be) before any work
    is done; raises OSError (or FileProblem) saying why not."""
    out = folder_inside(out)
    probe = out / f".nrc-write-test-{uuid.uuid4().hex[:8]}"
    probe.write_bytes(b"")
    probe.unlink()


def remove_stale(parent: Path, now: float | None = None) -> list[Path]:
    """Remove the hidden temporary folders under ``parent`` (``runs/<name>/``) older than a day:
    what killed runs left. Returns what was removed."""
    now = time.time() if now is None else now
    removed = []
    for tmp in parent.glob(".tmp-*"):
        try:
            if tmp.is_dir() and now - tmp.stat().st_mtime > STALE_S:
                shutil.rmtree(tmp)
                removed.append(tmp)
        except OSError:
            continue  # another process's, or not ours to remove: leave it
    return removed


def write_run(result: RunResult, out: str | os.PathLike, command: str, *, figures: bool = True) -> Path:
    """Write the run folder for ``result`` under ``out`` and return its path."""
    parent = folder_inside(out, str(result.spec.name))  # inside out, whatever links were planted there
    result.cleaned = remove_stale(parent)
    stem = f"{time.strftime('%Y%m%d-%H%M%S')}-{result.digest[:8] or 'run'}-s{result.spec.seed}"
    tmp = parent / f".tmp-{stem}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        _write_contents(result, tmp, command, figures)
        return _rename_free(result, tmp, parent, stem)
    except BaseException:  # a failed or interrupted save leaves nothing of itself behind
        result.run_dir = None
        shutil.rmtree(tmp, ignore_errors=True)
        with contextlib.suppress(OSError):  # the experiment's folder, if this was to be its first run
            parent.rmdir()
        raise


def _rename_free(result: RunResult, tmp: Path, parent: Path, stem: str) -> Path:
    """Rename the finished temporary folder to the first free name; ``result.json`` (which
    records the folder's own path) is written just before, so it is always right."""
    for n in range(1, 1000):
        final = parent / (stem if n == 1 else f"{stem}-{n}")
        if final.exists():
            continue
        result.run_dir = str(final)
        summary = jsonable(result.summary())
        ResultFile.model_validate(summary)  # what is written is what read_run takes back
        (tmp / "result.json").write_text(to_json(summary))
        try:
            os.rename(tmp, final)
            return final
        except OSError:
            if not final.exists():
                raise
    raise OSError(f"no free run folder name under {parent} for {stem}")


def _write_contents(result: RunResult, folder: Path, command: str, figures: bool) -> None:
    (folder / "spec.yaml").write_text(spec_yaml(result.spec))
    (folder / "command.txt").write_text(command + "\n")
    (folder / "versions.json").write_text(to_json(result.versions))
    (folder / "provenance.json").write_text(to_json({**result.provenance, "command": command}))
    metrics = jsonable(result.metrics)
    MetricsFile.model_validate(metrics)  # what is written is what read_metrics takes back
    (folder / "metrics.json").write_text(to_json(metrics))
    (folder / "timings.json").write_text(to_json({"wall_s": result.wall_s, **result.timings}))
    write_history(result.history, folder / "history.csv")
    if result.arrays:
        np.savez_compressed(folder / "arrays.npz", **result.arrays)
    if figures:
        from nrc_cli import plots  # matplotlib is imported where a figure is drawn, not with nrc

        for name, fig in plots.figures(result).items():
            fig.savefig(folder / f"{name}.png", dpi=110)
        for name, write in plots.animations(result).items():
            write(folder / f"{name}.gif")


def write_history(history: dict[str, np.ndarray], path: Path) -> None:
    """Learning curves as CSV columns (all columns have one row per record)."""
    columns = list(history)
    lengths = {len(history[c]) for c in columns}
    if len(lengths) > 1:
        raise ValueError(f"history columns differ in length: {sorted(lengths)}")
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for row in zip(*(np.asarray(history[c]).tolist() for c in columns), strict=True):
            writer.writerow(row)


#: The largest file of a run folder nrc reads back (arrays.npz is read by numpy, checked apart).
MAX_FILE_BYTES = 256 * 2**20


def read_summary(folder: str | os.PathLike) -> ResultFile:
    """A run folder's result.json, validated; RunFolderError naming the file and what is wrong."""
    path = Path(folder) / "result.json"
    return _checked(ResultFile, _json(path), path)


def read_metrics(folder: str | os.PathLike) -> dict[str, float | None]:
    """A run folder's metrics.json, validated; RunFolderError naming the file and what is wrong."""
    path = Path(folder) / "metrics.json"
    data = _json(path)
    if not isinstance(data, dict):
        raise RunFolderError(path, "does not hold a JSON object of metrics")
    return _checked(MetricsFile, data, path).root


def read_run(folder: str | os.PathLike) -> RunResult:
    """Read a finished run folder back into a RunResult (for reports and comparisons). Anything
    missing, unreadable or of the wrong shape raises RunFolderError naming the file."""
    folder = Path(folder)
    if not folder.is_dir():
        raise RunFolderError(folder, "is not a folder")
    for name in RUN_FILES:
        if not (folder / name).is_file():
            raise RunFolderError(folder / name, "is missing: not a finished run folder")
    summary = read_summary(folder)
    spec = read_spec(folder)
    versions = _json(folder / "versions.json")
    if not isinstance(versions, dict):
        raise RunFolderError(folder / "versions.json", "does not hold a JSON object")
    arrays = folder / "arrays.npz"
    return RunResult(
        spec=spec,
        metrics={k: (float("nan") if v is None else float(v)) for k, v in summary.metrics.items()},
        claims=list(summary.claims),
        history=_read(folder / "history.csv", _history),
        arrays=_read(arrays, _arrays) if arrays.exists() or arrays.is_symlink() else {},
        timings={k: v for k, v in summary.timings.items() if v is not None},
        versions=versions,
        wall_s=float(summary.wall_s),
        status=summary.status,
        error=summary.error,
        quick=summary.quick,
        run_dir=str(folder),
        warnings=list(summary.warnings),
        digest=summary.digest or setup_digest(spec),
        provenance=_provenance(folder),
    )


def read_spec(folder: str | os.PathLike) -> ExperimentSpec:
    """A run folder's spec.yaml, validated as a saved spec (retired keys of older runs dropped);
    RunFolderError naming the file and what is wrong."""
    spec_path = Path(folder) / "spec.yaml"
    data = _read(spec_path, lambda p: yaml.safe_load(_text(p)))
    if not isinstance(data, dict):
        raise RunFolderError(spec_path, "does not hold a spec (a mapping)")
    try:
        return ExperimentSpec.model_validate(data, context={"saved": True})
    except ValidationError as exc:
        raise RunFolderError(spec_path, f"is not a valid spec: {format_errors(exc, ExperimentSpec)[0]}") from None


def _provenance(folder: Path) -> dict[str, Any]:
    """provenance.json (absent in folders saved before it was written: empty)."""
    path = folder / "provenance.json"
    if not path.exists():
        return {}
    data = _json(path)
    if not isinstance(data, dict):
        raise RunFolderError(path, "does not hold a JSON object")
    return data


def _bytes(path: Path) -> bytes:
    try:
        return read_bytes(path, MAX_FILE_BYTES, "file of a run folder")
    except FileProblem as exc:
        raise RunFolderError(path, exc.problem) from None


def _text(path: Path) -> str:
    try:
        return read_text(path, MAX_FILE_BYTES, "file of a run folder")
    except FileProblem as exc:
        raise RunFolderError(path, exc.problem) from None


def _read(path: Path, reader):
    """``reader(path)``, with whatever goes wrong said as a RunFolderError naming the file."""
    try:
        return reader(path)
    except RunFolderError:
        raise
    except (OSError, UnicodeDecodeError) as exc:
        raise RunFolderError(path, f"cannot be read: {getattr(exc, 'strerror', None) or exc}") from None
    except Exception as exc:  # every parser's own error types: yaml, json, csv, zip, numpy
        raise RunFolderError(path, f"is corrupt: {type(exc).__name__}: {exc}") from None


def _json(path: Path) -> Any:
    return _read(path, lambda p: json.loads(_text(p)))


def _history(path: Path) -> dict[str, np.ndarray]:
    rows = list(csv.reader(io.StringIO(_text(path), newline="")))
    if not rows or not rows[0]:
        return {}
    header = rows[0]
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise RunFolderError(path, f"line {n} has {len(row)} values for {len(header)} columns")
    return {col: np.array([float(r[i]) for r in rows[1:]]) for i, col in enumerate(header)}


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(_bytes(path)), allow_pickle=False) as npz:
        if not hasattr(npz, "files"):
            raise RunFolderError(path, "is a single array, not an .npz archive")
        return {k: npz[k] for k in npz.files}
