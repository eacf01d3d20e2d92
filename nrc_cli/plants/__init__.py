"""What is controlled. Each plant kind is one file: its runtime class and its spec section (a
config model declaring the kind's name, summary and reference, whose ``build`` makes the runtime
plant); the protocol every plant and every arm follows is in :mod:`nrc_cli.plants.base`.

``PLANTS`` is the one list of plant kinds a spec can name: the config classes themselves.
"""

from __future__ import annotations

import sys

from nrc_cli.lazy import Listing
from nrc_cli.plants.arm3 import SOLUTION_NAMES, Arm3, Arm3Config
from nrc_cli.plants.arm3_dynamics import Arm3Dynamics, Arm3DynamicsConfig, LinkInertia, simulate, stepper
from nrc_cli.plants.base import Arm, Command, Plant
from nrc_cli.plants.planar_arm import PlanarArm, PlanarArmConfig
from nrc_cli.plants.road_vehicle import RoadVehicle, RoadVehicleConfig
from nrc_cli.plants.rooms import Rooms, RoomsConfig
from nrc_cli.plants.soft_arm import SoftArm, SoftArmConfig
from nrc_cli.plants.workcell import Workcell
from nrc_cli.registry import Config, Registry

PLANTS: Registry[type[Config]] = Registry(
    "plant", [PlanarArmConfig, Arm3Config, Arm3DynamicsConfig, RoomsConfig, RoadVehicleConfig, SoftArmConfig]
)

__all__ = [
    "PLANTS",
    "SOLUTION_NAMES",
    "Arm",
    "Arm3",
    "Arm3Config",
    "Arm3Dynamics",
    "Arm3DynamicsConfig",
    "Command",
    "LinkInertia",
    "PlanarArm",
    "PlanarArmConfig",
    "Plant",
    "RoadVehicle",
    "RoadVehicleConfig",
    "Rooms",
    "RoomsConfig",
    "SoftArm",
    "SoftArmConfig",
    "Workcell",
    "simulate",
    "stepper",
]

# nrc_cli.plants() lists them (the Python API's nrc.plants(); see nrc_cli.lazy.Listing)
sys.modules[__name__].__class__ = Listing
