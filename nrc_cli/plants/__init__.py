"""What is controlled. Each plant kind is one file: its runtime class and its spec section (a
config model declaring the kind's name, summary and reference, whose ``build`` makes the runtime
plant); the protocol every plant and every arm follows is in :mod:`nrc_cli.plants.base`.

``PLANTS`` is the one list of plant kinds a spec can name: the config classes themselves, each
imported when a spec first names it (as are the names below, on first use).
"""

from __future__ import annotations

import importlib

from nrc_cli.registry import Registry

PLANTS = Registry(
    "plant",
    {
        "planar-arm": "arms.planar_arm:PlanarArmConfig",
        "arm3": "arms.arm3:Arm3Config",
        "arm3-dynamics": "arms.arm3_dynamics:Arm3DynamicsConfig",
        "rooms": "mobile.rooms:RoomsConfig",
        "road-vehicle": "driving.road_vehicle:RoadVehicleConfig",
        "soft-arm": "arms.soft_arm:SoftArmConfig",
    },
    package=__name__,
)

#: What ``from nrc_cli.plants import X`` finds, and the module it is in.
_EXPORTS = {
    "SOLUTION_NAMES": "arms.arm3",
    "Arm": "base",
    "Arm3": "arms.arm3",
    "Arm3Config": "arms.arm3",
    "Arm3Dynamics": "arms.arm3_dynamics",
    "Arm3DynamicsConfig": "arms.arm3_dynamics",
    "Command": "base",
    "LinkInertia": "arms.arm3_dynamics",
    "PlanarArm": "arms.planar_arm",
    "PlanarArmConfig": "arms.planar_arm",
    "Plant": "base",
    "RoadVehicle": "driving.road_vehicle",
    "RoadVehicleConfig": "driving.road_vehicle",
    "Rooms": "mobile.rooms",
    "RoomsConfig": "mobile.rooms",
    "SoftArm": "arms.soft_arm",
    "SoftArmConfig": "arms.soft_arm",
    "Workcell": "arms.workcell",
    "simulate": "arms.arm3_dynamics",
    "stepper": "arms.arm3_dynamics",
}

__all__ = ["PLANTS", *_EXPORTS]


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
