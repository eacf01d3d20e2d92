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


@dataclass(frozen=True)
class Claim:
    """One bound of ``expect`` with the value measured for it. ``against`` names the
    measurement a referenced bound came from (None for a plain number)."""

    metric: str
    op: str
    value: float | None
    measured: float | None
    passed: bool
    against: str | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "metric": self.metric,
            "op": self.op,
            "value": self.value,
            "measured": self.measured,
            "passed": self.passed,
            "against": self.against,
        }

    def __str__(self) -> str:
        symbol = {"lt": "<", "le": "<=", "gt": ">", "ge": ">="}[self.op]
        value = "?" if self.value is None else f"{self.value:.4g}"
        return f"{self.metric} {symbol} {value}" + (f" ({self.against})" if self.against else "")


def check_claims(
    spec: ExperimentSpec, metrics: dict[str, float], others: dict[str, dict[str, float]] | None = None
) -> list[Claim]:
    """Every bound of every claim. A referenced bound is looked up in this run's metrics or in
    ``others`` (name -> metrics of the suite's other runs); a missing or non-finite value fails
    its claim."""
    others = others or {}
    claims = []
    for metric, bound in spec.expect.items():
        measured = metrics.get(metric)
        for op, raw in bound.items():
            against = None
            if isinstance(raw, Ref):
                source = metrics if raw.of in (None, spec.name) else others.get(raw.of, {})
                ref_value = source.get(raw.metric or metric)
                value = None if ref_value is None else raw.times * ref_value
                against = raw.describe(metric)
            else:
                value = float(raw)
            ok = (
                measured is not None
                and value is not None
                and math.isfinite(measured)
                and math.isfinite(value)
                and _COMPARE[op](measured, value)
            )
            claims.append(Claim(metric, op, value, measured, bool(ok), against))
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

    @property
    def passed(self) -> bool:
        """True when the run ended as the spec said it would (by default: finished) and every
        claim held."""
        return self.status == self.spec.expect_status and all(c.passed for c in self.claims)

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
            "metrics": jsonable(self.metrics),
            "claims": [c.as_dict() for c in self.claims],
            "timings": jsonable(self.timings),
            "run_dir": self.run_dir,
            "wall_s": self.wall_s,
        }
