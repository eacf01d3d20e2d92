"""run(spec) -> RunResult: build the plant, fit the method, evaluate it, check the claims.

Pure: no printing and no files. The runner owns the seed (spawned into streams), the clock,
the budget and the progress callback; the method only learns and measures.
"""

from __future__ import annotations

import copy
import datetime
import functools
import math
import os
import platform
import subprocess
import time
from importlib import metadata
from pathlib import Path

import numpy as np

from nrc_cli.errors import Diverged, Stalled
from nrc_cli.methods import METHODS
from nrc_cli.methods.base import Evaluation, Progress
from nrc_cli.results import RunResult, check_claims
from nrc_cli.seeding import draw_seed, streams
from nrc_cli.spec import ExperimentSpec, setup_digest

#: What a run needs besides its own arrays: Python, numpy, scipy, matplotlib, pydantic loaded.
BASE_BYTES = 150e6


def resolve(spec: ExperimentSpec, *, quick: bool = False) -> ExperimentSpec:
    """The spec as it will run: seed drawn if absent, budget filled in from the method (its
    quick budget with ``quick``, never more than the spec asked for, its ``quick_caps``
    on the method's settings, and at most its ``quick_targets`` held-out targets). Saving this resolved
    spec and running it again reproduces the run."""
    entry = METHODS.get(spec.method.kind)
    trials = entry.default_trials if spec.budget.trials is None else spec.budget.trials
    method, evaluate = spec.method, spec.evaluate
    if quick:
        trials = min(trials, entry.quick_trials)
        caps = {k: min(getattr(method, k), v) for k, v in entry.quick_caps.items()}
        method = method.model_copy(update=caps)
        evaluate = evaluate.model_copy(update={"n_targets": min(evaluate.n_targets, entry.quick_targets)})
    seed = draw_seed() if spec.seed is None else spec.seed
    budget = spec.budget.model_copy(update={"trials": trials})
    return spec.model_copy(update={"seed": seed, "budget": budget, "method": method, "evaluate": evaluate})


def memory_needed(spec: ExperimentSpec) -> tuple[float, str]:
    """An estimate of the memory a run of the (resolved) spec needs at its peak, bytes, and the
    term that dominates it, in words."""
    terms = METHODS.get(spec.method.kind).memory(spec)
    biggest = max(terms, key=lambda t: t[0], default=(0.0, ""))
    return BASE_BYTES + sum(b for b, _ in terms), biggest[1]


#: A run estimated to take longer than this is said so before it starts (with a line a minute
#: while it runs); one estimated beyond MAX_WORK_S is refused: no experiment needs a month.
LONG_RUN_S = 600.0
MAX_WORK_S = 30 * 86400.0


def work_needed(spec: ExperimentSpec) -> tuple[float, str]:
    """An estimate of the time a run of the (resolved) spec takes, seconds, and the term that
    dominates it, in words."""
    terms = METHODS.get(spec.method.kind).work(spec)
    biggest = max(terms, key=lambda t: t[0], default=(0.0, ""))
    return sum(s for s, _ in terms), biggest[1]


def duration(seconds: float) -> str:
    """A time as a person says it: 40 s, 12 min, 3.5 h, 9 days."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:,.0f} days"


def preflight(spec: ExperimentSpec, limit: float, machine: bool = True) -> tuple[str | None, str | None]:
    """What stops a (resolved) run before it starts, and what is said about it: (a sentence
    refusing it, or None; a warning, or None). It is refused when it would need more memory than
    ``limit`` bytes or more time than MAX_WORK_S, and warned about when it takes more than
    LONG_RUN_S."""
    if why := memory_problem(spec, limit, machine):
        return why, None
    seconds, what = work_needed(spec)
    if seconds > MAX_WORK_S:
        return (
            f"{spec.name}: this run would take about {duration(seconds)} ({what}), more than the "
            f"{duration(MAX_WORK_S)} nrc runs at most; lower it",
            None,
        )
    if seconds > LONG_RUN_S:
        return None, f"{spec.name}: this run is estimated to take about {duration(seconds)} ({what})"
    return None, None


def available_memory() -> float:
    """Memory the machine can give a run now (MemAvailable), bytes; its physical memory where
    that is not known."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return float("inf")


def memory_problem(spec: ExperimentSpec, limit: float, machine: bool = True) -> str | None:
    """A sentence refusing a run estimated to need more than ``limit`` bytes (None if it fits)."""
    need, why = memory_needed(spec)
    if need <= limit:
        return None
    what = "the memory this machine has available" if machine else "--max-memory"
    return (
        f"{spec.name}: this run would need about {need / 2**30:.1f} GiB ({why}), more than the "
        f"{limit / 2**30:.1f} GiB of {what}; lower it, or raise --max-memory if the estimate is wrong"
    )


