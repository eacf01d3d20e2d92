"""What a run produced: metrics (the unit in the name), learning curves, arrays, and the
spec's claims checked against the measured values."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from pydantic import ConfigDict, StrictBool, StrictFloat, StrictInt, StrictStr

from nrc_cli import confidence
from nrc_cli.jsonable import jsonable
from nrc_cli.spec import OPS, ExperimentSpec, Ref

#: The version of the JSON shape of a run (``nrc run --format json``, ``result.json``): raised
#: when a field changes meaning or goes away (adding one does not). 3: a claim's ``value`` and
#: ``measured`` are its ``threshold`` and ``estimate``, beside its confidence ``bound``.
SCHEMA_VERSION = 4  # 4: the run's set-up digest

#: What a claim's outcome means for the exit code: only "failed" fails a run ("now holds" and
#: "unresolved" too under --strict).
STATUSES = ("holds", "unresolved", "failed", "known", "now holds", "pending", "not judged")


@dataclass(frozen=True)
class Claim:
    """One bound of ``expect`` with the estimate measured for it and how sure that is.
    ``threshold`` is the claim's number (``against`` names the measurement a referenced one came
    from); ``estimate`` the statistic measured; ``passed`` whether the estimate is on the
    claim's side (None while the claim is pending: it refers to a run of the suite that has not
    finished). ``method``, ``confidence``, ``bound``, ``n`` (in ``unit``), ``needed_n``,
    ``scale``, ``resolved`` and ``why`` are its :class:`~nrc_cli.confidence.Verdict`. ``known``
    is the spec's sentence for a documented deviation; ``judged`` is False under ``--quick``
    (a smoke run's budget cannot meet a full-budget claim: shown, not judged)."""

    #: How result.json is read back into it (``artifacts.ResultFile``): types as written, the
    #: derived ``status`` ignored.
    __pydantic_config__ = ConfigDict(extra="ignore")

    metric: StrictStr
    op: Literal["lt", "le", "gt", "ge"]
    threshold: StrictFloat | None
    estimate: StrictFloat | None
    passed: StrictBool | None
    against: StrictStr | None = None
    known: StrictStr | None = None
    judged: StrictBool = True
    #: For a multi-seed experiment: the statistic over the seeds, and how many seeds.
    over: StrictStr | None = None
    seeds: StrictInt = 1
    method: Literal["t", "binomial", "poisson", "exact", "none"] = "none"
    confidence: StrictFloat | None = None
    bound: StrictFloat | None = None
    n: StrictFloat | StrictInt = 1
    unit: StrictStr = "seeds"
    needed_n: StrictFloat | StrictInt | None = None
    scale: StrictStr = "linear"
    resolved: StrictBool | None = True
    why: StrictStr | None = None

    @property
    def pending(self) -> bool:
        return self.passed is None

    @property
    def status(self) -> str:
        """holds (its bound on its side), unresolved (only its estimate), failed, known (a
        documented deviation that still misses), now holds (a known one that holds: remove the
        mark), pending, or not judged."""
        if not self.judged:
            return "not judged"
        if self.passed is None:
            return "pending"
        if self.known is not None:
            return "now holds" if self.passed and self.resolved else "known"
        if not self.passed:
            return "failed"
        return "holds" if self.resolved else "unresolved"

    def as_dict(self) -> dict[str, Any]:
        return {
            "metric": self.metric,
            "op": self.op,
            "threshold": self.threshold,
            "estimate": self.estimate,
            "passed": self.passed,
            "against": self.against,
            "status": self.status,
            "known": self.known,
            "judged": self.judged,
            "over": self.over,
            "seeds": self.seeds,
            "method": self.method,
            "confidence": self.confidence,
            "bound": self.bound,
            "n": self.n,
            "unit": self.unit,
            "needed_n": self.needed_n,
            "scale": self.scale,
            "resolved": self.resolved,
            "why": self.why,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Claim:
        """A claim as ``as_dict`` wrote it (``status`` is derived, not read; schema 2's ``value``
        and ``measured`` are the threshold and the estimate)."""
        return cls(**{k: v for k, v in upgrade_claim(data).items() if k in cls.__dataclass_fields__})

    @property
    def margin(self) -> float | None:
        """How far the judged estimate is on the claim's side of its threshold, per unit of
        threshold (:func:`nrc_cli.confidence.normalised_margin`); None when there is none to
        measure (not judged, pending, or no finite estimate)."""
        if not self.judged or self.estimate is None or self.threshold is None or not math.isfinite(self.estimate):
            return None
        return confidence.normalised_margin(self.op, self.estimate, self.threshold)

    @property
    def statistic(self) -> str:
        """What the estimate is: the mean (geometric, logit) of N seeds, the median, every seed."""
        if self.seeds <= 1 or self.over is None:
            return "its value"
        if self.over == "all":
            return f"every one of {self.seeds} seeds"
        prefix = {"log": "geometric ", "logit": "logit "}.get(self.scale, "") if self.over == "mean" else ""
        return f"{prefix}{self.over} of {self.seeds} seeds"

    def __str__(self) -> str:
        symbol = OPS[self.op]
        value = ("pending" if self.pending else "?") if self.threshold is None else f"{self.threshold:.4g}"
        text = f"{self.metric} {symbol} {value}" + (f" ({self.against})" if self.against else "")
        if self.seeds > 1:
            text += f" ({self.statistic})"
        return text

    def sureness(self) -> str:
        """How sure the verdict is, in a phrase: ``95% >= 0.842 · 3 seeds``, ``exact: every
        seed``, ``1 seed: no confidence statement``, or for an unresolved claim its estimate,
        its bound and about how many seeds (trials, km) would resolve it."""
        if not self.judged or self.passed is None:
            return ""
        side = "≤" if self.op in ("lt", "le") else "≥"
        n = f"{self.n:g} {self.unit}" if self.unit != "seeds" else f"{self.seeds} seed{'s' * (self.seeds != 1)}"
        if self.method == "exact":
            return f"exact: {self.why or 'every seed'}"
        if self.method == "none":
            text = f"{self.why or '1 seed'}: no confidence statement"
        elif self.bound is None:
            text = f"{n}: too few for a bound"
        else:
            text = f"{self.confidence:.0%} {side} {self.bound:.4g} · {n}"
        if self.passed and self.resolved is False:
            symbol = OPS[self.op]
            head = f"unresolved: {self.statistic} {self.estimate:.4g} {symbol} {self.threshold:.4g}"
            if self.method in ("none", "exact") or self.bound is None or self.why:
                return f"{head}, but {self.why or 'too few for a bound'}"
            tail = f"; about {_count(self.needed_n)} {self.unit} would resolve it" if self.needed_n else ""
            return f"{head}, but its {self.confidence:.0%} bound is {self.bound:.4g}{tail}"
        return text


def _count(n: float) -> str:
    return f"{math.ceil(n):,}" if n >= 10 else f"{n:.2g}" if n < 1 else f"{math.ceil(n)}"


def upgrade_claim(data: dict[str, Any]) -> dict[str, Any]:
    """A claim of result.json's schema 2 in schema 3's names (``value``: ``threshold``,
    ``measured``: ``estimate``); a schema-3 claim as it is."""
    if "threshold" in data or not isinstance(data, dict):
        return data
    renamed = {"value": "threshold", "measured": "estimate"}
    return {renamed.get(k, k): v for k, v in data.items()}


def _claim(metric: str, op: str, passed_verdict, against, mark) -> Claim:
    estimate, threshold, passed, v = passed_verdict
    return Claim(
        metric,
        op,
        threshold,
        estimate,
        passed,
        against,
        **mark,
        method=v.method,
        confidence=v.confidence,
        bound=v.bound,
        n=v.n,
        unit=v.unit,
        needed_n=v.needed_n,
        scale=v.scale,
        resolved=v.resolved,
        why=v.why,
    )


def _learns(spec: ExperimentSpec) -> bool:
    from nrc_cli.methods import METHODS

    return bool(getattr(METHODS.get(spec.method.kind), "learns", True))


def _judged(metric: str, op: str, bound, spec, m: list, b: list, paired: bool, exposure: list | None):
    """(estimate, threshold, passed, verdict) of one bound, or None when a value is missing
    or not finite (the claim then fails, its estimate the statistic of the finite values)."""
    if any(x is None or not math.isfinite(x) for x in [*m, *b]):
        return None
    km = None
    if exposure is not None and all(x is not None and math.isfinite(x) for x in exposure):
        km = np.asarray(exposure, float)
    return confidence.judge(
        metric,
        op,
        bound.statistic,
        np.asarray(m, float),
        np.asarray(b, float),
        paired,
        confidence=bound.confidence or confidence.DEFAULT_CONFIDENCE,
        scale=bound.scale,
        exposure=km,
        trials=bound.trials,
        learns=_learns(spec),
    )


def check_claims(
    spec: ExperimentSpec,
    metrics: dict[str, float],
    others: dict[str, dict[str, float]] | None = None,
    judged: bool = True,
) -> list[Claim]:
    """Every bound of every claim of a one-seed run. A referenced bound is looked up in this
    run's metrics or in ``others`` (name -> metrics of the suite's runs that have finished); a
    bound that refers to a run not among them is pending (``passed`` None), never failed; a
    missing or non-finite value fails its claim. ``judged`` False (``--quick``) marks every
    claim as shown only."""
    others = others or {}
    claims = []
    for metric, bound in spec.expect.items():
        measured = metrics.get(metric)
        mark = {"known": bound.known, "judged": judged}
        exposure = [metrics.get(e)] if (e := confidence.exposure_of(metric)) else None
        for op, raw in bound.items():
            against = None
            if isinstance(raw, Ref):
                against = raw.describe(metric)
                own = raw.of in (None, spec.name)
                if not own and raw.of not in others:
                    claims.append(Claim(metric, op, None, measured, None, against, **mark))
                    continue
                value = raw.bound((metrics if own else others[raw.of]).get(raw.metric or metric))
            else:
                value = float(raw)
            judged_ = _judged(metric, op, bound, spec, [measured], [value], False, exposure)
            if judged_ is None:
                claims.append(Claim(metric, op, value, measured, False, against, **mark, resolved=None))
            else:
                claims.append(_claim(metric, op, judged_, against, mark))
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
    #: The set-up digest (spec.setup_digest): the runs of one set-up share it, whatever their seeds.
    digest: str = ""
    #: Where and when the run was made (runner.provenance), for provenance.json.
    provenance: dict[str, Any] = field(default_factory=dict)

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
            "digest": self.digest,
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
def check_seed_claims(
    spec: ExperimentSpec,
    per_seed: dict[int, dict[str, float]],
    others: dict[str, dict[int, dict[str, float]]] | None = None,
    judged: bool = True,
) -> list[Claim]:
    """The claims of a multi-seed experiment, each over its statistic
    (:func:`nrc_cli.confidence.judge`). ``per_seed``: seed -> metrics of this experiment's runs;
    ``others``: name -> (seed -> metrics) of the suite's experiments that have finished. A
    reference to another multi-seed experiment pairs the runs by seed; to a single-seed one, its
    one value bounds every seed."""
    others = others or {}
    seeds = list(per_seed)
    claims = []
    for metric, bound in spec.expect.items():
        m = [per_seed[s].get(metric) for s in seeds]
        mark = {"known": bound.known, "judged": judged, "over": bound.statistic, "seeds": len(seeds)}
        e = confidence.exposure_of(metric)
        exposure = [per_seed[s].get(e) for s in seeds] if e else None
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
                    claims.append(Claim(metric, op, None, _stat(bound.statistic, m), None, against, **mark))
                    continue
                if paired:
                    b = [raw.bound(ref.get(s, {}).get(name)) for s in seeds]
                else:
                    b = [raw.bound(next(iter(ref.values())).get(name))] * len(seeds)
            else:
                b = [float(raw)] * len(seeds)
            judged_ = _judged(metric, op, bound, spec, m, b, paired, exposure)
            if judged_ is None:
                claims.append(Claim(metric, op, None, _stat(bound.statistic, m), False, against, **mark, resolved=None))
            else:
                claims.append(_claim(metric, op, judged_, against, mark))
    return claims


def check_run_claims(run: RunResult, by_seed: dict[str, dict[int, dict[str, float]]]) -> list[Claim]:
    """The claims of one run against the suite's other experiments (name -> seed -> metrics): an
    experiment of several seeds gives its run of this run's seed, one of a single seed its run."""
    others = {n: d.get(run.spec.seed) if len(d) > 1 else next(iter(d.values())) for n, d in by_seed.items()}
    return check_claims(run.spec, run.metrics, {n: m for n, m in others.items() if m is not None}, not run.quick)


def _stat(over: str | None, m: list) -> float | None:
    """The claim's statistic of the finite values (median for every seed), for a claim that
    cannot be judged."""
    finite = [x for x in m if x is not None and math.isfinite(x)]
    f = {"mean": np.mean, "min": np.min, "max": np.max}.get(over or "median", np.median)
    return float(f(finite)) if finite else None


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
    def digest(self) -> str:
        """The set-up digest its runs share (they are grouped so)."""
        return self.runs[0].digest if self.runs else ""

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
            "digest": self.digest,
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


# -- how sure a suite is, per chapter section -----------------------------------------------------
@dataclass(frozen=True)
class Section:
    """A chapter section's verdict: its experiments, how many of their claims have each status,
    and the interquartile mean of its experiments' normalised margins with its bootstrap
    interval (``iqm``, ``low``, ``high``; :func:`nrc_cli.confidence.iqm_interval`)."""

    name: str
    experiments: int
    counts: dict[str, int]
    iqm: float | None
    low: float | None
    high: float | None


def sections(results: list) -> list[Section]:
    """Each section's verdict (``section:`` of the suite's entries, in the order they first
    appear; "-" for entries without one). An experiment's margin is the median of its judged
    claims' normalised margins (:func:`nrc_cli.confidence.normalised_margin`)."""
    grouped: dict[str, list] = {}
    for r in results:
        grouped.setdefault(r.spec.section or "-", []).append(r)
    out = []
    for name, items in grouped.items():
        claims = [c for r in items for c in r.claims]
        counts = {s: sum(c.status == s for c in claims) for s in STATUSES if any(c.status == s for c in claims)}
        margins = []
        for r in items:
            m = [c.margin for c in r.claims if c.margin is not None]
            if m:
                margins.append(float(np.median(m)))
        iqm, low, high = confidence.iqm_interval(np.array(margins)) if margins else (None, None, None)
        out.append(Section(name, len(items), counts, iqm, low, high))
    return out
