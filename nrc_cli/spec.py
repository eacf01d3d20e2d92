"""Experiment specs and suites: the pydantic models, YAML loading, ``--set`` overrides, and the
one-line error sentences a user sees when a file is wrong.

A spec names registry entries, never Python import paths. ``plant`` and ``method`` are
discriminated unions on ``kind`` built from the registries, so a new method is a new spec
kind the day it is registered. The unions are built when the model first is, not at import;
and a spec whose kinds are known is validated by the model narrowed to those two kinds
(:func:`narrowed`), so that ``nrc validate`` imports one plant and one method, not all of them.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
import os
import re
import types
from collections.abc import Iterable
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Union, get_args, get_origin

import yaml
from pydantic import BaseModel, ConfigDict, Discriminator, Field, ValidationError, field_validator, model_validator

from nrc_cli.errors import NrcError, SpecError, UsageError, did_you_mean
from nrc_cli.files import FileProblem, read_bytes, read_text
from nrc_cli.methods import METHODS
from nrc_cli.plants import PLANTS
from nrc_cli.plants.arms.configs import PerturbConfig
from nrc_cli.registry import Config


class Kinds:
    """The type of a spec's ``plant`` or ``method``: a discriminated union on ``kind`` of config
    models, given as a function returning them, called when the spec model is built (the
    annotation ``Annotated[Config, Kinds(...)]``; pydantic asks it for its schema)."""

    def __init__(self, members) -> None:
        self.members = members

    def union(self) -> Any:
        return Union[tuple(self.members())]  # noqa: UP007

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> Any:
        return handler(Annotated[self.union(), Discriminator("kind")])


PlantConfig = Annotated[Config, Kinds(lambda: tuple(PLANTS))]
MethodConfig = Annotated[Config, Kinds(lambda: tuple(m.config_model for m in METHODS))]
#: The plant and the method of a spec that names none.
DEFAULT_PLANT, DEFAULT_METHOD = "arm3", "analytic-ik"

#: A claim's bounds and how each reads (the one home of the claim symbols).
OPS = {"lt": "<", "le": "<=", "gt": ">", "ge": ">="}


def _budget_units(schema: dict) -> None:
    """The budget's description names what a trial of each method is and its default budget
    (written when the schema is: it needs every method)."""
    units = "; ".join(f"{m.name}: {m.budget_unit} (default {m.default_trials:,})" for m in METHODS if m.default_trials)
    trials = schema["properties"]["trials"]
    trials["description"] = trials["description"].replace("{units}", units)


class Budget(Config):
    """How much a learning method may interact with the plant, in the method's own unit."""

    model_config = ConfigDict(json_schema_extra=_budget_units)

    trials: int | None = Field(
        None,
        ge=0,
        le=10**9,
        description="Trials a method may use, in its own unit; default the method's own. {units}; the "
        "others use no trials.",
    )


class Evaluate(Config):
    """The held-out set a method is measured on after learning."""

    n_targets: int = Field(1000, ge=1, le=10_000_000, description="Number of held-out targets.")


class Ref(Config):
    """A claim's bound taken from a measurement: another metric of this run, or a metric of
    another run of the same suite, times a factor."""

    of: str | None = Field(None, description="Name of the other experiment; default this one.")
    metric: str | None = Field(None, description="Its metric; default the claim's own metric.")
    times: float = Field(1.0, description="Factor applied to the referenced value.")
    plus: float = Field(0.0, description="Added to the referenced value after the factor (0.1: ten points more).")

    def describe(self, own_metric: str) -> str:
        name = f"{self.of}." if self.of else ""
        factor = "" if self.times == 1.0 else f"{self.times:g} x "
        offset = "" if self.plus == 0.0 else f" {'+' if self.plus > 0 else '-'} {abs(self.plus):g}"
        return f"{factor}{name}{self.metric or own_metric}{offset}"

    def bound(self, value: float | None) -> float | None:
        """The bound this reference makes of the referenced value: times x value + plus."""
        return None if value is None else self.times * value + self.plus


BoundValue = float | Ref
#: The statistic over seeds of a claim that names none (``over:`` unset): the mean, judged on its
#: one-sided confidence bound, as nrc_cli.confidence takes it.
DEFAULT_OVER = "mean"


class Bound(Config):
    """A claim about one metric: any of lt, le, gt, ge (all given must hold). Each bound is a
    number or a reference {of: run, metric: m, times: k} to another measured value."""

    lt: BoundValue | None = Field(None, description="The metric must be below this.")
    le: BoundValue | None = Field(None, description="The metric must be at most this.")
    gt: BoundValue | None = Field(None, description="The metric must be above this.")
    ge: BoundValue | None = Field(None, description="The metric must be at least this.")
    over: Literal["mean", "median", "min", "max", "all"] | None = Field(
        None,
        description="For an experiment run over several seeds: the statistic over the seeds the claim is about "
        "(all: every seed must hold); unset, the mean, judged on its confidence bound. A claim against another "
        "multi-seed experiment pairs the runs by seed and applies the statistic to the per-seed comparison.",
    )
    confidence: float | None = Field(
        None,
        gt=0.5,
        lt=1.0,
        description="The one-sided confidence of the claim's bound over seeds, trials or km (0.5 < c < 1); "
        "default the suite's confidence:, else 0.95. A claim holds when its bound is on its side, is unresolved "
        "when only its estimate is, and fails when the estimate is not.",
    )
    scale: Literal["auto", "linear", "log", "logit"] = Field(
        "auto",
        description="For over: mean, the scale on which the per-seed values are near-normal and the t-bound is "
        "taken: auto is logit for a rate (rate, fraction, autonomy, within_ in the name), log for anything else "
        "positive (an error: its geometric mean), linear when a value is at or beyond the scale's edge.",
    )
    trials: int | None = Field(
        None,
        ge=1,
        description="For a rate measured on one seed: how many trials it is over, for its exact binomial bound.",
    )
    known: str | None = Field(
        None,
        max_length=1000,
        description="A documented deviation: one sentence saying what the suite measures and why it misses. The "
        "claim is still checked and shown (status 'known'); its failure does not fail the exit code, and "
        "'now holds' says when it is time to remove the mark.",
    )

    @property
    def statistic(self) -> str:
        """The statistic over seeds the claim is about: its ``over``, else the default rule of
        claims over seeds, the mean (judged on its confidence bound)."""
        return self.over or DEFAULT_OVER

    @model_validator(mode="after")
    def _one_op(self) -> Bound:
        if all(getattr(self, op) is None for op in OPS):
            raise ValueError("a claim needs at least one of lt, le, gt, ge")
        if self.known is not None and len(self.known.split()) < 3:
            raise ValueError(
                "known: give the sentence that explains the deviation (what is measured and why it misses), "
                f"not {self.known!r}"
            )
        for op in OPS:
            v = getattr(self, op)
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"{op} must be a finite number, got {v}")
        return self

    def items(self) -> list[tuple[str, float | Ref]]:
        return [(op, getattr(self, op)) for op in OPS if getattr(self, op) is not None]


