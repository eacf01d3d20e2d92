"""What is controlled. Plain classes over numpy arrays; they know nothing of specs or methods.

``PLANTS`` is the one list of plant kinds a spec can name.
"""

from __future__ import annotations

from nrc_cli.plants.arm3 import SOLUTION_NAMES, Arm3
from nrc_cli.plants.arm3_dynamics import Arm3Dynamics, LinkInertia, simulate, stepper
from nrc_cli.plants.configs import Arm3Config, Arm3DynamicsConfig, PlanarArmConfig
from nrc_cli.plants.planar_arm import PlanarArm
from nrc_cli.plants.workcell import Workcell
from nrc_cli.registry import PlantEntry, Registry

PLANTS: Registry[PlantEntry] = Registry(
    "plant",
    [
        PlantEntry(
            name="planar-arm",
            config=PlanarArmConfig,
            summary="n-link planar arm (default 2 x 0.5 m), 2-D hand positioning",
            reference="ch. 8.1.1 Approach 1; Psaltis, Sideris & Yamamura 1988",
        ),
        PlantEntry(
            name="arm3",
            config=Arm3Config,
            summary="elbow manipulator of fig. 8.1 without wrist (base, shoulder, elbow), 3-D positioning",
            reference="ch. 8 introduction, fig. 8.1; Ritter, Martinetz & Schulten 1989",
        ),
        PlantEntry(
            name="arm3-dynamics",
            config=Arm3DynamicsConfig,
            summary="arm3 with masses, inertias, friction, gravity and a payload, simulated at 1 ms steps",
            reference="ch. 8 introduction (dynamics), ch. 8.2; Kawato, Furukawa & Suzuki 1987",
        ),
    ],
)

__all__ = [
    "PLANTS",
    "SOLUTION_NAMES",
    "Arm3",
    "Arm3Dynamics",
    "LinkInertia",
    "PlanarArm",
    "Workcell",
    "simulate",
    "stepper",
]
