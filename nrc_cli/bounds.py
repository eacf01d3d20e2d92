"""The bounded numbers every spec section is made of: lengths, positions, angles, noise and any
other setting, each finite and within a bound far from floating-point overflow (a spec is
refused beyond it, in one line that says which bound)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

#: No arm, camera or workspace of nrc is bigger than this: a bound that keeps every length
#: and position a spec can give far from floating-point overflow.
MAX_METRES = 1000.0
Metres = Annotated[float, Field(gt=0, le=MAX_METRES)]
Position = Annotated[float, Field(ge=-MAX_METRES, le=MAX_METRES)]
#: Angles of joints and postures, rad: within 10 (about a turn and a half either way; no arm
#: of the chapter turns further).
MAX_RADIANS = 10.0
Radians = Annotated[float, Field(ge=-MAX_RADIANS, le=MAX_RADIANS)]
#: Any other setting: finite and at most a million in size (a gain, a direction, a rotation).
MAX_SETTING = 1e6
Setting = Annotated[float, Field(ge=-MAX_SETTING, le=MAX_SETTING)]
#: A standard deviation of sensor noise, in the sensor's unit: at most a thousand.
Noise = Annotated[float, Field(ge=0, le=1e3)]
Vec3 = tuple[Setting, Setting, Setting]
Point3 = tuple[Position, Position, Position]
