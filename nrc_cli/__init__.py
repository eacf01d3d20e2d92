"""nrc: the classic neural robot controllers, runnable, measured and compared."""

from __future__ import annotations

__version__ = "0.1.0"