class ExperimentSpec(Config):
    """One experiment: a plant, a method, a budget, a held-out evaluation and the claims."""

    name: str | None = Field(
        None,
        pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$",
        max_length=100,
        description="Name of the run (letters, digits, . _ -); default the file's stem.",
    )
    description: str = Field("", description="What the experiment shows, in a sentence or two.")
    section: str | None = Field(
        None,
        pattern=r"^[0-9A-Za-z]+(\.[0-9A-Za-z]+)*$",
        max_length=40,
        description="The chapter section it reproduces (8.1.1): the suite's verdict is summed up per section.",
    )
    seed: int | None = Field(None, ge=0, lt=2**63, description="Random seed; drawn and recorded if absent.")
    seeds: (
        Annotated[int, Field(ge=1, le=1000)]
        | Annotated[list[Annotated[int, Field(ge=0, lt=2**63)]], Field(min_length=1, max_length=1000)]
        | None
    ) = Field(
        None,
        description="Run over several seeds: a count (the seed and the ones after it) or a list. Each claim then "
        "is about a statistic over the seeds (its over:, by default the mean with its confidence bound).",
    )
    plant: PlantConfig = Field(
        default_factory=lambda: PLANTS.get(DEFAULT_PLANT)(kind=DEFAULT_PLANT), description="What is controlled."
    )
    method: MethodConfig = Field(
        default_factory=lambda: METHODS.get(DEFAULT_METHOD).config_model(kind=DEFAULT_METHOD),
        description="How it is controlled.",
    )
    budget: Budget = Field(default_factory=Budget, description="Learning budget.")
    evaluate: Evaluate = Field(default_factory=Evaluate, description="Held-out evaluation.")
    perturb: list[PerturbConfig] = Field(
        default_factory=list,
        description="Wear and tear: changes to the real plant (link-length, joint-offset, camera, hand-camera, "
        "payload) when the plant's own counter reaches their 'at' (plant calls of an arm, simulated seconds of "
        "arm3-dynamics), whatever the method does. A method that does not learn meets them all before it is evaluated.",
    )
    expect: dict[str, Bound] = Field(
        default_factory=dict, description="Claims: metric -> {lt|le|gt|ge: value}; the exit code says if they held."
    )
    expect_status: Literal["ok", "diverged", "collapsed"] = Field(
        "ok",
        description="The outcome claimed: 'diverged' for an experiment showing that a divergence is detected "
        "and reported, 'collapsed' for one showing a learner collapse (it then passes only if the run does).",
    )

    @field_validator("seeds", mode="before")
    @classmethod
    def _seeds_shape(cls, v: Any) -> Any:
        """One sentence for a wrong ``seeds``, whichever of its two forms was meant."""
        ok_int = isinstance(v, int) and not isinstance(v, bool)
        if v is None or (ok_int and 1 <= v <= 1000):
            return v
        if ok_int:
            raise ValueError(f"a number of seeds must be 1..1000, got {v}")
        if isinstance(v, list) and 1 <= len(v) <= 1000:
            if all(isinstance(x, int) and not isinstance(x, bool) and 0 <= x < 2**63 for x in v):
                return v
        raise ValueError(f"give a number of seeds (1..1000) or a list of 1..1000 seeds (each 0..2^63-1), got {v!r}")

    @model_validator(mode="after")
    def _seeds(self) -> ExperimentSpec:
        if isinstance(self.seeds, list) and len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: each seed once")
        if isinstance(self.seeds, list) and self.seed is not None and self.seed not in self.seeds:
            raise ValueError(f"seed {self.seed} is not among seeds {self.seeds}: give one or the other")
        return self

    def seed_list(self) -> list[int] | None:
        """The seeds an experiment runs (None: one, drawn if the spec has no seed). ``seeds: n``
        is the spec's seed and the n - 1 after it (from 1 when the spec has none)."""
        if self.seeds is None:
            return None if self.seed is None else [self.seed]
        if isinstance(self.seeds, list):
            return list(self.seeds)
        first = 1 if self.seed is None else self.seed
        return list(range(first, first + self.seeds))

    @property
    def multi_seed(self) -> bool:
        return len(self.seed_list() or [0]) > 1

    def for_seed(self, seed: int) -> ExperimentSpec:
        """This experiment's run on one of its seeds: a single-seed spec (its claims judged by the
        suite over all the seeds, not by this run alone)."""
        return self.model_copy(update={"seed": seed, "seeds": None})

    def refs(self) -> list[tuple[str, Ref]]:
        """(claim metric, reference) for every bound given as a reference."""
        return [(m, v) for m, b in self.expect.items() for _, v in b.items() if isinstance(v, Ref)]


