"""What ``nrc list-methods``, ``nrc list-plants`` and ``nrc schema`` print, without importing
every method to print it.

Those commands must start at once, and the registries they describe are a hundred pydantic
models in fifty modules (numpy, pydantic and their building take about 0.3 s). The listing is
therefore also stored beside this module (``listing.json``, package data), written from the
registries by ``python -m nrc_cli.listing``; a test keeps it equal to what the registries say.
A process that registered an extension (a test, a Python session, with
``nrc_cli.testing.registered``) is answered from the registries, live.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

STORED = Path(__file__).with_name("listing.json")


def live() -> dict[str, Any]:
    """The listing from the registries themselves (imports every plant and method)."""
    from nrc_cli.methods import METHODS
    from nrc_cli.plants import PLANTS
    from nrc_cli.spec import ExperimentSpec, Suite

    methods = [
        {
            "name": e.name,
            "plants": list(e.plants),
            "learns": e.learns,
            "budget": e.budget_unit if e.default_trials else "-",
            "summary": e.summary,
            "seed_draws": e.seeded,
            "reference": e.reference,
        }
        for e in METHODS
    ]
    plants = [
        {"name": p.name, "summary": p.summary, "methods": [m.name for m in METHODS if p.name in m.plants],
         "reference": p.reference}
        for p in PLANTS
    ]  # fmt: skip
    return {
        "methods": methods,
        "plants": plants,
        "schema": ExperimentSpec.model_json_schema(),
        "suite_schema": Suite.model_json_schema(),
    }


def _extended() -> bool:
    """Whether this process registered a plant or a method of its own (``testing.registered``),
    which the stored listing cannot know."""
    registries = [
        getattr(sys.modules.get(package), name, None)
        for package, name in (("nrc_cli.methods", "METHODS"), ("nrc_cli.plants", "PLANTS"))
    ]
    return any(r is not None and any(r.module_of(n) is None for n in r.names()) for r in registries)


def current() -> dict[str, Any]:
    """The registries' listing: live when this process registered an entry of its own (or if
    the stored one is missing), else the stored one."""
    if _extended() or not STORED.is_file():
        return live()
    try:
        return json.loads(STORED.read_text())
    except (OSError, ValueError):
        return live()


def write() -> None:
    STORED.write_text(json.dumps(live(), indent=1, sort_keys=False) + "\n")


if __name__ == "__main__":
    write()
    print(f"wrote {STORED}")
