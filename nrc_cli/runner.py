"""run(spec) -> RunResult: build the plant, fit the method, evaluate it, check the claims.

Pure: no printing and no files. The runner owns the seed (spawned into streams), the clock,
the budget and the progress callback; the method only learns and measures.
"""

from __future__ import annotations

import math
import platform
import time
from importlib import metadata

import numpy as np

from nrc_cli import __version__
from nrc_cli.errors import Diverged
from nrc_cli.methods import METHODS
from nrc_cli.methods.base import Progress
from nrc_cli.results import RunResult, check_claims
from nrc_cli.seeding import draw_seed, streams
from nrc_cli.spec import ExperimentSpec


def resolve(spec: ExperimentSpec, *, quick: bool = False) -> ExperimentSpec:
    """The spec as it will run: seed drawn if absent, budget filled in from the method (its
    quick budget with ``quick``, never more than the spec asked for, and its ``quick_caps``
    on the method's settings). Saving this resolved spec and running it again reproduces the
    run."""
    entry = METHODS.get(spec.method.kind)
    trials = entry.default_trials if spec.budget.trials is None else spec.budget.trials
    method = spec.method
    if quick:
        trials = min(trials, entry.quick_trials)
        caps = {k: min(getattr(method, k), v) for k, v in (entry.quick_caps or {}).items()}
        method = method.model_copy(update=caps)
    seed = draw_seed() if spec.seed is None else spec.seed
    budget = spec.budget.model_copy(update={"trials": trials})
    return spec.model_copy(update={"seed": seed, "budget": budget, "method": method})


def run(spec: ExperimentSpec, *, quick: bool = False, progress: Progress | None = None) -> RunResult:
    """Run one experiment. A run that produces non-finite numbers comes back with
    ``status="diverged"`` and the reason, not with NaN metrics."""
    spec = resolve(spec, quick=quick)
    entry = METHODS.get(spec.method.kind)
    rng = streams(spec.seed)
    plant = spec.plant.build(spec.perturb)
    method = entry.factory(spec.method)
    start = time.perf_counter()
    status, error, metrics = "ok", None, {}
    try:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            method.fit(plant, rng.train, spec.budget.trials, progress)
            plant.apply_due(everything=True)  # the world as it ends up, for whatever did not learn
            metrics = {k: float(v) for k, v in method.evaluate(plant, rng.evaluate, spec.evaluate.n_targets).items()}
        bad = sorted(k for k, v in metrics.items() if not math.isfinite(v))
        if bad:
            raise Diverged(f"non-finite metrics: {', '.join(bad)}")
    except (Diverged, FloatingPointError, np.linalg.LinAlgError) as exc:
        status, error = "diverged", f"{type(exc).__name__}: {exc}" if not isinstance(exc, Diverged) else str(exc)
    wall = time.perf_counter() - start
    return RunResult(
        spec=spec,
        metrics=metrics,
        claims=check_claims(spec, metrics),
        history=method.history_,
        arrays=method.arrays_,
        timings=method.timings_,
        versions=versions(),
        wall_s=wall,
        status=status,
        error=error,
    )


def versions() -> dict[str, str]:
    """The software a run used, for ``versions.json``."""
    out = {"nrc": __version__, "python": platform.python_version(), "platform": platform.platform()}
    for dist in ("numpy", "scipy", "pydantic", "pymunk", "matplotlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out
