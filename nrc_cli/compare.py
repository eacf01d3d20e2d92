"""Two sets of results side by side, metric by metric: the tool for checking that a refactor
changed nothing (``nrc compare A B``), and which claims changed verdict between them.

A side is a run folder, a folder of run folders (a suite's ``--out``: one folder per
experiment, one run folder per seed inside), or a sweep folder (its ``runs/`` are compared).
Runs are matched by experiment name and seed; where a folder holds several runs of one
experiment, set-up and seed, the newest (the last by name: run folders start with their time)
is taken. Where a side holds several set-ups of one name (its runs' digests differ), the runs
are matched by name, set-up and seed, and each set-up is shown by its name and digest. Every
file is read through the model that wrote it (``artifacts``): a damaged one is a line naming it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from nrc_cli.artifacts import RunKey, find_runs, labels, read_metrics
from nrc_cli.confidence import t_bound
from nrc_cli.pipeline import judge_folders
from nrc_cli.results import Experiment, RunResult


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
    runs_a, runs_b = matched(find_runs(a, "A")), matched(find_runs(b, "B"))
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


def matched(runs: dict[RunKey, Path]) -> dict[tuple[str, int | None], Path]:
    """(experiment, seed) -> run folder, the experiment its name where the side holds one set-up
    of that name (so a change of code that changes the digest still pairs the runs), else its
    name and digest (``artifacts.labels``)."""
    label = labels((name, digest) for name, digest, _ in runs)
    return {(label[(name, digest)], seed): folder for (name, digest, seed), folder in runs.items()}


# -- the verdicts of two suites ---------------------------------------------------------------------
@dataclass(frozen=True)
class VerdictRow:
    """One claim of one experiment on both sides: its status on each (None: not on that side),
    and where both sides ran the same seeds, the mean paired difference B - A of the claim's
    metric over them with its two-sided 95% t-interval (``low``/``high`` None for one seed)."""

    experiment: str
    claim: str
    a: str | None
    b: str | None
    seeds: int = 0
    diff: float | None = None
    low: float | None = None
    high: float | None = None

    @property
    def changed(self) -> bool:
        """Judged on both sides, differently (a claim on one side only is not a change of verdict)."""
        return self.a is not None and self.b is not None and self.a != self.b

    @property
    def one_sided(self) -> bool:
        return (self.a is None) != (self.b is None)


def verdicts(a: Path, b: Path) -> list[VerdictRow]:
    """Every claim of either side, judged as the suite that made it judges it (each side read
    back by :func:`nrc_cli.pipeline.judge_folders`), matched by experiment and claim."""
    side_a = {name: item for name, item, _ in judge_folders([a])}
    side_b = {name: item for name, item, _ in judge_folders([b])}
    rows = []
    for name in dict.fromkeys([*side_a, *side_b]):
        ia, ib = side_a.get(name), side_b.get(name)
        claims_a = {(c.metric, c.op, i): c for i, c in enumerate(ia.claims)} if ia else {}
        claims_b = {(c.metric, c.op, i): c for i, c in enumerate(ib.claims)} if ib else {}
        same_seeds = ia is not None and ib is not None and _seeds(ia) == _seeds(ib)
        for key in dict.fromkeys([*claims_a, *claims_b]):
            ca, cb = claims_a.get(key), claims_b.get(key)
            row = VerdictRow(name, str(ca or cb), ca.status if ca else None, cb.status if cb else None)
            if same_seeds and ca and cb:
                row = _paired(row, ia, ib, key[0])
            rows.append(row)
    return rows


def _seeds(item: RunResult | Experiment) -> list[int]:
    return list(item.seeds) if isinstance(item, Experiment) else [item.spec.seed]


def _per_seed(item: RunResult | Experiment, metric: str) -> list[float | None]:
    if isinstance(item, Experiment):
        return [m.get(metric) for m in item.per_seed().values()]
    return [item.metrics.get(metric)]


def _paired(row: VerdictRow, ia, ib, metric: str) -> VerdictRow:
    """``row`` with the paired difference B - A of ``metric`` over the seeds both sides ran."""
    va, vb = _per_seed(ia, metric), _per_seed(ib, metric)
    if any(x is None or not math.isfinite(x) for x in [*va, *vb]):
        return row
    d = np.array(vb, float) - np.array(va, float)
    low = t_bound(d, "lower", 0.975) if d.size > 1 else None
    high = t_bound(d, "upper", 0.975) if d.size > 1 else None
    return replace(row, seeds=d.size, diff=float(d.mean()), low=low, high=high)