def rebuild() -> None:
    """Rebuild the spec's plant and method unions from the registries, after an entry was added
    to or removed from PLANTS or METHODS at run time (``nrc_cli.testing.registered``)."""
    ExperimentSpec.model_rebuild(force=True)
    Suite.model_rebuild(force=True)


@functools.cache
def narrowed(plant: type[Config], method: type[Config]) -> type[ExperimentSpec]:
    """``ExperimentSpec`` with ``plant`` and ``method`` narrowed to one config model each: it
    validates a spec of those kinds as the whole model does (the same checks, the same error
    locations), but building it needs only their two modules."""
    fields = ExperimentSpec.model_fields  # the same defaults and descriptions, with the narrowed types
    return type(
        "ExperimentSpec",
        (ExperimentSpec,),
        {
            "__module__": __name__,
            "__annotations__": {
                "plant": Annotated[Config, Kinds(lambda: (plant,))],
                "method": Annotated[Config, Kinds(lambda: (method,))],
            },
            "plant": Field(default_factory=fields["plant"].default_factory, description=fields["plant"].description),
            "method": Field(default_factory=fields["method"].default_factory, description=fields["method"].description),
        },
    )


def _narrowed_for(data: dict) -> type[ExperimentSpec]:
    """The model to validate ``data`` with: narrowed to its plant and method kinds when both
    are registered names (or left to their defaults), else the whole model (whose errors then
    list the kinds there are)."""
    models = []
    for name, registry, default in (("plant", PLANTS, DEFAULT_PLANT), ("method", METHODS, DEFAULT_METHOD)):
        section = data.get(name, {"kind": default})
        kind = section.get("kind") if isinstance(section, dict) else None
        if not isinstance(kind, str) or kind not in registry:
            return ExperimentSpec
        models.append(registry.get(kind) if name == "plant" else registry.get(kind).config_model)
    return narrowed(*models)


class SuiteRef(Config):
    """A suite entry that runs an experiment file, optionally renamed and overridden."""

    config: str = Field(description="Path of the experiment file, relative to the suite file.")
    name: str | None = Field(None, description="Name of this entry; default the experiment's own.")
    set: dict[str, Any] = Field(default_factory=dict, description="Overrides: dotted key -> value, as --set.")


class Suite(Config):
    """A list of experiments run together (``experiments.yaml``)."""

    suite: str = Field("suite", description="Name of the suite.")
    description: str = Field("", description="What the suite reproduces.")
    confidence: float = Field(
        0.95, gt=0.5, lt=1.0, description="The confidence of every claim of the suite that does not state its own."
    )
    experiments: list[SuiteRef | ExperimentSpec] = Field(
        default_factory=list, description="Entries: inline experiments or {config: path, name, set}."
    )


