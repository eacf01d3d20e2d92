"""Two sets of results side by side, metric by metric: the tool for checking that a refactor
changed nothing (``nrc compare A B``).

A side is a run folder, a folder of run folders (a suite's ``--out``: one folder per
experiment, one run folder per seed inside), or a sweep folder (its ``runs/`` are compared).
Runs are matched by experiment name and seed; where a folder holds several runs of one
experiment and seed, the newest (the last by name: run folders start with their time) is
taken. Every file is read through the model that wrote it (``artifacts``): a damaged one is a
line naming it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from nrc_cli.artifacts import read_metrics, read_summary
from nrc_cli.errors import UsageError

#: A folder is a run folder when it holds these.
RUN_FILES = ("metrics.json", "result.json")


def is_run(folder: str | os.PathLike) -> bool:
    return all((Path(folder) / f).is_file() for f in RUN_FILES)


def find_runs(root: Path, what: str = "", skipped: list[str] | None = None) -> dict[tuple[str, int | None], Path]:
    """(experiment, seed) -> run folder, for a run folder, a folder of them (a suite's output,
    two levels down at most) or a sweep folder (its ``runs/``). A path that is neither is a
    UsageError naming it; a damaged result.json a RunFolderError naming it. A folder that holds
    some of a run's files but not its result.json is not a finished run: it is left out, and
    said in ``skipped``."""
    label = f"{what}: {root}" if what else str(root)
    if not root.is_dir():
        what = "is a file, not a run folder" if root.exists() else "no such folder"
        raise UsageError(f"{label}: {what} (nor a suite's output or a sweep folder)")
    base = root / "runs" if (root / "sweep.json").is_file() and (root / "runs").is_dir() else root
    inside = [base] if is_run(base) else sorted(base.glob("*/*")) + sorted(base.glob("*"))
    candidates = [p for p in inside if is_run(p)]
    for p in inside:
        if p.is_dir() and not is_run(p) and any((p / f).is_file() for f in (*RUN_FILES, "spec.yaml")):
            if skipped is not None:
                skipped.append(f"{p}: left out: no {' or '.join(f for f in RUN_FILES if not (p / f).is_file())}")
    if not candidates:
        raise UsageError(
            f"{label}: not a run folder, a suite's output or a sweep folder (no metrics.json, result.json)"
        )
    out: dict[tuple[str, int | None], Path] = {}
    for folder in sorted(candidates, key=lambda p: p.name):
        summary = read_summary(folder)
        out[(summary.name, summary.seed)] = folder  # the newest of a name and seed wins
    return out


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
