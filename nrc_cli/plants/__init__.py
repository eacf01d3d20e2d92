"""What is controlled. Each plant kind is one file: its runtime class and its spec section (a
config model declaring the kind's name, summary and reference, whose ``build`` makes the runtime
plant); the protocol every plant and every arm follows is in :mod:`nrc_cli.plants.base`.

``PLANTS`` is the one list of plant kinds a spec can name: the config classes themselves, each
imported when a spec first names it (as are the names below, on first use).
"""

from __future__ import annotations

import importlib
import sys

from nrc_cli.lazy import Listing
from nrc_cli.registry import Registry

PLANTS = Registry(
    "plant",
    {
        "planar-arm": "planar_arm:PlanarArmConfig",
        "arm3": "arm3:Arm3Config",
        "arm3-dynamics": "arm3_dynamics:Arm3DynamicsConfig",
        "rooms": "rooms:RoomsConfig",
        "road-vehicle": "road_vehicle:RoadVehicleConfig",
        "soft-arm": "soft_arm:SoftArmConfig",
    },
    package=__name__,
)

#: What ``from nrc_cli.plants import X`` finds, and the module it is in.
_EXPORTS = {
    "SOLUTION_NAMES": "arm3",
    "Arm": "base",
    "Arm3": "arm3",
    "Arm3Config": "arm3",
    "Arm3Dynamics": "arm3_dynamics",
    "Arm3DynamicsConfig": "arm3_dynamics",
    "Command": "base",
    "LinkInertia": "arm3_dynamics",
    "PlanarArm": "planar_arm",
    "PlanarArmConfig": "planar_arm",
    "Plant": "base",
    "RoadVehicle": "road_vehicle",
    "RoadVehicleConfig": "road_vehicle",
    "Rooms": "rooms",
    "RoomsConfig": "rooms",
    "SoftArm": "soft_arm",
    "SoftArmConfig": "soft_arm",
    "Workcell": "workcell",
    "simulate": "arm3_dynamics",
    "stepper": "arm3_dynamics",
}

__all__ = ["PLANTS", *_EXPORTS]


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


# nrc_cli.plants() lists them (the Python API's nrc.plants(); see nrc_cli.lazy.Listing)
sys.modules[__name__].__class__ = Listing
