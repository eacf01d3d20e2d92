"""Named, documented entries for every family of parts a spec can name (plants, methods).

Each family keeps one explicit list in its package's ``__init__.py``; there is no import-time
registration magic, so reading that list tells you everything that exists.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Generic, TypeVar, get_args

from pydantic import BaseModel, ConfigDict, model_validator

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

    model_config = ConfigDict(extra="forbid", validate_default=True, frozen=True, allow_inf_nan=False)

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


@dataclass(frozen=True)
class PlantEntry:
    """A plant kind: its config model (whose ``build`` makes the runtime object) and summary."""

    name: str
    config: type[Config]
    summary: str
    reference: str


@dataclass(frozen=True)
class MethodEntry:
    """A method: config model, factory, the plant kinds it accepts, its budgets and metrics.

    ``default_trials``/``quick_trials`` are its budget in trials (plant calls for the
    feed-forward controllers, reaches for the eye-in-hand ones; 0 for a method with no trials);
    ``learns`` says whether it learns; ``metrics`` names every metric its ``evaluate``
    returns, so a spec's claims can be checked before anything runs; ``perturb_metrics`` are
    added when the spec perturbs the plant; ``sensors`` are the plant sensor kinds it can use;
    ``example_plant`` is what its smoke runs add to a default plant config; ``check(plant, method)`` may
    refuse a pair of configs it cannot work with, in a sentence; ``config_metrics(method)`` names
    the metrics only some of its settings report; ``quick_caps`` are method settings a
    ``--quick`` run caps (such as the length of a test run), as the budget is capped;
    ``budget_unit`` says what a trial is; ``memory(spec)`` estimates the memory a run of a
    resolved spec needs, as (bytes, what for) terms, so that a run too large for the machine is
    refused before it starts; ``seeded`` says what the seed draws in a run of the method.
    """

    name: str
    config: type[Config]
    factory: Callable[[Any], Any]
    plants: tuple[str, ...]
    summary: str
    reference: str
    metrics: tuple[str, ...]
    default_trials: int = 0
    quick_trials: int = 0
    check: Callable[[Any, Any], str | None] | None = None
    sensors: tuple[str, ...] = ("direct", "stereo")
    perturb_metrics: tuple[str, ...] = ()
    learns: bool = False
    example_plant: dict[str, Any] | None = None
    config_metrics: Callable[[Any], tuple[str, ...]] | None = None
    quick_caps: dict[str, int] | None = None
    budget_unit: str = "trials"
    memory: Callable[[Any], list[tuple[float, str]]] = lambda spec: []
    seeded: str = ""


E = TypeVar("E", PlantEntry, MethodEntry)


class Registry(Generic[E]):
    """An ordered mapping of name -> entry with a did-you-mean lookup."""

    def __init__(self, family: str, entries: Iterable[E]) -> None:
        self.family = family
        self._entries: dict[str, E] = {}
        for entry in entries:
            if entry.name in self._entries:
                raise ValueError(f"duplicate {family} {entry.name!r}")
            self._entries[entry.name] = entry

    def get(self, name: str) -> E:
        try:
            return self._entries[name]
        except KeyError:
            raise UnknownName(self.family, name, self._entries) from None

    def names(self) -> list[str]:
        return list(self._entries)

    def __iter__(self) -> Iterator[E]:
        return iter(self._entries.values())

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __len__(self) -> int:
        return len(self._entries)
