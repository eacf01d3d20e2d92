"""What every method shares: the sklearn-shaped interface and the positioning report.

A method's constructor only stores its config; ``fit(plant, rng, trials, progress)`` learns
(or, for a baseline, takes its factory model of the plant) and returns ``self``;
``evaluate(plant, rng, n)`` measures it on ``n`` held-out targets and returns an
:class:`Evaluation` (metrics, learning curves, arrays, timings, warnings, a collapse). State
learned by ``fit`` ends in ``_``; ``evaluate`` changes none of it and is given a copy of the
plant as it stands after learning, so what it moves is not spent from the budget. The runner
owns the seed, the clock and the budget.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from nrc_cli.plants.workcell import Workcell

Progress = Callable[[int, int], None]


@dataclass
class Evaluation:
    """What ``evaluate`` returns: the metrics (name -> float, the unit in the name); the learning
    curves (``history``, columns of equal length, the first the x axis); ``arrays`` for the run
    folder and the figures; ``timings`` (not deterministic, so not metrics); ``warnings`` (what
    went wrong without stopping the run); ``collapsed``, why the learner collapsed (its answers
    nearly constant, its hidden units saturated) or None: the run then ends "collapsed"."""

    metrics: dict[str, float]
    history: dict[str, np.ndarray] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    collapsed: str | None = None


class Method:
    """Base class: stores the config; subclasses learn in ``fit`` and measure in ``evaluate``.

    What the program must know about a method is declared on its class (``nrc list-methods``,
    spec validation and the runner read it; ``METHODS`` is a plain list of the classes):

    - ``name``, ``config_model`` (its pydantic model, whose ``kind`` is ``name``), ``summary``,
      ``reference`` (book section, paper);
    - ``plants`` and ``sensors``: the plant and sensor kinds it works with; ``example_plant``:
      what a smoke run adds to a default plant config (the sensor it needs, a workspace);
    - ``metrics``: every metric ``evaluate`` returns; ``perturb_metrics``: those added when the
      spec perturbs the plant; ``config_metrics(config)``: those only some settings report;
    - ``learns``; ``budget_unit`` (what a trial is: plant calls, reaches, simulated seconds);
      ``default_trials`` and ``quick_trials`` (its budget and its smoke budget; 0 for a method
      with no trials); ``quick_caps``: method settings a ``--quick`` run caps too;
    - ``seeded``: what the run's seed draws in it;
    - ``check(plant_config, config)``: a sentence refusing a pair it cannot work with, or None;
    - ``memory(spec)``: the memory a run of a resolved spec needs, as (bytes, what for) terms;
    - ``figures``: the figures of its run folder (names of :mod:`nrc_cli.plots` figures).
    """

    name: ClassVar[str]
    config_model: ClassVar[type]
    summary: ClassVar[str]
    reference: ClassVar[str]
    plants: ClassVar[tuple[str, ...]]
    sensors: ClassVar[tuple[str, ...]] = ("direct", "stereo")
    example_plant: ClassVar[dict[str, Any] | None] = None
    metrics: ClassVar[tuple[str, ...]]
    perturb_metrics: ClassVar[tuple[str, ...]] = ()
    learns: ClassVar[bool] = False
    budget_unit: ClassVar[str] = "trials"
    default_trials: ClassVar[int] = 0
    quick_trials: ClassVar[int] = 0
    quick_caps: ClassVar[dict[str, int]] = {}
    seeded: ClassVar[str] = ""
    figures: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def check(cls, plant_config: Any, config: Any) -> str | None:
        return None

    @classmethod
    def config_metrics(cls, config: Any) -> tuple[str, ...]:
        return ()

    @classmethod
    def memory(cls, spec: Any) -> list[tuple[float, str]]:
        return []

    def __init__(self, config: Any) -> None:
        self.config = config

    def fit(self, plant: Workcell, rng: np.random.Generator, trials: int, progress: Progress | None = None) -> Method:
        raise NotImplementedError

    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        raise NotImplementedError


#: Memory estimates: a run's peak is dominated by arrays over its held-out targets (every
#: posture, hand and sensor reading of every target at once) or over its trials. The bytes per
#: item are measured (``/usr/bin/time -v`` on 10^5 and 10^6 targets), with a margin.
def targets_memory(spec: Any, per_target: float) -> list[tuple[float, str]]:
    n = spec.evaluate.n_targets
    return [(n * per_target, f"evaluate.n_targets = {n:,} held-out targets")]


def needs_closed_form(plant_config: Any, method_config: Any) -> str | None:
    """The method (or its measurements) needs closed-form IK of the arm."""
    if not plant_config.closed_form_ik:
        return (
            f"plant: {method_config.kind} needs closed-form inverse kinematics, which a "
            f"{plant_config.dof}-link planar arm does not have (it is redundant for a 2-D target); "
            "use dls-ik, or 2 links"
        )
    return None


#: Below this collapse_spread_ratio the learner's postures have collapsed onto a point or a
#: curve; at or above this saturated_fraction its hidden layer has stopped learning.
COLLAPSED_SPREAD, SATURATED = 0.05, 0.9


def collapse_reason(spread: float | None = None, saturated: float | None = None) -> str | None:
    """Why a learner counts as collapsed (None if it does not): its outputs nearly constant
    over the targets, or its hidden units saturated."""
    if spread is not None and np.isfinite(spread) and spread < COLLAPSED_SPREAD:
        return (
            f"the postures have collapsed (collapse_spread_ratio {spread:.3g} < {COLLAPSED_SPREAD}): the "
            "controller gives nearly the same answer whatever the target"
        )
    if saturated is not None and saturated >= SATURATED:
        return (
            f"{100 * saturated:.0f}% of the hidden units are saturated (saturated_fraction >= {SATURATED}): "
            "learning has stopped; lower method.lr"
        )
    return None


#: The metrics :func:`positioning_metrics` returns, for the registry entries that use it.
POSITIONING_METRICS = (
    "pos_err_mean_mm",
    "pos_err_p95_mm",
    "pos_err_max_mm",
    "pos_err_mean_pct_reach",
    "success_rate",
    "unreachable_targets",
    "unreachable_err_mean_mm",
    "unreachable_floor_mm",
    "unsolved_targets",
    "unseen_targets",
)


#: What a learning method adds when the spec perturbs the plant (see ``perturb`` in the spec).
PERTURB_METRICS = (
    "err_before_perturb_mm",
    "err_after_perturb_mm",
    "recover_plant_calls",
    "recovered",
)


def recovery_metrics(clock: list[float], err: list[float], before: int, after: int) -> dict[str, float]:
    """The PERTURB_METRICS from a learning curve (``clock``: plant calls or trials; ``err``: held-out
    error in mm) and the indices of its points just before and just after a perturbation.

    The error before is the mean of the last five points (one alone is noisy); recovery is the
    first point after at or below twice that, counted from the change (``recovered`` 0, and the
    rest of the run counted, if it never gets there).
    """
    level = float(np.mean(err[max(0, before - 4) : before + 1]))
    back = next((i for i in range(after, len(err)) if err[i] <= 2.0 * level), None)
    return {
        "err_before_perturb_mm": level,
        "err_after_perturb_mm": float(err[after]),
        "recover_plant_calls": float((clock[back] if back is not None else clock[-1]) - clock[after]),
        "recovered": float(back is not None),
    }


def positioning_metrics(
    plant: Workcell, targets: np.ndarray, reached: np.ndarray, tolerance_mm: float
) -> dict[str, float]:
    """The positioning report shared by every reaching method.

    ``reached`` holds where the hand went, NaN for targets the controller declined to move to
    (it found no solution, or its sensor did not see the target). The errors (``pos_err_*``) are
    over the reachable targets it moved to, so that a workspace poking outside the arm's reach
    does not dominate them (a learned controller always moves; analytic-ik declines an
    unreachable target); the unreachable targets it moved to are reported apart
    (``unreachable_err_mean_mm``) beside the least error any controller can have on them, their
    distance to the nearest point the arm reaches (``unreachable_floor_mm``); both 0 when every
    target is reachable. ``success_rate`` is the fraction of the reachable targets it reached
    within ``tolerance_mm``, so declining a reachable target counts against it and declining an
    unreachable one does not.
    """
    reachable = np.asarray(plant.arm.reachable(targets))
    moved = ~np.isnan(reached).any(axis=1)
    err_all = 1000.0 * np.linalg.norm(reached - targets, axis=1)  # NaN where not moved
    counted = moved & reachable
    err_mm = err_all[counted] if counted.any() else np.array([np.nan])
    hit = counted & (err_all <= tolerance_mm)
    n_reachable = int(reachable.sum())
    out_moved = moved & ~reachable
    return {
        "pos_err_mean_mm": float(np.mean(err_mm)),
        "pos_err_p95_mm": float(np.percentile(err_mm, 95)),
        "pos_err_max_mm": float(np.max(err_mm)),
        "pos_err_mean_pct_reach": float(np.mean(err_mm) / (10.0 * plant.arm.reach)),
        "success_rate": float(hit.sum() / n_reachable) if n_reachable else float("nan"),
        "unreachable_targets": float(len(targets) - n_reachable),
        "unreachable_err_mean_mm": float(err_all[out_moved].mean()) if out_moved.any() else 0.0,
        "unreachable_floor_mm": float(reach_floor_mm(plant.arm, targets[~reachable]).mean())
        if n_reachable < len(targets)
        else 0.0,
        "unsolved_targets": float((reachable & ~moved).sum()),
        "unseen_targets": float((~np.asarray(plant.sensor.in_view(targets))).sum()),
    }


def drawn_arms(plant: Workcell, postures: np.ndarray, n: int = 3) -> np.ndarray:
    """The real arm (as it stands, worn or not) in the first ``n`` of the postures it was sent to,
    as link positions (n, links + 1, dim), for the reach figure."""
    q = postures[~np.isnan(postures).any(axis=1)][:n]
    return plant.arm.link_positions(q + plant.offset) if len(q) else np.zeros((0, plant.arm.dof + 1, plant.arm.dim))


def reach_floor_mm(arm, x: np.ndarray, starts: int = 8, iterations: int = 60) -> np.ndarray:
    """Distance from each target x (N, dim) to the nearest point the arm can reach, mm: the
    least error any controller can have on it. Damped Gauss-Newton steps on |x - fk(q)|^2,
    clipped to 0.5 rad and projected into the joint limits, from the home posture and ``starts``
    postures drawn with a fixed generator (so it is deterministic); the least residual wins.
    Near the singular stretched or folded arm the steps converge slowly: the floor is good to
    about a millimetre, an upper bound of the true distance."""
    rng = np.random.default_rng(0)
    best = np.full(len(x), np.inf)
    eye = np.eye(arm.dim)
    for k in range(starts + 1):
        q = np.tile(arm.home(), (len(x), 1)) if k == 0 else arm.sample_joints(len(x), rng)
        for _ in range(iterations):
            e = x - arm.fk(q)
            J = arm.jacobian(q)
            Jt = np.swapaxes(J, 1, 2)
            dq = (Jt @ np.linalg.solve(J @ Jt + 1e-4 * eye, e[..., None]))[..., 0]
            dq *= np.minimum(1.0, 0.5 / np.maximum(np.linalg.norm(dq, axis=1), 1e-300))[:, None]
            q = np.clip(q + dq, arm.lower, arm.upper)
        best = np.minimum(best, np.linalg.norm(x - arm.fk(q), axis=1))
    return 1000.0 * best


class IKMethod(Method):
    """What the inverse-kinematics baselines share: the arms, every target solved at once."""

    plants = ("planar-arm", "arm3")
    figures = ("reach", "learning_curve")
    metrics = POSITIONING_METRICS
    seeded = "targets, sensor noise"

    @classmethod
    def memory(cls, spec: Any) -> list[tuple[float, str]]:
        """Every target's solutions, postures and hand at once."""
        return targets_memory(spec, 1000.0)