# -- YAML ------------------------------------------------------------------------------------------
class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader reading YAML 1.2's core schema, which refuses a mapping with the same key
    twice (a silent last-wins would hide a user's mistake).

    PyYAML reads YAML 1.1, where ``20:30`` is the base-60 number 1230, ``010`` is 8, ``off`` and
    ``no`` are false and ``2026-01-02`` is a date: a spec would quietly mean something else than
    it says. Here, as in YAML 1.2 and JSON, plain scalars are booleans (true, false), null (~,
    null, nothing), integers (decimal, 0o octal, 0x hex) and floats (1.5, 1e8, .inf, .nan),
    anything else text; digits may be grouped with _ (1_000_000)."""

    yaml_implicit_resolvers: ClassVar[dict] = {}  # only those added below


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: set = set()
    for key_node, _ in node.value:  # the mapping's own keys; merged ones (<<) may be overridden
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
        except TypeError:  # unhashable key: let the base constructor report it
            break
        if duplicate:
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    loader.flatten_mapping(node)
    return loader.construct_mapping(node, deep=deep)


#: The most digits an integer in a spec may have: far beyond 2^63 (19 digits), far below the
#: 4,300 at which Python refuses to read one.
MAX_DIGITS = 100


def _construct_int(loader: _UniqueKeyLoader, node: yaml.ScalarNode) -> int:
    text = loader.construct_scalar(node).replace("_", "")
    digits = text.lstrip("+-")
    if len(digits) > MAX_DIGITS:
        raise yaml.constructor.ConstructorError(
            None,
            None,
            f"an integer of {len(digits):,} digits, more than any spec needs ({MAX_DIGITS})",
            node.start_mark,
        )
    sign = -1 if text.startswith("-") else 1
    base = {"0x": 16, "0o": 8}.get(digits[:2], 10)
    return sign * int(digits[2:] if base != 10 else digits, base)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_UniqueKeyLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)
for _tag, _pattern, _first in (
    ("bool", r"true|True|TRUE|false|False|FALSE", "tTfF"),
    ("null", r"~|null|Null|NULL|", "~nN"),
    ("int", r"[-+]?[0-9][0-9_]*|0o[0-7_]+|0x[0-9a-fA-F_]+", "-+0123456789"),
    # YAML 1.1 wants a dot and a signed exponent (1e8 would be text); a user means a number
    (
        "float",
        r"[-+]?(?:\.[0-9][0-9_]*|[0-9][0-9_]*(?:\.[0-9_]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)",
        "-+.0123456789",
    ),
    ("merge", r"<<", "<"),
):
    _UniqueKeyLoader.add_implicit_resolver(f"tag:yaml.org,2002:{_tag}", re.compile(f"^(?:{_pattern})$"), list(_first))
_UniqueKeyLoader.add_implicit_resolver("tag:yaml.org,2002:null", re.compile(r"^$"), [""])

#: What a spec, a suite or a --set value may expand to: its values counted with every alias
#: written out (the suite needs a few thousand), and how deeply they may nest (it needs 6). A
#: file of nested aliases ("a billion laughs") would otherwise fill the memory.
MAX_VALUES = 200_000
MAX_DEPTH = 50


def _expanded(data: Any, source: str) -> None:
    """Refuse data whose aliases expand it beyond MAX_VALUES values or MAX_DEPTH levels, or
    that holds itself, without expanding it (each shared node is counted once, times its uses)."""
    sizes: dict[int, tuple[int, int]] = {}
    open_: set[int] = set()

    def walk(node: Any, depth: int) -> tuple[int, int]:
        if depth > MAX_DEPTH:
            raise SpecError([f"{source}: the values nest more than {MAX_DEPTH} levels deep, which no spec needs"])
        if not isinstance(node, (dict, list)):
            return 1, 0
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in open_:
            raise SpecError([f"{source}: the spec refers to itself (a YAML alias inside its own anchor)"])
        open_.add(key)
        items = [v for kv in node.items() for v in kv] if isinstance(node, dict) else node
        count, deepest = 1, 0
        for item in items:
            n, d = walk(item, depth + 1)
            count, deepest = count + n, max(deepest, d + 1)
            if count > MAX_VALUES:
                raise SpecError(
                    [
                        f"{source}: its aliases expand it to more than {MAX_VALUES:,} values, which no spec needs "
                        "(an alias of an alias of ...?)"
                    ]
                )
        open_.discard(key)
        sizes[key] = (count, deepest)
        return sizes[key]

    walk(data, 0)


def yaml_value(text: str, source: str) -> Any:
    """Parse YAML text (a file's, a ``--set`` or ``--grid`` value's) as YAML 1.2's core schema
    with the safe loader; errors, aliases that explode and nesting too deep are one-line
    SpecErrors naming the line and column."""
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark else source
        problem = exc.problem or exc.context or "invalid YAML"
        kind = "" if isinstance(exc, yaml.constructor.ConstructorError) else "YAML syntax error: "
        raise SpecError([f"{where}: {kind}{problem}"]) from None
    except yaml.YAMLError as exc:
        raise SpecError([f"{source}: YAML error: {exc}"]) from None
    except RecursionError:
        raise SpecError([f"{source}: the values nest more than {MAX_DEPTH} levels deep, which no spec needs"]) from None
    _expanded(data, source)
    return data


#: The largest spec or suite file nrc reads: no experiment needs more, and a device such as
#: /dev/zero would otherwise be read until memory runs out.
MAX_SPEC_BYTES = 10 * 2**20


def read_yaml(path: str | os.PathLike) -> dict:
    """Read a YAML mapping from ``path`` with the safe loader, or raise a one-line SpecError.
    Only a regular file of at most MAX_SPEC_BYTES is read (a pipe would block, a device
    never end)."""
    try:
        text = read_text(path, MAX_SPEC_BYTES, "YAML file")
    except FileProblem as exc:
        raise SpecError([str(exc)]) from None
    return parse_yaml(text, str(path))


def parse_yaml(text: str, source: str) -> dict:
    """Parse YAML text that must hold a mapping; errors name the line and column."""
    data = yaml_value(text, source)
    if data is None:
        raise SpecError([f"{source}: the file is empty; expected an experiment spec or a suite"])
    if not isinstance(data, dict):
        raise SpecError([f"{source}: expected a mapping of keys (name:, plant:, method:, ...), got a {_kind(data)}"])
    return data


def _kind(value: Any) -> str:
    return {list: "list", str: "string", int: "number", float: "number", bool: "boolean"}.get(
        type(value), type(value).__name__
    )


# -- overrides -------------------------------------------------------------------------------------
def parse_set(assignment: str) -> tuple[str, Any]:
    """``"method.lr=0.1"`` -> ``("method.lr", 0.1)``; the value is parsed as YAML."""
    key, sep, raw = assignment.partition("=")
    if not sep:
        raise SpecError([f"--set {assignment!r}: expected KEY.PATH=VALUE, e.g. method.branch=elbow-up"])
    key = _checked_key(key.strip(), f"--set {assignment!r}")
    shown = assignment if len(assignment) <= 80 else assignment[:77] + "..."
    return key, yaml_value(raw, f"--set {shown!r}") if raw.strip() else None


def _checked_key(key: str, where: str) -> str:
    if not key or any(not part for part in key.split(".")):
        raise SpecError([f"{where}: {key!r} is not a dotted key such as method.branch"])
    return key


def _default_below(data: dict, parts: list[str]) -> dict | None:
    """What the spec's model gives, as a mapping, for the sub-model at ``parts`` that ``data``
    leaves out (``plant.sensor`` of a plant kind whose cameras are its default), so that a
    ``--set`` below it changes one value of the default instead of replacing the whole of it;
    None where there is no such default (a plain value, an unknown key, an unknown kind)."""
    from pydantic import BaseModel

    if len(parts) < 2 or parts[0] not in ("plant", "method") or not isinstance(data.get(parts[0]), dict):
        return None
    registry = PLANTS if parts[0] == "plant" else METHODS
    kind = data[parts[0]].get("kind")
    if kind not in registry.names():
        return None
    model = registry.get(kind) if parts[0] == "plant" else registry.get(kind).config_model
    default = None
    for part in parts[1:]:
        field = model.model_fields.get(part) if isinstance(model, type) and issubclass(model, BaseModel) else None
        if field is None:
            return None
        default = field.get_default(call_default_factory=True)
        if not isinstance(default, BaseModel):
            return None
        model = type(default)
    return default.model_dump(mode="json") if default is not None else None


def apply_sets(data: dict, sets: Iterable[tuple[str, Any]], source: str) -> dict:
    """A copy of ``data`` with each dotted key set; list items are addressed by index. A key
    below a sub-model the spec leaves to its default starts from that default."""
    out = copy.deepcopy(data)
    for key, value in sets:
        node: Any = out
        parts = key.split(".")
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            if isinstance(node, list):
                if not part.lstrip("-").isdigit() or not -len(node) <= int(part) < len(node):
                    raise SpecError(
                        [
                            f"{source}: --set {key}: {'.'.join(parts[:depth]) or 'top'} has "
                            f"{len(node)} items; {part!r} is not an index of it"
                        ]
                    )
                if last:
                    node[int(part)] = value
                else:
                    node = node[int(part)]
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    if not isinstance(node.get(part), (dict, list)):
                        node[part] = (_default_below(out, parts[: depth + 1]) if part not in node else None) or {}
                    node = node[part]
            else:
                raise SpecError([f"{source}: --set {key}: {'.'.join(parts[:depth])} is not a mapping"])
    return out


# -- validation ------------------------------------------------------------------------------------
#: An override and where it came from: (dotted key, value, origin), the origin as a user
#: should see it ("--set method.lr=1", "experiments.yaml: experiments[3].set").
Override = tuple[str, Any, str]


def validate_spec(data: dict, source: str, blame: Iterable[tuple[str, str]] = ()) -> ExperimentSpec:
    """Validate a spec mapping, then the checks that need the registries; all problems found
    are reported together, one line each. ``blame`` lists (dotted key, origin) of the overrides
    applied to ``data``: a problem at (or inside) such a key is reported against its origin, not
    against the file."""
    blame = list(blame)
    model = _narrowed_for(data)
    try:
        validated = model.model_validate(data)
    except ValidationError as exc:
        raise SpecError([_blamed(line, source, blame) for line in format_errors(exc, model)]) from None
    except RecursionError:
        raise SpecError([f"{source}: the spec refers to itself (a YAML alias cycle)"]) from None
    # the spec as the whole model's own (a narrowed model is not one a pickle can name)
    spec = ExperimentSpec.model_construct(validated.model_fields_set, **dict(validated))
    problems = semantic_problems(spec)
    if problems:
        raise SpecError([_blamed(p, source, blame) for p in problems])
    return spec


def _blamed(line: str, source: str, blame: list[tuple[str, str]]) -> str:
    """``source: line``, or ``origin: line`` when the line's location was set by an override."""
    loc = line.split(": ", 1)[0]
    for key, origin in reversed(blame):
        key = re.sub(r"\.(-?\d+)(?=\.|$)", r"[\1]", key)  # plant.lengths.0 -> plant.lengths[0]
        if loc == key or loc.startswith((key + ".", key + "[")) or key.startswith(loc + "."):
            return f"{origin}: {line}"
    return f"{source}: {line}"


def reported_metrics(spec: ExperimentSpec) -> tuple[str, ...]:
    """The metrics a run of ``spec`` reports: its method's, those of its method settings, plus
    its recovery metrics when the plant meets wear and tear."""
    entry = METHODS.get(spec.method.kind)
    by_config = entry.config_metrics(spec.method)
    return entry.metrics + by_config + (entry.perturb_metrics if spec.perturb else ())


def semantic_problems(spec: ExperimentSpec) -> list[str]:
    """What pydantic cannot see: the method/plant pairing, the perturbations' fit to the plant,
    and the claims' metric names."""
    entry = METHODS.get(spec.method.kind)
    problems = []
    if spec.plant.kind not in entry.plants:
        problems.append(
            f"method.kind: method {entry.name!r} does not work on plant {spec.plant.kind!r}; "
            f"it supports: {', '.join(entry.plants)}"
        )
    elif (sensor := getattr(getattr(spec.plant, "sensor", None), "kind", None)) and sensor not in entry.sensors:
        problems.append(
            f"plant.sensor.kind: method {entry.name!r} does not work with the {sensor!r} sensor; "
            f"it works with: {', '.join(entry.sensors)}"
        )
    elif why := entry.check(spec.plant, spec.method):
        problems.append(why)
    if not problems and hasattr(spec.plant, "problems"):
        problems.extend(spec.plant.problems())
    for i, event in enumerate(spec.perturb):
        if why := event.problem(spec.plant):
            problems.append(f"perturb[{i}]: {why}")
    if spec.multi_seed:
        if why := entry.seed_independent(spec.method):
            problems.append(f"seeds: {entry.name}'s results do not depend on the seed here ({why}): run it once")
    metrics = reported_metrics(spec)
    own = [*spec.expect, *(r.metric for _, r in spec.refs() if r.of in (None, spec.name) and r.metric)]
    for metric in dict.fromkeys(own):
        if metric not in metrics:
            problems.append(
                f"expect.{metric}: {entry.name} reports no metric {metric!r}{did_you_mean(metric, metrics)}"
            )
    return problems


def reference_problems(specs: list[tuple[str, ExperimentSpec]]) -> list[str]:
    """Claims that refer to other experiments must name ones being run, and metrics they report."""
    by_name = {s.name: s for _, s in specs}
    problems = []
    for source, spec in specs:
        for metric, ref in spec.refs():
            if ref.of is None or ref.of == spec.name:
                continue
            other = by_name.get(ref.of)
            if other is None:
                problems.append(
                    f"{source}: expect.{metric}: refers to experiment {ref.of!r}, which is not being run"
                    f"{did_you_mean(ref.of, by_name)}"
                )
            elif (m := ref.metric or metric) not in reported_metrics(other):
                problems.append(
                    f"{source}: expect.{metric}: experiment {ref.of!r} reports no metric {m!r}"
                    f"{did_you_mean(m, reported_metrics(other))}"
                )
            elif other.multi_seed and (why := _unpaired(spec, other)):
                problems.append(f"{source}: expect.{metric}: refers to {ref.of!r}, {why}")
    return problems


def _unpaired(spec: ExperimentSpec, other: ExperimentSpec) -> str | None:
    """Why a claim of ``spec`` cannot be paired by seed with the multi-seed ``other``."""
    mine, theirs = spec.seed_list(), other.seed_list()
    if spec.multi_seed and mine != theirs:
        return f"which runs seeds {theirs}, not this experiment's {mine}: give both the same seeds to pair them"
    if not spec.multi_seed and (mine is None or mine[0] not in theirs):
        return f"which runs seeds {theirs}: give this experiment one of them (or the same seeds) to pair them by seed"
    return None


#: The fields of a spec that name files, as dotted keys. A file's path in a spec file is relative
#: to that file's folder (as Hydra, docker-compose and ruff read theirs), so a spec means the same
#: from any working directory; one given by ``--set`` is the command line's, relative to the
#: working directory.
FILE_FIELDS = ("plant.files",)


#: What determines a run, and so its set-up digest: not its name, description, section or claims,
#: nor its seed (the seeds of one set-up share a digest).
SETUP = ("plant", "method", "budget", "evaluate", "perturb")
#: The largest file a spec names that the digest reads (a room file is far smaller).
MAX_DIGESTED_BYTES = 64 * 2**20


def setup_digest(spec: ExperimentSpec) -> str:
    """The run's set-up as 12 hex digits: a SHA-256 of the resolved plant, method, budget,
    evaluation and perturbations (every default written out), each file a field of FILE_FIELDS
    names standing for its contents, not its path. Two runs share it when they ran the same
    set-up, whatever their names and seeds; a file that cannot be read stands for its path."""
    data = spec.model_dump(mode="json", include=set(SETUP))
    for key in FILE_FIELDS:
        *parents, last = key.split(".")
        node = data
        for part in parents:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict) and isinstance(node.get(last), list):
            node[last] = [_file_digest(p) for p in node[last]]
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def setup_differences(a: ExperimentSpec, b: ExperimentSpec) -> list[str]:
    """What differs between two set-ups, a line each: ``plant.sensor.noise_px: 0 → 1`` (a key
    one of them lacks reads as absent)."""
    fa, fb = (
        flatten(a.model_dump(mode="json", include=set(SETUP))),
        flatten(b.model_dump(mode="json", include=set(SETUP))),
    )
    out = []
    for key in dict.fromkeys([*fa, *fb]):
        va, vb = fa.get(key, "absent"), fb.get(key, "absent")
        if va != vb:
            out.append(f"{key}: {_shown(va)} → {_shown(vb)}")
    return out


def flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    """A nested mapping as dotted keys, as ``--set`` names them (a list or an empty mapping is
    one value)."""
    if isinstance(data, dict) and data:
        return {k: v for key, value in data.items() for k, v in flatten(value, f"{prefix}{key}.").items()}
    return {prefix[:-1]: data} if prefix else {}


def _shown(value: Any) -> str:
    return value if isinstance(value, str) and value == "absent" else json.dumps(value)


def _file_digest(path: str) -> str:
    try:
        return "sha256:" + hashlib.sha256(read_bytes(path, MAX_DIGESTED_BYTES)).hexdigest()
    except FileProblem:
        return f"unread:{path}"


def shown_path(path: Path) -> Path:
    """A path as nrc shows and records it: relative to the working directory when inside it,
    else absolute."""
    path = path.resolve()
    try:
        return path.relative_to(Path.cwd())
    except ValueError:
        return path


def files_relative_to(data: dict, folder: Path) -> dict:
    """``data`` (one experiment's mapping) with each relative path of its FILE_FIELDS taken
    against ``folder``, as :func:`shown_path` shows it (what is not a path is left for the
    spec's validation to name)."""
    for key in FILE_FIELDS:
        *parents, last = key.split(".")
        node = data
        for part in parents:
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict) and last in node:
            node[last] = _relative_to(node[last], folder)
    return data


