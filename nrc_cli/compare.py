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
from dataclasses import dataclass
from pathlib import Path

from nrc_cli.artifacts import find_runs, read_metrics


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
