"""Modules imported where they are first used, so that the command line starts at once.

``nrc --help`` needs typer and nothing else; numpy, pydantic's models of every method, scipy and
matplotlib are loaded by the commands that use them. A :class:`LazyModule` stands for a module
and imports it on the first attribute asked of it (after that the lookup is Python's own
``sys.modules``).
"""

from __future__ import annotations

import importlib
from types import ModuleType


class LazyModule:
    """A module, imported on first use: ``runner = LazyModule("nrc_cli.runner")``."""

    def __init__(self, name: str) -> None:
        self._name = name

    def _module(self) -> ModuleType:
        return importlib.import_module(self._name)

    def __getattr__(self, attr: str):
        return getattr(self._module(), attr)

    def __repr__(self) -> str:
        return f"<lazy module {self._name!r}>"


class Listing(ModuleType):
    """A package that is also the Python API's listing of itself: ``nrc_cli.methods()`` and
    ``nrc_cli.plants()`` (``import nrc_cli as nrc; nrc.methods()``) list the registries, while
    ``nrc_cli.methods.METHODS`` is the registry itself. A package's name on its parent is the
    package once it is imported, so the listing function lives on the package's class."""

    def __call__(self) -> list[dict]:
        from nrc_cli import api

        return getattr(api, self.__name__.rsplit(".", 1)[-1])()