def _relative_to(value: Any, folder: Path) -> Any:
    if isinstance(value, list):
        return [_relative_to(v, folder) for v in value]
    if isinstance(value, str) and value and not Path(value).is_absolute():
        return str(shown_path(folder / value))
    return value


def load(
    path: str | os.PathLike, sets: Iterable[str] = (), seed: int | None = None, only: Iterable[str] | None = None
) -> list[tuple[str, ExperimentSpec]]:
    """Load a spec file or a suite file into (source, spec) pairs, with the command line's
    ``--set`` and ``--seed`` applied to every experiment, or with ``only`` the ``--set``s only to
    the experiments of those names (the ones ``--only`` picks; what their claims refer to runs as
    written). Raises SpecError listing every problem found in every entry."""
    overrides: list[Override] = [(*parse_set(s), f"--set {s}") for s in sets]
    if seed is not None:
        overrides.append(("seed", seed, f"--seed {seed}"))
    picked = None if only is None else set(only)
    path = Path(path)
    data = read_yaml(path)
    if "experiments" not in data:
        return [
            (str(path), _one(files_relative_to(data, path.parent), default_name(path), overrides, str(path), picked))
        ]
    return _suite(data, path, overrides, picked)


def load_files(
    paths: list[Path], sets: list[str], seed: int | None = None, only: list[str] = ()
) -> tuple[list[tuple[str, ExperimentSpec]], list[str]]:
    """Every experiment of every file, (source, spec), with ``sets`` applied (to those named in
    ``only`` if given, which are then the ones returned, with the experiments their claims refer
    to); and the names that ``only`` brought in that way. Every problem in every file is one
    SpecError, each said once."""
    specs, problems = [], []
    for path in paths:
        try:
            specs.extend(load(path, sets, seed, list(only) or None))
        except NrcError as exc:
            problems.extend(str(exc).splitlines())
    if problems:
        raise SpecError(list(dict.fromkeys(problems)))
    if not only:
        return specs, []
    by_name = {s.name: s for _, s in specs}
    if missing := [o for o in only if o not in by_name]:
        raise UsageError(
            "\n".join(f"--only {m!r}: no experiment of that name{did_you_mean(m, by_name)}" for m in missing)
        )
    wanted, todo, also = set(only), list(only), []
    while todo:
        for _, ref in by_name[todo.pop()].refs():
            if ref.of in by_name and ref.of not in wanted:
                wanted.add(ref.of)
                todo.append(ref.of)
                also.append(ref.of)
    return [(src, s) for src, s in specs if s.name in wanted], also


