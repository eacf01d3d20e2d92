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

import csv
import json
import os
import shutil
import time
import uuid
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import ValidationError

from nrc_cli.errors import RunFolderError
from nrc_cli.results import Claim, RunResult, jsonable
from nrc_cli.spec import ExperimentSpec, format_errors

#: A hidden temporary folder older than this is a leftover of a killed run, not one under way.
STALE_S = 24 * 3600

FILES = (
    "spec.yaml",
    "command.txt",
    "versions.json",
    "metrics.json",
    "timings.json",
    "result.json",
    "history.csv",
    "arrays.npz",
)
#: What a finished run folder must hold (``arrays.npz`` only when the run produced arrays).
REQUIRED = ("result.json", "spec.yaml", "versions.json", "history.csv")


def to_json(obj: Any) -> str:
    return json.dumps(jsonable(obj), indent=2, sort_keys=True) + "\n"


def spec_yaml(spec: ExperimentSpec) -> str:
    """The resolved spec as YAML (every default written out), loadable by ``nrc run``."""
    return yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False)


def check_writable(out: Path) -> None:
    """Make sure run folders can be written under ``out`` (created if need be) before any work
    is done; raises OSError saying why not."""
    out.mkdir(parents=True, exist_ok=True)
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
    parent = Path(out) / str(result.spec.name)
    parent.mkdir(parents=True, exist_ok=True)
    result.cleaned = remove_stale(parent)
    stem = f"{time.strftime('%Y%m%d-%H%M%S')}-s{result.spec.seed}"
    tmp = parent / f".tmp-{stem}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        _write_contents(result, tmp, command, figures)
        return _rename_free(result, tmp, parent, stem)
    except BaseException:
        result.run_dir = None
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def update_result(result: RunResult) -> None:
    """Rewrite a saved run's ``result.json`` (its claims resolved against the rest of its
    suite) atomically: a reader sees the old file or the new one, never half of either."""
    folder = Path(result.run_dir)
    tmp = folder / f".result.json.{uuid.uuid4().hex[:8]}"
    try:
        tmp.write_text(to_json(result.summary()))
        os.replace(tmp, folder / "result.json")
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _rename_free(result: RunResult, tmp: Path, parent: Path, stem: str) -> Path:
    """Rename the finished temporary folder to the first free name; ``result.json`` (which
    records the folder's own path) is written just before, so it is always right."""
    for n in range(1, 1000):
        final = parent / (stem if n == 1 else f"{stem}-{n}")
        if final.exists():
            continue
        result.run_dir = str(final)
        (tmp / "result.json").write_text(to_json(result.summary()))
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
    (folder / "metrics.json").write_text(to_json(result.metrics))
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


def read_run(folder: str | os.PathLike) -> RunResult:
    """Read a finished run folder back into a RunResult (for reports and comparisons). Anything
    missing, unreadable or of the wrong shape raises RunFolderError naming the file."""
    folder = Path(folder)
    if not folder.is_dir():
        raise RunFolderError(folder, "is not a folder")
    for name in REQUIRED:
        if not (folder / name).is_file():
            raise RunFolderError(folder / name, "is missing: not a finished run folder")
    summary = _json_object(folder / "result.json")
    spec_path = folder / "spec.yaml"
    data = _read(spec_path, lambda p: yaml.safe_load(p.read_text(encoding="utf-8")))
    if not isinstance(data, dict):
        raise RunFolderError(spec_path, "does not hold a spec (a mapping)")
    try:
        spec = ExperimentSpec.model_validate(data)
    except ValidationError as exc:
        raise RunFolderError(spec_path, f"is not a valid spec: {format_errors(exc, ExperimentSpec)[0]}") from None
    versions = _json_object(folder / "versions.json")
    result_path = folder / "result.json"
    metrics = _field(summary, "metrics", dict, result_path)
    for k, v in metrics.items():
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
            raise RunFolderError(result_path, f"metric {k!r} is {v!r}, not a number")
    claims = []
    for i, c in enumerate(_field(summary, "claims", list, result_path)):
        try:
            claims.append(Claim.from_dict(c))
        except TypeError:
            raise RunFolderError(result_path, f"claims[{i}] is not a claim") from None
    status = _field(summary, "status", str, result_path)
    wall_s = _field(summary, "wall_s", (int, float), result_path)
    timings = summary.get("timings") or {}
    if not isinstance(timings, dict):
        raise RunFolderError(result_path, "timings is not a mapping")
    warnings = summary.get("warnings") or []
    return RunResult(
        spec=spec,
        metrics={k: (float("nan") if v is None else float(v)) for k, v in metrics.items()},
        claims=claims,
        history=_read(folder / "history.csv", _history),
        arrays=_read(folder / "arrays.npz", _arrays) if (folder / "arrays.npz").exists() else {},
        timings=timings,
        versions=versions,
        wall_s=float(wall_s),
        status=status,
        error=summary.get("error"),
        quick=bool(summary.get("quick", False)),
        run_dir=str(folder),
        warnings=list(warnings),
    )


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


def _json_object(path: Path) -> dict:
    data = _read(path, lambda p: json.loads(p.read_text(encoding="utf-8")))
    if not isinstance(data, dict):
        raise RunFolderError(path, "does not hold a JSON object")
    return data


def _field(summary: dict, key: str, kind, path: Path):
    value = summary.get(key)
    if not isinstance(value, kind) or isinstance(value, bool):
        raise RunFolderError(path, f"{key} is missing or not a {getattr(kind, '__name__', 'number')}")
    return value


def _history(path: Path) -> dict[str, np.ndarray]:
    with path.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows or not rows[0]:
        return {}
    header = rows[0]
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise RunFolderError(path, f"line {n} has {len(row)} values for {len(header)} columns")
    return {col: np.array([float(r[i]) for r in rows[1:]]) for i, col in enumerate(header)}


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        if not hasattr(npz, "files"):
            raise RunFolderError(path, "is a single array, not an .npz archive")
        return {k: npz[k] for k in npz.files}
