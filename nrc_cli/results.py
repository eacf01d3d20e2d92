"""What a run produced: metrics (the unit in the name), learning curves, arrays, and the
spec's claims checked against the measured values."""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from pydantic import ConfigDict, StrictBool, StrictFloat, StrictInt, StrictStr

from nrc_cli.jsonable import jsonable
from nrc_cli.spec import OPS, ExperimentSpec, Ref

_COMPARE = {"lt": operator.lt, "le": operator.le, "gt": operator.gt, "ge": operator.ge}


#: The version of the JSON shape of a run (``nrc run --format json``, ``result.json``): raised
#: when a field changes meaning or goes away (adding one does not).
SCHEMA_VERSION = 2

#: What a claim's outcome means for the exit code: only "failed" fails a run ("now holds" too
#: under --strict).
STATUSES = ("holds", "failed", "known", "now holds", "pending", "not judged")


@dataclass(frozen=True)
class Claim:
    """One bound of ``expect`` with the value measured for it. ``against`` names the
    measurement a referenced bound came from (None for a plain number). ``passed`` is None while
    the claim is pending: its bound refers to a run of the suite that has not finished yet.
    ``known`` is the spec's sentence for a documented deviation; ``judged`` is False under
    ``--quick`` (a smoke run's budget cannot meet a full-budget claim: shown, not judged)."""

    #: How result.json is read back into it (``artifacts.ResultFile``): types as written, the
    #: derived ``status`` ignored.
    __pydantic_config__ = ConfigDict(extra="ignore")

    metric: StrictStr
    op: Literal["lt", "le", "gt", "ge"]
    value: StrictFloat | None
    measured: StrictFloat | None
    passed: StrictBool | None
    against: StrictStr | None = None
    known: StrictStr | None = None
    judged: StrictBool = True
    #: For a multi-seed experiment: the statistic over the seeds, and how many seeds.
    over: StrictStr | None = None
    seeds: StrictInt = 1

    @property
    def pending(self) -> bool:
        return self.passed is None

    @property
    def status(self) -> str:
        """holds, failed, known (a documented deviation that still misses), now holds (a known
        one that holds: remove the mark), pending, or not judged."""
        if not self.judged:
            return "not judged"
        if self.passed is None:
            return "pending"
        if self.known is not None:
            return "now holds" if self.passed else "known"
        return "holds" if self.passed else "failed"

    def as_dict(self) -> dict[str, Any]:
        return {
            "metric": self.metric,
            "op": self.op,
            "value": self.value,
            "measured": self.measured,
            "passed": self.passed,
            "against": self.against,
            "status": self.status,
            "known": self.known,
            "judged": self.judged,
            "over": self.over,
            "seeds": self.seeds,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Claim:
        """A claim as ``as_dict`` wrote it (``status`` is derived, not read)."""
        return cls(**{k: v for k, v in data.items() if k != "status"})

    def __str__(self) -> str:
        symbol = OPS[self.op]
        value = ("pending" if self.pending else "?") if self.value is None else f"{self.value:.4g}"
        text = f"{self.metric} {symbol} {value}" + (f" ({self.against})" if self.against else "")
        if self.seeds > 1:
            text += f" ({'every one' if self.over == 'all' else self.over} of {self.seeds} seeds)"
        return text


def check_claims(
    spec: ExperimentSpec,
    metrics: dict[str, float],
    others: dict[str, dict[str, float]] | None = None,
    judged: bool = True,
) -> list[Claim]:
    """Every bound of every claim. A referenced bound is looked up in this run's metrics or in
    ``others`` (name -> metrics of the suite's runs that have finished); a bound that refers to
    a run not among them is pending (``passed`` None), never failed; a missing or non-finite
    value fails its claim. ``judged`` False (``--quick``) marks every claim as shown only."""
    others = others or {}
    claims = []
    for metric, bound in spec.expect.items():
        measured = metrics.get(metric)
        mark = {"known": bound.known, "judged": judged}
        for op, raw in bound.items():
            against = None
            if isinstance(raw, Ref):
                against = raw.describe(metric)
                own = raw.of in (None, spec.name)
                if not own and raw.of not in others:
                    claims.append(Claim(metric, op, None, measured, None, against, **mark))
                    continue
                ref_value = (metrics if own else others[raw.of]).get(raw.metric or metric)
                value = raw.bound(ref_value)
            else:
                value = float(raw)
            ok = (
                measured is not None
                and value is not None
                and math.isfinite(measured)
                and math.isfinite(value)
                and _COMPARE[op](measured, value)
            )
            claims.append(Claim(metric, op, value, measured, bool(ok), against, **mark))
    return claims


@dataclass
class RunResult:
    """The outcome of one experiment. ``status`` is "ok" or "diverged" (with ``error``)."""

    spec: ExperimentSpec
    metrics: dict[str, float]
    claims: list[Claim]
    history: dict[str, np.ndarray] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    versions: dict[str, str] = field(default_factory=dict)
    wall_s: float = 0.0
    status: str = "ok"
    error: str | None = None
    run_dir: str | None = None
    warnings: list[str] = field(default_factory=list)
    cleaned: list[Any] = field(default_factory=list)  # stale temporary folders removed on saving

    #: A smoke run (--quick): claims are shown, not judged; only the run's outcome counts.
    quick: bool = False

    @property
    def passed(self) -> bool | None:
        """True when the run ended as the spec said it would (by default: finished) and every
        claim held or is a known deviation; False when it did not or a claim failed; None while
        a claim is pending (it refers to a run of the suite that has not finished). Under
        --quick a run passes when it finished or ended as the spec expects."""
        if self.quick:
            return self.status in ("ok", self.spec.expect_status)
        if self.status != self.spec.expect_status or any(c.status == "failed" for c in self.claims):
            return False
        return None if any(c.pending for c in self.claims) else True

    def summary(self) -> dict[str, Any]:
        """The stable JSON shape of ``nrc run --format json`` (one object per run)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "name": self.spec.name,
            "method": self.spec.method.kind,
            "plant": self.spec.plant.kind,
            "seed": self.spec.seed,
            "seeds": [self.spec.seed],
            "status": self.status,
            "error": self.error,
            "passed": self.passed,
            "quick": self.quick,
            "metrics": jsonable(self.metrics),
            "claims": [c.as_dict() for c in self.claims],
            "warnings": list(self.warnings),
            "timings": jsonable(self.timings),
            "run_dir": self.run_dir,
            "wall_s": self.wall_s,
        }


# -- experiments over several seeds ----------------------------------------------------------------
#: The statistics a claim over seeds may name (besides ``all``: every seed must hold).
STATISTICS = {"mean": np.mean, "median": np.median, "min": np.min, "max": np.max}


def over_seeds(over: str, op: str, m: list, b: list, paired: bool) -> tuple[float | None, float | None, bool]:
    """(measured, bound, held) of one bound over the seeds: ``m`` the per-seed measurements,
    ``b`` the per-seed bounds. ``all``: every seed holds; measured and bound are the worst seed's.
    A statistic with one bound for every seed: the statistic of the measurements against it.
    Paired per-seed bounds (a claim against another multi-seed run or another metric of this
    one): the statistic of the per-seed margins m - b against zero, shown as the statistic of
    the measurements against the bound that makes the two the same test."""
    finite = [x for x in m if x is not None and math.isfinite(x)]
    if len(finite) < len(m) or any(x is None or not math.isfinite(x) for x in b):
        return (float(STATISTICS.get(over, np.median)(finite)) if finite else None), None, False
    mm, bb = np.asarray(m, float), np.asarray(b, float)
    cmp = _COMPARE[op]
    if over == "all":
        margin = mm - bb
        w = int(np.argmax(margin) if op in ("lt", "le") else np.argmin(margin))
        return float(mm[w]), float(bb[w]), bool(all(cmp(x, y) for x, y in zip(mm, bb, strict=True)))
    f = STATISTICS[over]
    measured = float(f(mm))
    if not paired:
        return measured, float(bb[0]), bool(cmp(measured, float(bb[0])))
    d = float(f(mm - bb))
    return measured, measured - d, bool(cmp(d, 0.0))


def check_seed_claims(
    spec: ExperimentSpec,
    per_seed: dict[int, dict[str, float]],
    others: dict[str, dict[int, dict[str, float]]] | None = None,
    judged: bool = True,
) -> list[Claim]:
    """The claims of a multi-seed experiment, each over its statistic (:func:`over_seeds`).
    ``per_seed``: seed -> metrics of this experiment's runs; ``others``: name -> (seed -> metrics)
    of the suite's experiments that have finished. A reference to another multi-seed experiment
    pairs the runs by seed; to a single-seed one, its one value bounds every seed."""
    others = others or {}
    seeds = list(per_seed)
    claims = []
    for metric, bound in spec.expect.items():
        m = [per_seed[s].get(metric) for s in seeds]
        mark = {"known": bound.known, "judged": judged, "over": bound.over, "seeds": len(seeds)}
        for op, raw in bound.items():
            against, paired = None, False
            if isinstance(raw, Ref):
                against = raw.describe(metric)
                name = raw.metric or metric
                if raw.of in (None, spec.name):
                    ref, paired = per_seed, True
                elif raw.of in others:
                    ref = others[raw.of]
                    paired = len(ref) > 1
                else:
                    claims.append(Claim(metric, op, None, _stat(bound.over, m), None, against, **mark))
                    continue
                if paired:
                    b = [raw.bound(ref.get(s, {}).get(name)) for s in seeds]
                else:
                    b = [raw.bound(next(iter(ref.values())).get(name))] * len(seeds)
            else:
                b = [float(raw)] * len(seeds)
            measured, value, ok = over_seeds(bound.over or "all", op, m, b, paired)
            claims.append(Claim(metric, op, value, measured, ok, against, **mark))
    return claims


def check_run_claims(run: RunResult, by_seed: dict[str, dict[int, dict[str, float]]]) -> list[Claim]:
    """The claims of one run against the suite's other experiments (name -> seed -> metrics): an
    experiment of several seeds gives its run of this run's seed, one of a single seed its run."""
    others = {n: d.get(run.spec.seed) if len(d) > 1 else next(iter(d.values())) for n, d in by_seed.items()}
    return check_claims(run.spec, run.metrics, {n: m for n, m in others.items() if m is not None}, not run.quick)


def _stat(over: str | None, m: list) -> float | None:
    finite = [x for x in m if x is not None and math.isfinite(x)]
    return float(STATISTICS.get(over or "median", np.median)(finite)) if finite else None


@dataclass
class Experiment:
    """An experiment run over several seeds: its runs (in the order of its seeds), the claims
    judged over them, and the aggregate of every metric."""

    spec: ExperimentSpec
    runs: list[RunResult]
    claims: list[Claim] = field(default_factory=list)

    @property
    def seeds(self) -> list[int]:
        return [r.spec.seed for r in self.runs]

    @property
    def quick(self) -> bool:
        return any(r.quick for r in self.runs)

    @property
    def wall_s(self) -> float:
        return sum(r.wall_s for r in self.runs)

    @property
    def status(self) -> str:
        """The outcome the spec claims if every seed ended so, else the first seed's that did not."""
        odd = [r.status for r in self.runs if r.status != self.spec.expect_status]
        return odd[0] if odd else self.spec.expect_status

    @property
    def error(self) -> str | None:
        errors = [f"seed {r.spec.seed}: {r.error}" for r in self.runs if r.error]
        return "; ".join(errors) or None

    @property
    def warnings(self) -> list[str]:
        return [f"seed {r.spec.seed}: {w}" for r in self.runs for w in r.warnings]

    def per_seed(self) -> dict[int, dict[str, float]]:
        return {r.spec.seed: r.metrics for r in self.runs}

    def aggregate(self) -> dict[str, dict[str, float]]:
        """Per metric over the seeds: mean, std (population), min, max, median (non-finite values
        left out; a metric no seed measured is absent)."""
        out = {}
        for name in dict.fromkeys(k for r in self.runs for k in r.metrics):
            v = np.array([r.metrics.get(name, math.nan) for r in self.runs], float)
            v = v[np.isfinite(v)]
            if v.size:
                out[name] = {
                    "mean": float(v.mean()),
                    "std": float(v.std()),
                    "min": float(v.min()),
                    "max": float(v.max()),
                    "median": float(np.median(v)),
                }
        return out

    @property
    def passed(self) -> bool | None:
        """As :attr:`RunResult.passed`, over every seed: each run ended as the spec says, and
        every claim over the seeds held or is known."""
        if self.quick:
            return all(r.status in ("ok", self.spec.expect_status) for r in self.runs)
        if self.status != self.spec.expect_status or any(c.status == "failed" for c in self.claims):
            return False
        return None if any(c.pending for c in self.claims) else True

    def summary(self) -> dict[str, Any]:
        """The JSON of a multi-seed experiment: the run summary's fields over the seeds, with
        ``metrics`` the mean over the seeds, ``aggregate`` and ``per_seed``."""
        agg = self.aggregate()
        return {
            "schema_version": SCHEMA_VERSION,
            "name": self.spec.name,
            "method": self.spec.method.kind,
            "plant": self.spec.plant.kind,
            "seed": self.seeds[0],
            "seeds": self.seeds,
            "status": self.status,
            "error": self.error,
            "passed": self.passed,
            "quick": self.quick,
            "metrics": jsonable({k: v["mean"] for k, v in agg.items()}),
            "aggregate": jsonable(agg),
            "per_seed": [
                {
                    "seed": r.spec.seed,
                    "status": r.status,
                    "error": r.error,
                    "metrics": jsonable(r.metrics),
                    "run_dir": r.run_dir,
                    "wall_s": r.wall_s,
                }
                for r in self.runs
            ],
            "claims": [c.as_dict() for c in self.claims],
            "warnings": self.warnings,
            "timings": {},
            "run_dir": None,
            "wall_s": self.wall_s,
        }


# -- a suite's runs, put together -----------------------------------------------------------------
def per_seed_specs(spec: ExperimentSpec) -> list[ExperimentSpec]:
    """The runs of an experiment: one per seed of ``seeds``, or the spec itself."""
    return [spec.for_seed(s) for s in spec.seed_list()] if spec.seeds is not None else [spec]


def group_runs(experiments: list[ExperimentSpec], owner: list[int], runs: list[RunResult]) -> list:
    """Each experiment's outcome, in the order of the specs: its run, or an Experiment over its
    seeds' runs (``owner[i]`` is the experiment run i belongs to)."""
    out: list[RunResult | Experiment] = []
    for e, spec in enumerate(experiments):
        mine = [r for r, o in zip(runs, owner, strict=True) if o == e]
        out.append(Experiment(spec, mine) if spec.multi_seed else mine[0])
    return out


def resolve_references(results: list) -> None:
    """Check claims that compare with other runs, now that every run has been measured (a run
    of one seed against the other experiment's run of the same seed when that one has several),
    and judge the multi-seed experiments' claims over their seeds."""
    by_seed = {r.spec.name: (r.per_seed() if isinstance(r, Experiment) else {r.spec.seed: r.metrics}) for r in results}
    for item in results:
        for r in item.runs if isinstance(item, Experiment) else [item]:
            if not r.spec.refs():
                continue
            r.claims = check_run_claims(r, by_seed)
        if isinstance(item, Experiment):
            item.claims = check_seed_claims(item.spec, item.per_seed(), by_seed, judged=not item.quick)
