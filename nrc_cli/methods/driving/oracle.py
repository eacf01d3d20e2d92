"""The geometric oracle of section 8.3.2's comparisons: pure pursuit on the true road (the
teacher ALVINN learns from, at the wheel), with the same car, speed and control rate. It does
not look, so it has no open-loop score; its closed loop is the ceiling of any controller that
steers by pure pursuit at this lookahead (its lateral offsets are pure pursuit's own)."""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np

from nrc_cli.methods.driving.base import DrivingConfig, DrivingMethod, Oracle
from nrc_cli.plants.driving.road_vehicle import RoadVehicle


class PurePursuitOracleConfig(DrivingConfig):
    """Pure pursuit on the true centre line."""

    kind: Literal["pure-pursuit-oracle"]


class PurePursuitOracle(DrivingMethod):
    name = "pure-pursuit-oracle"
    config_model = PurePursuitOracleConfig
    summary = "pure pursuit on the true road (the teacher at the wheel): the ceiling"
    reference = "ch. 8.3.2 (baseline); Coulter 1992"
    metrics = ()
    sensors = ()
    looks: ClassVar[bool] = False

    def fit(self, plant: RoadVehicle, rng: np.random.Generator, trials: int, progress=None) -> PurePursuitOracle:
        return self

    def controller(self, rng: np.random.Generator) -> Oracle:
        return Oracle()
