"""Hopfield recall of sonar room maps (Jorgensen 1987; section 8.3.1): a network of one +-1
unit per cell stores the K rooms' maps; a scan from the door is clamped onto it and the
network fills in the rest of the room, which a global planner then plans on.

``rule`` picks the storage (``hebb``, ``covariance``, ``pseudo-inverse``, or the ``dense``
"modern" network with ``beta``), ``update`` the dynamics (``sync``, ``async``), ``clamp`` what
of the scan is held fixed (``scan``: every observed cell; ``echoes``: the occupied ones only;
``none``: the scan is only the initial state), ``init`` where the unknown cells start (``zero``,
``mean``, ``random``). The book's verdict on the plain Hebbian rule, "results ... not very
encouraging", is what correlated rooms make of it; the pseudo-inverse stores them all.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from nrc_cli.methods.mobile.base import PLAN_METRICS, RECALL_METRICS, WORLD_METRICS, MapMethod, MapMethodConfig
from nrc_cli.nets.hopfield import DenseHopfield, Hopfield

HOPFIELD_METRICS = ("iterations_mean", "cycle_rate", "stored_fixed_point_fraction")


class HopfieldMapConfig(MapMethodConfig):
    """A Hopfield network over the cells, storing the rooms' maps."""

    kind: Literal["hopfield-map"]
    rule: Literal["hebb", "covariance", "pseudo-inverse", "dense"] = Field(
        "pseudo-inverse", description="Storage: Hebbian outer products, covariance, pseudo-inverse, or dense."
    )
    update: Literal["sync", "async"] = Field("sync", description="All units at once, or one at a time in random order.")
    clamp: Literal["scan", "echoes", "none"] = Field("scan", description="What of the scan is held fixed in recall.")
    init: Literal["zero", "mean", "random"] = Field("zero", description="Where the unknown cells start.")
    beta: PositiveFloat = Field(0.1, le=1e3, description="dense: the softmax's inverse temperature.")
    max_iterations: int = Field(100, ge=1, le=10_000, description="Synchronous steps (asynchronous: sweeps) at most.")


class HopfieldMap(MapMethod):
    name = "hopfield-map"
    config_model = HopfieldMapConfig
    summary = "a Hopfield network stores the rooms' sonar maps and recalls a room from one door scan"
    reference = "ch. 8.3.1; Jorgensen 1987; Personnaz, Guyon & Dreyfus 1985; Ramsauer et al. 2020"
    metrics = PLAN_METRICS + RECALL_METRICS + WORLD_METRICS + HOPFIELD_METRICS

    def store(self, maps: np.ndarray) -> None:
        cfg = self.config
        self.net_ = DenseHopfield(maps, cfg.beta) if cfg.rule == "dense" else Hopfield(maps, cfg.rule)
        if cfg.rule == "dense":
            self.fixed_ = 1.0
        else:
            self.fixed_ = float(np.mean([self.net_.is_fixed_point(p) for p in maps]))

    def memory_bytes(self) -> int:
        return self.net_.weight_bytes

    def recall(
        self, x: np.ndarray, observed: np.ndarray, rng: np.random.Generator, room: int | None = None
    ) -> tuple[np.ndarray, dict]:
        cfg = self.config
        clamped = {"scan": observed, "echoes": x == 1, "none": np.zeros_like(observed)}[cfg.clamp]
        if cfg.rule == "dense":
            s = x.astype(np.float32)
            out = self.net_.recall(s, clamped)
        else:
            s = self.net_.start(x, observed, cfg.init, rng)
            if cfg.update == "sync":
                out = self.net_.recall_sync(s, clamped, cfg.max_iterations)
            else:
                out = self.net_.recall_async(s, clamped, rng, cfg.max_iterations)
        state = np.where(out.state > 0, 1, -1).astype(np.int8)
        return state, {"iterations": out.iterations, "cycle": out.stop == "cycle"}

    def extra_metrics(self, rec: dict) -> dict[str, float]:
        return {
            "iterations_mean": float(np.mean(rec["iters"])),
            "cycle_rate": float(np.mean(rec.get("cycles", [0.0]))),
            "stored_fixed_point_fraction": self.fixed_,
        }
