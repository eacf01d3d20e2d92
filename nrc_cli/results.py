"""What a run produced: metrics (the unit in the name), learning curves, arrays, and the
spec's claims checked against the measured values."""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nrc_cli.spec import ExperimentSpec, Ref

_COMPARE = {"lt": operator.lt, "le": operator.le, "gt": operator.gt, "ge": operator.ge}


def jsonable(v: Any) -> Any:
    """A copy of a JSON-bound value with every non-finite float replaced by None (JSON has no
    NaN; a missing measurement is null)."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    return v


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

    metric: str
    op: str
    value: float | None
    measured: float | None
    passed: bool | None
    against: str | None = None
    known: str | None = None
    judged: bool = True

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
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Claim:
        """A claim as ``as_dict`` wrote it (``status`` is derived, not read)."""
        return cls(**{k: v for k, v in data.items() if k != "status"})

    def __str__(self) -> str:
        symbol = {"lt": "<", "le": "<=", "gt": ">", "ge": ">="}[self.op]
        value = ("pending" if self.pending else "?") if self.value is None else f"{self.value:.4g}"
        return f"{self.metric} {symbol} {value}" + (f" ({self.against})" if self.against else "")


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
                value = None if ref_value is None else raw.times * ref_value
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
            "name": self.spec.name,
            "method": self.spec.method.kind,
            "plant": self.spec.plant.kind,
            "seed": self.spec.seed,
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
