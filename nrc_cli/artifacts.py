"""Run folders: ``runs/<name>/<YYYYmmdd-HHMMSS>-s<seed>/`` written atomically, and read back.

Everything is written into a hidden temporary folder beside the final one and renamed into
place at the end, so an interrupted run leaves no folder that looks finished (and a user's
earlier runs are never touched: a name clash gets a ``-2``, ``-3`` suffix).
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

from nrc_cli import plots
from nrc_cli.results import Claim, RunResult, jsonable
from nrc_cli.spec import ExperimentSpec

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


def to_json(obj: Any) -> str:
    return json.dumps(jsonable(obj), indent=2, sort_keys=True) + "\n"


def spec_yaml(spec: ExperimentSpec) -> str:
    """The resolved spec as YAML (every default written out), loadable by ``nrc run``."""
    return yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False)


def write_run(result: RunResult, out: Path, command: str, *, figures: bool = True) -> Path:
    """Write the run folder for ``result`` under ``out`` and return its path."""
    parent = out / str(result.spec.name)
    parent.mkdir(parents=True, exist_ok=True)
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
    tmp.write_text(to_json(result.summary()))
    os.replace(tmp, folder / "result.json")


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
    np.savez_compressed(folder / "arrays.npz", **result.arrays)
    if figures:
        for name, fig in plots.figures(result).items():
            fig.savefig(folder / f"{name}.png", dpi=110)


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


def read_run(folder: Path) -> RunResult:
    """Read a finished run folder back into a RunResult (for reports and comparisons)."""
    folder = Path(folder)
    if not (folder / "result.json").exists():
        raise FileNotFoundError(f"{folder} is not a finished run folder (no result.json)")
    summary = json.loads((folder / "result.json").read_text())
    spec = ExperimentSpec.model_validate(yaml.safe_load((folder / "spec.yaml").read_text()))
    history: dict[str, np.ndarray] = {}
    with (folder / "history.csv").open() as fh:
        rows = list(csv.reader(fh))
    if rows and rows[0]:
        for i, col in enumerate(rows[0]):
            history[col] = np.array([float(r[i]) for r in rows[1:]])
    with np.load(folder / "arrays.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    metrics = {k: (float("nan") if v is None else v) for k, v in summary["metrics"].items()}
    return RunResult(
        spec=spec,
        metrics=metrics,
        claims=[Claim(**c) for c in summary["claims"]],
        history=history,
        arrays=arrays,
        timings=summary.get("timings", {}),
        versions=json.loads((folder / "versions.json").read_text()),
        wall_s=summary["wall_s"],
        status=summary["status"],
        error=summary["error"],
        run_dir=str(folder),
    )
