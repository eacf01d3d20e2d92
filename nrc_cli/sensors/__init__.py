"""How the plant is seen: cameras, the stereo pair, direct observation."""

from __future__ import annotations

from nrc_cli.sensors.camera import DirectSensor, PinholeCamera, StereoPair

__all__ = ["DirectSensor", "PinholeCamera", "StereoPair"]