def run(spec: ExperimentSpec, *, quick: bool = False, progress: Progress | None = None) -> RunResult:
    """Run one experiment. A run that produces non-finite numbers comes back with
    ``status="diverged"`` and the reason, not with NaN metrics."""
    spec = resolve(spec, quick=quick)
    entry = METHODS.get(spec.method.kind)
    rng = streams(spec.seed)
    plant = spec.plant.build(spec.perturb, rng.plant)
    method = entry(spec.method)
    started = now()
    start = time.perf_counter()
    status, error, metrics, out, missed = "ok", None, {}, Evaluation({}), []
    try:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            fitted = method.fit(plant, rng.train, spec.budget.trials, progress)
            if fitted is not method:
                raise TypeError(f"{entry.__name__}.fit must return self")
            if entry.learns and not quick:  # wear scheduled after learning had ended: say so
                missed = [(e, plant.cost) for e in plant.pending]
            plant.apply_due(everything=True)  # the world as it ends up, for whatever did not learn
            # on a copy: what the measurement moves is not spent from the learning budget
            out = method.evaluate(copy.deepcopy(plant), rng.evaluate, spec.evaluate.n_targets)
            metrics = {k: float(v) for k, v in out.metrics.items()}
        bad = sorted(k for k, v in metrics.items() if not math.isfinite(v))
        if out.diverged:  # unstable, but measured: the metrics say how far
            status, error = "diverged", out.diverged
        elif out.collapsed:  # a collapsed learner's metrics may be undefined (no reach succeeded)
            status, error = "collapsed", out.collapsed
        elif bad:
            raise Diverged(f"non-finite metrics: {', '.join(bad)}")
    except Stalled as exc:
        status, error = "stalled", str(exc)
    except (Diverged, FloatingPointError, OverflowError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
        # numbers that left the floating-point range on the way (the spec was valid)
        status, error = "diverged", f"{type(exc).__name__}: {exc}" if not isinstance(exc, Diverged) else str(exc)
    wall = time.perf_counter() - start
    return RunResult(
        spec=spec,
        metrics=metrics,
        claims=check_claims(spec, metrics, judged=not quick),
        quick=quick,
        history=out.history,
        arrays=out.arrays,
        timings=out.timings,
        versions=versions(),
        wall_s=wall,
        status=status,
        error=error,
        warnings=list(out.warnings) + [after_learning(e, cost, plant.cost_unit, entry) for e, cost in missed],
        digest=setup_digest(spec),
        provenance=provenance(started, now()),
    )


def after_learning(event, cost: int, unit: str, entry) -> str:
    """The warning for a perturbation scheduled at or after the plant cost learning ended at: the
    plant meets wear on its own clock, so a learner meets all wear due while it learns; this
    one it could not (under --quick's smaller budgets that is expected, and not said)."""
    return (
        f"the {event.kind} perturbation at {event.at:,} {unit} came after {entry.name} had stopped learning "
        f"(at {cost:,} {unit}); it was applied before the evaluation, and no recovery was learned"
    )


def now() -> str:
    """The time now, UTC, to the second (ISO 8601)."""
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


def provenance(started: str, ended: str) -> dict[str, str | bool | None]:
    """Where and when a run was made, for ``provenance.json``: nrc's version and, where nrc runs
    from a git checkout, its commit and whether the tree had changes; the host; start and end."""
    commit, dirty = checkout()
    return {
        "nrc": versions()["nrc"],
        "commit": commit,
        "dirty": dirty,
        "host": platform.node(),
        "started": started,
        "ended": ended,
    }


@functools.cache
def checkout() -> tuple[str | None, bool | None]:
    """(commit, whether the tracked files differ from it) of the git checkout nrc's package lies
    in; (None, None) for an installed nrc or where git cannot say. Asked once a process."""
    root = Path(__file__).resolve().parent.parent
    if not (root / ".git").exists():
        return None, None
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=True)  # fmt: skip
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=10, check=True)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None, None
    return head.stdout.strip() or None, bool(status.stdout.strip())


def versions() -> dict[str, str]:
    """The software a run used, for ``versions.json``."""

    def installed(dist: str) -> str:
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return "not installed"

    out = {"nrc": installed("nrc"), "python": platform.python_version(), "platform": platform.platform()}
    return out | {dist: installed(dist) for dist in ("numpy", "scipy", "pydantic", "pymunk", "matplotlib")}
