"""Global and local path planners on an occupancy grid (section 8.3.1), one file each, all
called as ``plan(free, start, goal, rng, **options) -> Plan``: ``PLANNERS`` names them."""

from __future__ import annotations

from nrc_cli.planning import a_star, annealing, distance_transform, potential_field
from nrc_cli.planning.grid import Plan

PLANNERS = {
    "distance-transform": distance_transform.plan,
    "a-star": a_star.plan,
    "potential-field": potential_field.plan,
    "annealing": annealing.plan,
}

__all__ = ["PLANNERS", "Plan"]
