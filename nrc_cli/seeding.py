"""Seeds: one integer per run, spawned into independent generators for each consumer.

Nothing in nrc touches numpy's global random state. ``SeedSequence(seed).spawn(3)`` gives the
learning and the held-out evaluation streams of their own (the second and third children), so
adding a random draw to training never changes the evaluation targets. Sensor noise is drawn
from the stream of whoever looks: the training stream while a method learns, the evaluation
stream while it is measured. The first child is the plant's own: what a plant draws to be
built (the rooms of the grid world; the arms draw nothing), so the same seed gives the same
world whatever the method does.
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
    train: np.random.Generator
    evaluate: np.random.Generator
    plant: np.random.Generator


def streams(seed: int) -> Streams:
    plant, train, evaluate = np.random.SeedSequence(seed).spawn(3)
    return Streams(np.random.default_rng(train), np.random.default_rng(evaluate), np.random.default_rng(plant))