def default_name(path: Path) -> str:
    """A run name from a file name: its stem with every character a name may not hold made '-'
    ('my spec.yaml' -> 'my-spec')."""
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", path.stem).lstrip("._-")[:100]
    return name or "experiment"


def _one(
    data: dict,
    default: str,
    overrides: list[Override],
    source: str,
    picked: set[str] | None = None,
    own: list[Override] | None = None,
) -> ExperimentSpec:
    """Validate one experiment: its ``own`` overrides (a suite entry's set: and name:) first,
    then the command line's (only the seed for an experiment --only did not pick)."""
    own = own or []
    data = apply_sets(data, [(k, v) for k, v, _ in own], source)
    if picked is not None and data.get("name", default) not in picked:
        overrides = [o for o in overrides if o[0] == "seed"]
    data = apply_sets(data, [(k, v) for k, v, _ in overrides], source)
    data.setdefault("name", default)
    return validate_spec(data, source, [(k, origin) for k, _, origin in own + overrides])


def _suite(
    data: dict, path: Path, overrides: list[Override], picked: set[str] | None = None
) -> list[tuple[str, ExperimentSpec]]:
    source = str(path)
    unknown = [k for k in data if k not in Suite.model_fields]
    problems = [f"{source}: unknown key {k!r}{did_you_mean(str(k), Suite.model_fields)}" for k in unknown]
    entries = data.get("experiments")
    if not isinstance(entries, list) or not entries:
        problems.append(f"{source}: experiments: expected a non-empty list of experiments")
        raise SpecError(problems)
    out: list[tuple[str, ExperimentSpec]] = []
    configs: dict[Path, dict] = {}  # each config file read once, however many entries name it
    for i, entry in enumerate(entries):
        where = f"{source}: experiments[{i}]"
        try:
            if not isinstance(entry, dict):
                raise SpecError([f"{where}: expected a mapping (an experiment, or config: PATH), got a {_kind(entry)}"])
            if "config" in entry:
                out.append(_suite_ref(entry, path, overrides, where, picked, configs))
            else:
                entry = files_relative_to(copy.deepcopy(entry), path.parent)
                out.append((where, _one(entry, f"{default_name(path)}-{i}", overrides, where, picked)))
        except SpecError as exc:
            problems.extend(exc.problems)
    confidence = data.get("confidence", Suite.model_fields["confidence"].default)
    if isinstance(confidence, bool) or not isinstance(confidence, int | float) or not 0.5 < confidence < 1:
        problems.append(
            f"{source}: confidence: expected a number between 0.5 and 1 (both excluded), got {confidence!r}"
        )
    else:
        out = [(where, with_confidence(spec, float(confidence))) for where, spec in out]
    names = [spec.name for _, spec in out]
    for name in sorted({n for n in names if names.count(n) > 1}):
        problems.append(f"{source}: experiment name {name!r} is used more than once; give entries distinct names")
    if problems:
        raise SpecError(problems)
    return out


def with_confidence(spec: ExperimentSpec, confidence: float) -> ExperimentSpec:
    """``spec`` with ``confidence`` on every claim that states none (a suite's default)."""
    if all(b.confidence is not None for b in spec.expect.values()):
        return spec
    expect = {
        m: b if b.confidence is not None else b.model_copy(update={"confidence": confidence})
        for m, b in spec.expect.items()
    }
    return spec.model_copy(update={"expect": expect})


def _suite_ref(
    entry: dict,
    suite_path: Path,
    overrides: list[Override],
    where: str,
    picked: set[str] | None,
    configs: dict[Path, dict],
) -> tuple[str, ExperimentSpec]:
    """A suite entry naming a file: problems of the file are the file's, problems of what the
    entry's ``set:`` (or ``name:``) put there are the entry's. ``configs`` holds the files the
    suite has read so far."""
    try:
        ref = SuiteRef.model_validate(entry)
    except ValidationError as exc:
        raise SpecError([f"{where}: {line}" for line in format_errors(exc, SuiteRef)]) from None
    path = (suite_path.parent / ref.config).resolve()
    shown = shown_path(path)
    try:
        if path not in configs:
            configs[path] = read_yaml(Path(shown))
    except SpecError as exc:
        raise SpecError([f"{where}: config: {p}" for p in exc.problems]) from None
    data = files_relative_to(copy.deepcopy(configs[path]), path.parent)
    if "experiments" in data:
        raise SpecError([f"{where}: {shown} is a suite; an entry must name a single experiment"])
    entry_sets: list[Override] = [
        (_checked_key(k, f"{where}.set"), _relative_to(v, suite_path.parent) if k in FILE_FIELDS else v, f"{where}.set")
        for k, v in ref.set.items()
    ]
    if ref.name is not None:
        entry_sets.append(("name", ref.name, f"{where}.name"))
    return str(shown), _one(data, default_name(path), overrides, str(shown), picked, own=entry_sets)


# -- error sentences -------------------------------------------------------------------------------
def format_errors(exc: ValidationError, root: type[BaseModel]) -> list[str]:
    """pydantic's errors as ``dotted.location: sentence`` lines, with did-you-mean."""
    lines = []
    for err in exc.errors(include_url=False):
        loc = tuple(err["loc"])
        if "float" in loc and isinstance(err.get("input"), dict):
            continue  # a number-or-reference bound given a mapping: only the reference's errors matter
        display, node = _walk(root, loc)
        where = ".".join(display) or "top level"
        lines.append(f"{where}: {_sentence(err, node, root, loc)}{_why(err, root, loc)}")
    return list(dict.fromkeys(lines))


BOUND_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")


