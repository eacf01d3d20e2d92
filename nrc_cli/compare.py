"""Two sets of results side by side, metric by metric: the tool for checking that a refactor
changed nothing (``nrc compare A B``).

A side is a run folder, or a folder of run folders (a suite's or a sweep's ``--out``: one
folder per experiment, one run folder per seed inside). Runs are matched by experiment name and
seed; where a folder holds several runs of one experiment and seed, the newest (the last by
name: run folders start with their time) is taken.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from nrc_cli.errors import UsageError

#: A folder is a run folder when it holds these.
RUN_FILES = ("metrics.json", "result.json")


def is_run(folder: str | os.PathLike) -> bool:
    return all((Path(folder) / f).is_file() for f in RUN_FILES)


def find_runs(root: Path, what: str = "") -> dict[tuple[str, int | None], Path]:
    """(experiment, seed) -> run folder, for a run folder or a folder of them (two levels
    down at most). A path that is neither is a UsageError naming it."""
    label = f"{what}: {root}" if what else str(root)
    if not root.is_dir():
        what = "is a file, not a run folder" if root.exists() else "no such folder"
        raise UsageError(f"{label}: {what} (nor a suite's output or a sweep folder)")
    candidates = [root] if is_run(root) else [p for p in sorted(root.glob("*/*")) + sorted(root.glob("*")) if is_run(p)]
    if not candidates:
        raise UsageError(
            f"{label}: not a run folder, a suite's output or a sweep folder (no metrics.json, result.json)"
        )
    out: dict[tuple[str, int | None], Path] = {}
    for folder in sorted(candidates, key=lambda p: p.name):
        try:
            summary = json.loads((folder / "result.json").read_text())
            key = (str(summary["name"]), summary.get("seed"))
        except (OSError, ValueError, KeyError, TypeError):
            raise UsageError(f"{folder}/result.json: not a run's result (read it with nrc's own files)") from None
        out[key] = folder  # the newest of a name and seed wins
    return out


def read_metrics(folder: str | os.PathLike) -> dict[str, float | None]:
    try:
        data = json.loads((Path(folder) / "metrics.json").read_text())
    except (OSError, ValueError):
        raise UsageError(f"{folder}/metrics.json: cannot be read as JSON") from None
    if not isinstance(data, dict):
        raise UsageError(f"{folder}/metrics.json: not a mapping of metrics")
    return data


@dataclass(frozen=True)
class Row:
    """One metric of one run on both sides. ``a``/``b`` None: the side does not have it."""

    experiment: str
    seed: int | None
    metric: str
    a: float | None
    b: float | None
    present: tuple[bool, bool]

    @property
    def abs_diff(self) -> float | None:
        if self.a is None or self.b is None:
            return None
        return abs(self.b - self.a) if math.isfinite(self.a) and math.isfinite(self.b) else math.inf

    @property
    def rel_diff(self) -> float | None:
        d = self.abs_diff
        if d is None or not math.isfinite(d):
            return d
        scale = max(abs(self.a), abs(self.b))
        return 0.0 if d == 0 else d / scale

    def status(self, tolerance: float) -> str:
        """equal (bit for bit), within (the tolerance), changed, only in A, only in B."""
        if not all(self.present):
            return "only in A" if self.present[0] else "only in B"
        if self.a == self.b or (self.a is None and self.b is None):
            return "equal"
        rel = self.rel_diff
        return "within" if rel is not None and rel <= tolerance else "changed"


def compare(a: Path, b: Path) -> tuple[list[Row], int]:
    """Every metric of every run of either side, matched by experiment, seed and metric; and
    the number of runs (experiment and seed) on either side."""
    runs_a, runs_b = find_runs(a, "A"), find_runs(b, "B")
    rows = []
    keys = sorted(set(runs_a) | set(runs_b), key=lambda k: (k[0], -1 if k[1] is None else k[1]))
    for key in keys:
        ma = read_metrics(runs_a[key]) if key in runs_a else {}
        mb = read_metrics(runs_b[key]) if key in runs_b else {}
        for metric in dict.fromkeys([*ma, *mb]):
            va, vb = ma.get(metric), mb.get(metric)
            rows.append(
                Row(
                    key[0],
                    key[1],
                    metric,
                    None if va is None else float(va),
                    None if vb is None else float(vb),
                    (metric in ma, metric in mb),
                )
            )
        if not ma and not mb and (key in runs_a) != (key in runs_b):
            rows.append(Row(key[0], key[1], "(no metrics)", None, None, (key in runs_a, key in runs_b)))
    return rows, len(keys)
