"""Seeds: one integer per run, spawned into independent generators for each consumer.

Nothing in nrc touches numpy's global random state. ``SeedSequence(seed).spawn`` gives the
plant, the learning and the held-out evaluation streams of their own, so adding a random draw
to training never changes the evaluation targets.
"""

from __future__ import annotations

import secrets
from dataclasses import dataclass

import numpy as np


def draw_seed() -> int:
    """A fresh seed for a spec that gave none (recorded in the run folder and printed)."""
    return secrets.randbelow(2**32)


@dataclass(frozen=True)
class Streams:
    plant: np.random.Generator
    train: np.random.Generator
    evaluate: np.random.Generator


def streams(seed: int) -> Streams:
    plant, train, evaluate = np.random.SeedSequence(seed).spawn(3)
    return Streams(np.random.default_rng(plant), np.random.default_rng(train), np.random.default_rng(evaluate))
