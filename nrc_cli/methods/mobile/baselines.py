"""The baselines of the room-map recall (section 8.3.1): what a working memory of maps adds,
and what it could add at best. Each is a method of its own; a run of one on the network's seed
meets the network's rooms, scans and goals (``configs/hopfield-map-baselines.yaml``).

- ``nearest-map``: the stored map that agrees most with the scan on the cells the scan saw,
  with the scan written over it (a matcher, K N values, against the network's N^2 weights);
- ``scan-only``: planning on the scan alone, the unknown cells as free (``unknown: free``) or
  as occupied (``unknown: occupied``): no memory at all;
- ``stored-map``: planning on the true room's stored map with the scan over it: the ceiling
  of any memory of these maps (it is told the room).
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from nrc_cli.methods.mobile.base import PLAN_METRICS, RECALL_METRICS, WORLD_METRICS, MapMethod, MapMethodConfig


class NearestMapConfig(MapMethodConfig):
    """The stored map agreeing most with the scan's observed cells, the scan written over it."""

    kind: Literal["nearest-map"]


class NearestMap(MapMethod):
    name = "nearest-map"
    config_model = NearestMapConfig
    summary = "the stored map with the largest agreement on the scan's cells, the scan written over it"
    reference = "ch. 8.3.1 (baseline); Jorgensen 1987"
    metrics = PLAN_METRICS + RECALL_METRICS + WORLD_METRICS

    def recall(
        self, x: np.ndarray, observed: np.ndarray, rng: np.random.Generator, room: int | None = None
    ) -> tuple[np.ndarray, dict]:
        k = int(np.argmax(self.maps_.astype(np.int32) @ x.astype(np.int32)))  # x is 0 where unknown
        return np.where(observed, x, self.maps_[k]).astype(np.int8), {}


class ScanOnlyConfig(MapMethodConfig):
    """The scan alone, no memory."""

    kind: Literal["scan-only"]
    unknown: Literal["free", "occupied"] = Field("free", description="What an unseen cell is taken to be.")


class ScanOnly(MapMethod):
    name = "scan-only"
    config_model = ScanOnlyConfig
    summary = "planning on the door scan alone, the unseen cells taken as free or as occupied"
    reference = "ch. 8.3.1 (baseline)"
    metrics = PLAN_METRICS + WORLD_METRICS
    identifies: ClassVar[bool] = False

    def memory_bytes(self) -> int:
        return 0

    def recall(
        self, x: np.ndarray, observed: np.ndarray, rng: np.random.Generator, room: int | None = None
    ) -> tuple[np.ndarray, dict]:
        fill = 1 if self.config.unknown == "occupied" else -1
        return np.where(observed, x, fill).astype(np.int8), {}


class StoredMapConfig(MapMethodConfig):
    """The true room's stored map with the scan over it: the ceiling."""

    kind: Literal["stored-map"]


class StoredMap(MapMethod):
    name = "stored-map"
    config_model = StoredMapConfig
    summary = "planning on the true room's stored map with the scan over it (told the room: the ceiling)"
    reference = "ch. 8.3.1 (baseline)"
    metrics = PLAN_METRICS + RECALL_METRICS + WORLD_METRICS

    def recall(
        self, x: np.ndarray, observed: np.ndarray, rng: np.random.Generator, room: int | None = None
    ) -> tuple[np.ndarray, dict]:
        return np.where(observed, x, self.maps_[room]).astype(np.int8), {}
