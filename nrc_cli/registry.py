"""Named, documented entries for every family of parts a spec can name (plants, methods).

Each family keeps one explicit list in its package's ``__init__.py``; there is no import-time
registration magic, so reading that list tells you everything that exists. The list names each
entry and where it lives (``"analytic-ik": "reaching.analytic_ik:AnalyticIK"``); an entry's
module is imported the first time the entry is asked for, so validating a spec loads its plant
and its method and nothing else.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from typing import Any, ClassVar, Generic, TypeVar, get_args

from pydantic import BaseModel, ConfigDict, ValidationInfo, model_validator

from nrc_cli.errors import UnknownName


def _numeric_not_bool(annotation: Any) -> bool:
    """Whether a field's type takes numbers (anywhere inside: Optional, tuple, list, Annotated)
    but not booleans."""
    found: set[type] = set()

    def walk(tp: Any) -> None:
        if tp in (int, float, bool):
            found.add(tp)
        for arg in get_args(tp):
            walk(arg)

    walk(annotation)
    return bool(found) and bool not in found


def _bools_as_text(value: Any) -> Any:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (list, tuple)):
        return [_bools_as_text(v) for v in value]
    return value


class Config(BaseModel):
    """Base of every config model: unknown keys are errors, defaults are validated too, no
    number may be NaN or infinite, and a boolean is not a number (pydantic would take ``true``
    as 1, so ``seed: true`` would quietly be seed 1; it is handed on as the text 'true', which
    the number field then refuses)."""

    model_config = ConfigDict(extra="forbid", validate_default=True, frozen=True, allow_inf_nan=False, defer_build=True)

    #: Keys this config had and no longer has, each with where what it did went (the error
    #: for such a key says so instead of "unknown key").
    retired: ClassVar[dict[str, str]] = {}

    @model_validator(mode="before")
    @classmethod
    def _retired_keys_read_back(cls, data: Any, info: ValidationInfo) -> Any:
        """A run folder an earlier nrc wrote may hold a retired key: read back (validation
        context ``saved``) it is dropped, its metrics kept as they were measured; a spec given
        to run is refused it, with where it went."""
        if isinstance(data, dict) and cls.retired and (info.context or {}).get("saved"):
            return {k: v for k, v in data.items() if k not in cls.retired}
        return data

    @model_validator(mode="before")
    @classmethod
    def _bool_is_not_a_number(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        out = dict(data)
        for name, field in cls.model_fields.items():
            if name in out and _bools_as_text(out[name]) != out[name] and _numeric_not_bool(field.annotation):
                out[name] = _bools_as_text(out[name])
        return out


E = TypeVar("E")


class Registry(Generic[E]):
    """An ordered mapping of name -> entry (anything with a ``name``: a plant's config class, a
    method class) with a did-you-mean lookup. Entries are given as ``name -> "module:attribute"``
    (the module relative to ``package``) and imported when first asked for; iterating imports
    them all."""

    def __init__(self, family: str, entries: Mapping[str, str], package: str) -> None:
        self.family = family
        self._package = package
        self._where: dict[str, str] = dict(entries)
        self._entries: dict[str, E] = {}

    def add(self, entry: E) -> None:
        """Register one more entry (a plugin, a test's tiny plant); see ``testing.registered``."""
        if entry.name in self._where:
            raise ValueError(f"duplicate {self.family} {entry.name!r}")
        self._where[entry.name] = ""  # given, not listed: nothing to import
        self._entries[entry.name] = entry

    def remove(self, name: str) -> None:
        del self._where[name]
        self._entries.pop(name, None)

    def get(self, name: str) -> E:
        if name not in self._where:
            raise UnknownName(self.family, name, self._where)
        if name not in self._entries:
            self._entries[name] = self._load(name)
        return self._entries[name]

    def _load(self, name: str) -> E:
        module, _, attr = self._where[name].partition(":")
        entry = getattr(importlib.import_module(f"{self._package}.{module}"), attr)
        if entry.name != name:  # the list and the class disagree: a mistake in nrc, not the user's
            where = self._where[name]
            raise RuntimeError(f"{self.family} {name!r} is listed at {where}, whose entry is named {entry.name!r}")
        return entry

    def module_of(self, name: str) -> str | None:
        """The module a listed entry is in (imported or not); None for an entry given by ``add``."""
        module = self._where[name].partition(":")[0]
        return f"{self._package}.{module}" if module else None

    def names(self) -> list[str]:
        return list(self._where)

    def __iter__(self) -> Iterator[E]:
        return iter([self.get(name) for name in self._where])

    def __contains__(self, name: object) -> bool:
        return name in self._where

    def __len__(self) -> int:
        return len(self._where)
