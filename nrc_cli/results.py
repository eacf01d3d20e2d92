"""What a run produced: metrics (the unit in the name), learning curves, arrays, and the
spec's claims checked against the measured values."""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from nrc_cli.spec import ExperimentSpec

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
    """One bound of ``expect`` with the value measured for it."""

    metric: str
    op: str
    value: float
    measured: float | None
    passed: bool

    def as_dict(self) -> dict[str, Any]:
        return {
            "metric": self.metric,
            "op": self.op,
            "value": self.value,
            "measured": self.measured,
            "passed": self.passed,
        }

    def __str__(self) -> str:
        symbol = {"lt": "<", "le": "<=", "gt": ">", "ge": ">="}[self.op]
        return f"{self.metric} {symbol} {self.value:g}"


def check_claims(spec: ExperimentSpec, metrics: dict[str, float]) -> list[Claim]:
    """Every bound of every claim; a missing or non-finite measurement fails its claim."""
    claims = []
    for metric, bound in spec.expect.items():
        measured = metrics.get(metric)
        for op, value in bound.items():
            ok = measured is not None and math.isfinite(measured) and _COMPARE[op](measured, value)
            claims.append(Claim(metric, op, value, measured, bool(ok)))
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
        """True when the run finished and every claim held."""
        return self.status == "ok" and all(c.passed for c in self.claims)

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