def _why(err: dict, root: type[BaseModel], loc: tuple) -> str:
    """For a value past a bound, the setting's description (what it is, and why it is bounded
    where it is): `` (the car's set speed, m/s ...)``; else nothing."""
    if err["type"] not in BOUND_ERRORS:
        return ""
    named = [i for i, part in enumerate(loc) if isinstance(part, str)]
    for i in reversed(named):  # the innermost named field (a tuple's items share their field's description)
        parent = _walk(root, loc[:i])[1]
        parent = _strip(parent)
        if _is_model(parent) and loc[i] in parent.model_fields:
            text = (parent.model_fields[loc[i]].description or "").split(". ")[0].rstrip(".")
            return f" ({text[0].lower() + text[1:]})" if text else ""
    return ""


def _sentence(err: dict, node: Any, root: type[BaseModel], loc: tuple) -> str:
    kind, ctx, value = err["type"], err.get("ctx", {}), err.get("input")
    if kind == "extra_forbidden":
        parent = _walk(root, loc[:-1])[1]
        fields = list(parent.model_fields) if _is_model(parent) else []
        if _is_model(parent) and str(loc[-1]) in getattr(parent, "retired", {}):
            return f"no longer a setting: {parent.retired[str(loc[-1])]}"
        return f"unknown key {loc[-1]!r}{did_you_mean(str(loc[-1]), fields)}"
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        tags = _tags(node)
        if kind == "union_tag_not_found":
            return f"missing 'kind'; one of: {', '.join(tags)}"
        return f"unknown kind {ctx.get('tag')!r}{did_you_mean(str(ctx.get('tag')), tags)}"
    if kind == "missing":
        return "required, but missing"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op, bound = {
            "greater_than": (">", "gt"),
            "greater_than_equal": (">=", "ge"),
            "less_than": ("<", "lt"),
            "less_than_equal": ("<=", "le"),
        }[kind]
        limit = ctx[bound]
        return (
            f"must be {op} {limit:g}, got {value!r}"
            if isinstance(limit, float)
            else f"must be {op} {limit}, got {value!r}"
        )
    if kind == "literal_error":
        options = [str(a) for a in get_args(_strip(node))] if node is not None else []
        return f"must be one of {ctx.get('expected')}, got {value!r}{did_you_mean(str(value), options, list_all=False)}"
    if kind == "string_pattern_mismatch":
        return f"{value!r} is not allowed: use letters, digits, '.', '_' and '-' only, starting with a letter or digit"
    if kind in ("int_parsing", "float_parsing", "int_type", "float_type") and value in ("true", "false"):
        return f"must be a number, got {value}"  # a YAML boolean (the Config base hands it on as text)
    if kind in ("int_parsing", "float_parsing") and isinstance(value, str) and SEXAGESIMAL.match(value):
        return (
            f"must be a number, got {value!r} (nrc reads YAML 1.2, where {value} is text; YAML 1.1 would have "
            "read it as a base-60 number)"
        )
    if kind == "finite_number":
        return f"must be a finite number, got {value!r}"
    message = err["msg"]
    if message.startswith("Value error, "):
        return message[len("Value error, ") :]
    message = message[0].lower() + message[1:]
    if kind.endswith(("_type", "_parsing")) and not isinstance(value, (dict, list)):
        message += f", got {value!r}"
    return message


#: What YAML 1.1 reads as a base-60 number (20:30 is 1230 there).
SEXAGESIMAL = re.compile(r"^[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?$")


def _strip(tp: Any) -> Any:
    """Unwrap Annotated[...] and Optional[...] down to the interesting type."""
    while True:
        origin = get_origin(tp)
        if origin is Annotated:
            tp = get_args(tp)[0]
        elif origin in (Union, types.UnionType):
            args = [a for a in get_args(tp) if a is not type(None)]
            if len(args) == 1:
                tp = args[0]
            else:
                return tp
        else:
            return tp


def _field_type(field: Any) -> Any:
    """A model field's type, a :class:`Kinds` union as the union of its members."""
    kinds = [m for m in field.metadata if isinstance(m, Kinds)]
    return kinds[0].union() if kinds else field.annotation


def _is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _tags(tp: Any) -> list[str]:
    """The ``kind`` values of a discriminated union of config models."""
    tp = _strip(tp)
    members = get_args(tp) if get_origin(tp) in (Union, types.UnionType) else (tp,)
    return [
        get_args(m.model_fields["kind"].annotation)[0] for m in members if _is_model(m) and "kind" in m.model_fields
    ]


def _walk(root: type[BaseModel], loc: tuple) -> tuple[list[str], Any]:
    """Follow a pydantic error location through the models: the location as the user wrote it
    (discriminator tags and union branch names dropped) and the type found there."""
    display: list[str] = []
    node: Any = root
    for part in loc:
        node = _strip(node)
        origin = get_origin(node)
        if origin in (Union, types.UnionType):
            members = [m for m in get_args(node) if _is_model(m)]
            tagged = {t: m for m in members for t in _tags(m)}
            names = {m.__name__: m for m in members}
            if part in tagged or part in names:  # the branch pydantic tried: not part of the path
                node = tagged.get(part) or names[part]
                continue
            node = None
        elif _is_model(node) and part not in node.model_fields and part in _tags(node):
            continue  # the tag of a union of one (a narrowed spec's plant or method)
        if isinstance(part, int):
            if display:
                display[-1] += f"[{part}]"
            else:
                display.append(f"[{part}]")
            node = get_args(node)[0] if get_origin(node) is list and get_args(node) else None
            continue
        display.append(str(part) if re.fullmatch(r"[\w.-]+", str(part)) else repr(part))
        if _is_model(node) and part in node.model_fields:
            node = _field_type(node.model_fields[part])
        elif get_origin(node) is dict and get_args(node):
            node = get_args(node)[1]
        else:
            node = None
    return display, node
