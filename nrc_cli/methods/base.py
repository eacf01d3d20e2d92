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

from nrc_cli.plants.base import Plant

Progress = Callable[[int, int], None]


@dataclass
class Evaluation:
    """What ``evaluate`` returns: the metrics (name -> float, the unit in the name); the learning
    curves (``history``, columns of equal length, the first the x axis); ``arrays`` for the run
    folder and the figures; ``timings`` (not deterministic, so not metrics); ``warnings`` (what
    went wrong without stopping the run); ``collapsed``, why the learner collapsed (its answers
    nearly constant, its hidden units saturated) or None: the run then ends "collapsed";
    ``diverged``, why the controlled system went unstable although every number stayed finite
    (a loop that oscillates): the run ends "diverged", its metrics kept to show how far."""

    metrics: dict[str, float]
    history: dict[str, np.ndarray] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    collapsed: str | None = None
    diverged: str | None = None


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
      with no trials); ``quick_caps``: method settings a ``--quick`` run caps too, and
      ``quick_targets`` its held-out targets;
    - ``seeded``: what the run's seed draws in it (and ``seed_independent(config)``: why a
      configuration would not depend on it at all);
    - ``check(plant_config, config)``: a sentence refusing a pair it cannot work with, or None;
    - ``memory(spec)``: the memory a run of a resolved spec needs, as (bytes, what for) terms;
    - ``work(spec)``: the time it takes, as (seconds, what for) terms: by default
      ``trial_s`` a trial and ``target_s`` a held-out target (measured on this machine class,
      one core), a family whose cost is set by its plant's rates and sizes says so itself;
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
    #: The held-out targets (trials, problems) of a --quick run at most: a smoke run measures on a few.
    quick_targets: ClassVar[int] = 1000
    quick_caps: ClassVar[dict[str, int]] = {}
    seeded: ClassVar[str] = ""
    figures: ClassVar[tuple[str, ...]] = ()
    #: Seconds a trial and a held-out target take (on one core of this machine class, measured
    #: from the suite's runs): what ``work`` estimates a run's time from.
    trial_s: ClassVar[float] = 0.0
    target_s: ClassVar[float] = 0.0

    @classmethod
    def check(cls, plant_config: Any, config: Any) -> str | None:
        return None

    @classmethod
    def config_metrics(cls, config: Any) -> tuple[str, ...]:
        return ()

    @classmethod
    def seed_independent(cls, config: Any) -> str | None:
        """Why this configuration's results would not depend on the run's seed (a multi-seed
        experiment of it is refused), or None when they do."""
        return None

    @classmethod
    def memory(cls, spec: Any) -> list[tuple[float, str]]:
        return []

    @classmethod
    def work(cls, spec: Any) -> list[tuple[float, str]]:
        """The time a run of the resolved spec takes, as (seconds, what for) terms."""
        trials, n = spec.budget.trials or 0, spec.evaluate.n_targets
        return [
            (trials * cls.trial_s, f"budget.trials = {trials:,} {cls.budget_unit}"),
            (n * cls.target_s, f"evaluate.n_targets = {n:,} held-out targets"),
        ]

    def __init__(self, config: Any) -> None:
        self.config = config

    def fit(self, plant: Plant, rng: np.random.Generator, trials: int, progress: Progress | None = None) -> Method:
        raise NotImplementedError

    def evaluate(self, plant: Plant, rng: np.random.Generator, n: int) -> Evaluation:
        raise NotImplementedError


#: Memory estimates: a run's peak is dominated by arrays over its held-out targets (every
#: posture, hand and sensor reading of every target at once) or over its trials. The bytes per
#: item are measured (``/usr/bin/time -v`` on 10^5 and 10^6 targets), with a margin.
def targets_memory(spec: Any, per_target: float) -> list[tuple[float, str]]:
    n = spec.evaluate.n_targets
    return [(n * per_target, f"evaluate.n_targets = {n:,} held-out targets")]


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
