"""JSON-bound values (a module of its own, so that writing a table imports nothing heavy)."""

from __future__ import annotations

import math
from typing import Any


def jsonable(v: Any) -> Any:
    """A copy of a JSON-bound value with every non-finite float replaced by None (JSON has no
    NaN; a missing measurement is null)."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    return v
