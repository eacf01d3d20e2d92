"""Public conformance checks for every registered plant and method.

``tests/test_conformance.py`` runs each check over each registry entry (ids such as
``arm3-jacobian`` or ``dls-ik-arm3-determinism``), so a new plant or method is tested the day
it is registered. Each check raises AssertionError with a sentence saying what is wrong; they
are usable from a user's own test suite too.
"""

from __future__ import annotations

import copy
import functools
import math
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from nrc_cli import artifacts, runner
from nrc_cli.methods import METHODS
from nrc_cli.methods.base import Evaluation, Method
from nrc_cli.plants import PLANTS, Arm3Dynamics
from nrc_cli.plants.base import Traits
from nrc_cli.registry import Config
from nrc_cli.results import RunResult
from nrc_cli.seeding import streams
from nrc_cli.spec import ExperimentSpec, parse_yaml, rebuild, reported_metrics, validate_spec


def default_plant(entry: type[Config]):
    """The plant a kind builds with every default (the runtime Workcell)."""
    return entry(kind=entry.name).build()


@contextmanager
def registered(plants: Sequence[type[Config]] = (), methods: Sequence[type[Method]] = ()):
    """Register plants and methods of one's own for the duration of a ``with`` block (a new
    plant kind is a config class, a new method a class: see nrc_cli.plants.base and
    nrc_cli.methods.base); specs, the runner, the conformance checks and the command line then
    know them."""
    for p in plants:
        PLANTS.add(p)
    for m in methods:
        METHODS.add(m)
    rebuild()
    try:
        yield
    finally:
        for p in plants:
            PLANTS.remove(p.name)
        for m in methods:
            METHODS.remove(m.name)
        rebuild()


def angle_gap(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest joint-wise difference between postures, modulo 2*pi."""
    return np.max(np.abs(np.angle(np.exp(1j * (a - b)))), axis=-1)


# -- plants ----------------------------------------------------------------------------------------
def check_jacobian(entry: type[Config], n: int = 200, h: float = 1e-6, seed: int = 0) -> None:
    """The analytic Jacobian equals central differences of fk."""
    arm = default_plant(entry).arm
    q = arm.sample_joints(n, np.random.default_rng(seed))
    J = arm.jacobian(q)
    fd = np.empty_like(J)
    for j in range(arm.dof):
        dq = np.zeros(arm.dof)
        dq[j] = h
        fd[:, :, j] = (arm.fk(q + dq) - arm.fk(q - dq)) / (2 * h)
    worst = np.max(np.abs(J - fd))
    assert worst < 1e-7, f"{entry.name}: analytic Jacobian differs from central differences by {worst:.3g}"


def check_ik_roundtrip(entry: type[Config], n: int = 2000, seed: int = 1) -> None:
    """fk of every valid IK solution is the target, to 1e-9 m; invalid ones are never returned as
    a reachable posture."""
    arm = default_plant(entry).arm
    x = arm.sample_workspace(n, np.random.default_rng(seed))
    sols, valid = arm.ik(x)
    assert sols.shape == (n, arm.n_solutions, arm.dof) and valid.shape == (n, arm.n_solutions)
    reached = arm.fk(sols[valid])
    target = np.repeat(x[:, None, :], arm.n_solutions, axis=1)[valid]
    worst = np.max(np.linalg.norm(reached - target, axis=1))
    assert worst < 1e-9, f"{entry.name}: fk(ik(x)) misses x by {worst:.3g} m"
    assert valid.any(axis=1).all(), f"{entry.name}: a reachable target got no valid IK solution"


def check_posture_in_own_ik(entry: type[Config], n: int = 2000, seed: int = 2) -> None:
    """Every posture is among the IK solutions of its own hand position."""
    arm = default_plant(entry).arm
    q = arm.sample_joints(n, np.random.default_rng(seed))
    sols, valid = arm.ik(arm.fk(q))
    gap = np.where(valid, angle_gap(sols, q[:, None, :]), np.inf).min(axis=1)
    assert np.all(gap < 1e-6), (
        f"{entry.name}: {np.sum(gap >= 1e-6)} of {n} postures are not among their own IK solutions"
    )


def check_batch_shapes(entry: type[Config]) -> None:
    """fk and jacobian accept one posture or a batch and answer in the same shape."""
    arm = default_plant(entry).arm
    q = arm.sample_joints(3, np.random.default_rng(3))
    assert arm.fk(q).shape == (3, arm.dim) and arm.fk(q[0]).shape == (arm.dim,)
    assert arm.jacobian(q).shape == (3, arm.dim, arm.dof) and arm.jacobian(q[0]).shape == (arm.dim, arm.dof)
    assert np.allclose(arm.fk(q)[1], arm.fk(q[1]))


def check_dynamics(entry: type[Config], n: int = 200, seed: int = 4) -> None:
    """A plant with dynamics: forward dynamics inverts inverse dynamics, and the mass matrix is
    symmetric positive definite."""
    dyn = default_plant(entry).dyn
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    worst = np.abs(dyn.forward_dynamics(q, qd, dyn.inverse_dynamics(q, qd, qdd)) - qdd).max()
    assert worst < 1e-9, f"{entry.name}: forward_dynamics(inverse_dynamics(qdd)) misses qdd by {worst:.3g}"
    M = dyn.mass_matrix(q)
    assert np.allclose(M, np.swapaxes(M, 1, 2), atol=1e-12), f"{entry.name}: the mass matrix is not symmetric"
    assert np.linalg.eigvalsh(M).min() > 0, f"{entry.name}: the mass matrix is not positive definite"


def traits(entry: type[Config]) -> Traits:
    """What a plant kind's runtime class declares it is (``traits``; nothing declared: no trait,
    and the kind's ``traits`` case fails saying so)."""
    declared = getattr(type(default_plant(entry)), "traits", None)
    return declared if isinstance(declared, Traits) else Traits()


def check_traits(entry: type[Config]) -> None:
    """The plant's class declares what it is (``traits: ClassVar[Traits]``, nrc_cli.plants.base),
    and has what each trait promises: ``arm`` an Arm as ``plant.arm``, ``dynamics`` ``plant.dyn``,
    ``muscles`` a static model and a loop, ``history`` reaches in turn (``hands``)."""
    plant = default_plant(entry)
    cls = type(plant)
    declared = getattr(cls, "traits", None)
    assert isinstance(declared, Traits), (
        f"{entry.name}: its plant class {cls.__name__} declares no traits (traits: ClassVar[Traits] = Traits(...), "
        "from nrc_cli.plants.base): conformance cannot tell which of its checks apply, so none would run"
    )
    promised = {
        "arm": ("arm",),
        "dynamics": ("dyn",),
        "muscles": ("model", "true_commands", "loop", "loop_width"),
        "history": ("hands",),
    }
    for trait, names in promised.items():
        missing = [n for n in names if getattr(declared, trait) and not hasattr(plant, n)]
        assert not missing, f"{entry.name}: declares {trait} but has no {', '.join(missing)}"
    if declared.arm:
        arm = plant.arm
        q = arm.home()
        assert np.shape(arm.fk(q)) == (arm.dim,), f"{entry.name}: plant.arm is not an arm (fk of its home posture)"


def check_protocol(entry: type[Config]) -> None:
    """The plant protocol of nrc_cli.plants.base: the kind, a command with its size, a cost at 0
    that counts, a reset back to the plant as built, and (arms) an origin of the arm's dim."""
    plant = default_plant(entry)
    assert plant.kind == entry.name, f"{entry.name}: built a plant of kind {plant.kind!r}"
    assert plant.command.size >= 1 and plant.command.unit, f"{entry.name}: no command size or unit"
    assert plant.cost == 0 and plant.cost_unit, f"{entry.name}: cost {plant.cost} before anything ran"
    assert plant.pending == [] and plant.happened == [], f"{entry.name}: wear without a perturb"
    if traits(entry).arm:
        arm = plant.arm
        assert np.shape(arm.origin) == (arm.dim,), f"{entry.name}: origin of shape {np.shape(arm.origin)}"
    if plant.cost_unit == "plant calls":  # a command within its bounds (half way to the lower ones)
        plant.act((plant.command.lower if plant.command.lower is not None else np.zeros(plant.command.size)) * 0.5)
        assert plant.cost == 1, f"{entry.name}: a move cost {plant.cost} plant calls"
    fresh = plant.reset(np.random.default_rng(0))
    assert fresh.cost == 0, f"{entry.name}: reset does not give the plant as built (cost {fresh.cost})"


def check_static_inverse(entry: type[Config], n: int = 200, seed: int = 5) -> None:
    """A muscle plant's static model inverted for a posture (``static_inverse``) is where the
    simulated frictionless arm comes to rest under that command."""
    from nrc_cli.plants.arms.soft_arm import BAR, settle, static_inverse

    plant = default_plant(entry)
    m = plant.model
    rng = np.random.default_rng(seed)
    for _ in range(n):
        theta = plant.theta_n + rng.uniform(-0.5, 0.5, 3) * plant.phi_max
        dp = static_inverse(m, plant.arm, plant.theta_n, theta)
        if np.any(np.abs(dp) > plant.command.upper):
            continue  # beyond what the pressures can give
        rest = settle(m, plant.arm, plant.theta_n, dp * BAR, np.zeros(3), plant.phi_max)
        gap = float(np.max(np.abs(plant.theta_n + rest - theta)))
        assert gap < 1e-8, f"{entry.name}: the static inverse of {theta} comes to rest {gap:.3g} rad away"


def check_loop_width(entry: type[Config]) -> None:
    """A muscle plant's hysteresis loop is nothing without friction and widens with it."""
    widths = [entry(kind=entry.name, friction=mu).build().loop_width(2) for mu in (0.0, 0.075, 0.3)]
    assert widths[0] < 0.05, f"{entry.name}: a loop of {widths[0]:.3g} degrees without friction"
    assert widths[0] < widths[1] < widths[2], f"{entry.name}: loop widths {widths} do not grow with friction"


def _closed_form(entry: type[Config]) -> bool:
    return traits(entry).arm and default_plant(entry).arm.has_closed_form_ik


#: Each plant check, with which plants it applies to (a case is generated only where it does,
#: so no case passes by checking nothing).
# -- the dynamics' peer ---------------------------------------------------------------------------
def toolbox_model(dyn: Arm3Dynamics):
    """The same arm (payload included) as a Robotics Toolbox for Python ``DHRobot``, the peer
    the inertial convention follows (needs ``pip install roboticstoolbox-python``)."""
    import roboticstoolbox as rtb

    table = [(dyn.kin.l1, 0.0, np.pi / 2), (0.0, dyn.kin.l2, 0.0), (0.0, dyn.kin.l3, 0.0)]
    links = []
    for (d, a, alpha), k in zip(table, dyn.effective_links(), strict=True):
        I = [k.I[0, 0], k.I[1, 1], k.I[2, 2], k.I[0, 1], k.I[1, 2], k.I[0, 2]]  # the Toolbox's order
        links.append(rtb.RevoluteDH(d=d, a=a, alpha=alpha, m=k.m, r=list(k.r), I=I, G=1.0, Jm=0.0, B=k.B, Tc=[0, 0]))
    robot = rtb.DHRobot(links, name="arm3")
    robot.gravity = [0.0, 0.0, -dyn.gravity_accel]
    return robot


PLANT_CHECKS: dict[str, tuple[Callable[[type[Config]], None], Callable[[type[Config]], bool]]] = {
    "traits": (check_traits, lambda entry: True),
    "protocol": (check_protocol, lambda entry: True),
    "jacobian": (check_jacobian, lambda entry: traits(entry).arm),
    "ik-roundtrip": (check_ik_roundtrip, _closed_form),
    "posture-in-own-ik": (check_posture_in_own_ik, _closed_form),
    "batch-shapes": (check_batch_shapes, lambda entry: traits(entry).arm),
    "dynamics": (check_dynamics, lambda entry: traits(entry).dynamics),
    "static-inverse": (check_static_inverse, lambda entry: traits(entry).muscles),
    "loop-width": (check_loop_width, lambda entry: traits(entry).muscles),
}


# -- methods ---------------------------------------------------------------------------------------
def smoke_spec(method: type[Method], plant: str, seed: int = 7, n_targets: int = 200) -> ExperimentSpec:
    """The smallest spec that runs ``method`` on the default ``plant`` (with the method's
    ``example_plant`` settings, such as the sensor it needs)."""
    data = {
        "name": f"{method.name}-{plant}",
        "seed": seed,
        "plant": {"kind": plant, **(method.example_plant or {})},
        "method": {"kind": method.name},
        "evaluate": {"n_targets": n_targets},
    }
    return validate_spec(data, "<conformance>")


def check_spec_roundtrip(method: type[Method], plant: str) -> None:
    """A resolved spec written as YAML and read back is the same spec."""
    spec = runner.resolve(smoke_spec(method, plant), quick=True)
    again = validate_spec(parse_yaml(artifacts.spec_yaml(spec), "<roundtrip>"), "<roundtrip>")
    assert again == spec, f"{method.name}: spec changed on a YAML round trip:\n{spec}\n{again}"


#: What only a plant changes: its cost's counters and its wear.
PLANT_OWN = frozenset({"moves", "seconds", "into_second", "frames", "scans", "pending", "happened"})


@contextmanager
def watching_plants(kinds: Sequence[str] | None = None) -> Iterator[list[str]]:
    """While inside, every assignment to a plant's counters or wear lists (``PLANT_OWN``) made
    by code outside the plants (``nrc_cli.plants``, or the module of the plant's own class) is
    noted in the list yielded, as 'module sets Class.attribute' (the plants of ``kinds``,
    default every registered kind)."""
    intruders: list[str] = []
    classes = {type(default_plant(PLANTS.get(k))) for k in (kinds or [p.name for p in PLANTS])}

    def watched(self, name, value):
        if name in PLANT_OWN:
            caller = sys._getframe(1).f_globals.get("__name__", "")
            own = caller.startswith(("nrc_cli.plants.", "dataclasses", "copy"))
            if not own and caller not in {c.__module__ for c in type(self).__mro__}:
                intruders.append(f"{caller} sets {type(self).__name__}.{name}")
        object.__setattr__(self, name, value)

    own = {c: c.__dict__.get("__setattr__") for c in classes}
    for c in classes:
        c.__setattr__ = watched
    try:
        yield intruders
    finally:
        for c, setter in own.items():
            if setter is None:
                del c.__setattr__
            else:
                c.__setattr__ = setter


@functools.cache
def _smoke(method: type[Method], plant: str) -> tuple[RunResult, tuple[str, ...]]:
    with watching_plants([plant]) as intruders:
        result = runner.run(smoke_spec(method, plant), quick=True)
    return result, tuple(dict.fromkeys(intruders))


def smoke_run(method: type[Method], plant: str) -> RunResult:
    """The smoke run of ``method`` on ``plant``, made once per process: the checks that only
    read its result share it."""
    return _smoke(method, plant)[0]


def check_plant_keeps_its_clock(method: type[Method], plant: str) -> None:
    """No code outside the plant changed the plant's cost or its wear in the smoke run: the
    plant alone counts (in ``act`` and its own sensing) and meets its wear."""
    intruders = _smoke(method, plant)[1]
    assert not intruders, f"{method.name} on {plant}: {'; '.join(intruders)} (only a plant changes its cost and wear)"


def check_determinism(method: type[Method], plant: str) -> None:
    """The same spec and seed give identical metrics (compared as the JSON that is saved)."""
    a, b = smoke_run(method, plant), runner.run(smoke_spec(method, plant), quick=True)
    assert a.status == "ok", f"{method.name}: the smoke run did not finish: {a.error}"
    assert artifacts.to_json(a.metrics) == artifacts.to_json(b.metrics), f"{method.name}: metrics differ between runs"


def check_metrics(method: type[Method], plant: str) -> None:
    """A smoke run reports exactly the metrics the registry declares, all finite."""
    result = smoke_run(method, plant)
    assert result.status == "ok", f"{method.name}: the smoke run did not finish: {result.error}"
    declared = reported_metrics(smoke_spec(method, plant))
    assert set(result.metrics) == set(declared), (
        f"{method.name}: reported {sorted(result.metrics)} but declares {sorted(declared)}"
    )
    bad = [k for k, v in result.metrics.items() if not math.isfinite(v)]
    assert not bad, f"{method.name}: non-finite metrics {bad}"


def check_quick_budget(method: type[Method], plant: str) -> None:
    """--quick resolves to the method's quick budget, never above its default; a learning
    method's quick budget is a real reduction."""
    spec = runner.resolve(smoke_spec(method, plant), quick=True)
    assert spec.budget.trials == min(method.quick_trials, method.default_trials)
    assert method.quick_trials <= method.default_trials
    if method.learns:
        assert 0 < method.quick_trials < method.default_trials, f"{method.name}: quick budget is not smaller"
    for name, cap in method.quick_caps.items():
        assert getattr(spec.method, name) <= cap, f"{method.name}: --quick did not cap method.{name} at {cap}"


def _learned_state(method: Method) -> dict:
    """A deep copy of the learned state (every attribute ending in ``_``)."""
    return copy.deepcopy({k: v for k, v in vars(method).items() if k.endswith("_")})


def _same(a, b, depth: int = 0) -> bool:
    """Deep equality for learned state: arrays by value (NaN equal to NaN), containers and plain
    objects by their contents, generators by their state; functions by identity."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b, equal_nan=True)
    if isinstance(a, np.random.Generator) and isinstance(b, np.random.Generator):
        return _same(a.bit_generator.state, b.bit_generator.state, depth + 1)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k], depth + 1) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y, depth + 1) for x, y in zip(a, b, strict=True))
    if (callable(a) and not hasattr(a, "__dict__")) or type(a).__name__ == "function":
        return a is b or getattr(a, "__code__", None) is getattr(b, "__code__", 0)
    if hasattr(a, "__dict__") and type(a) is type(b) and depth < 6:
        return _same(vars(a), vars(b), depth + 1)
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def check_contract(method: type[Method], plant: str) -> None:
    """The interface itself: ``fit`` returns the method; ``evaluate`` returns an Evaluation,
    changes no learned state and gives the same metrics when called again (on a fresh copy of
    the plant and a generator in the same state); the plant's counter after learning is within
    the budget for a method that counts plant calls."""
    spec = runner.resolve(smoke_spec(method, plant), quick=True)
    rng = streams(spec.seed)
    cell = spec.plant.build(spec.perturb, rng.plant)
    m = method(spec.method)
    assert m.fit(cell, rng.train, spec.budget.trials) is m, f"{method.name}: fit does not return self"
    if method.budget_unit == "plant calls":
        assert cell.moves <= spec.budget.trials, f"{method.name}: {cell.moves} plant calls, budget {spec.budget.trials}"
    before = _learned_state(m)
    seed = int(rng.evaluate.integers(2**63))
    first = m.evaluate(copy.deepcopy(cell), np.random.default_rng(seed), spec.evaluate.n_targets)
    assert isinstance(first, Evaluation), f"{method.name}: evaluate returned {type(first).__name__}, not an Evaluation"
    assert _same(_learned_state(m), before), f"{method.name}: evaluate changed the learned state"
    again = m.evaluate(copy.deepcopy(cell), np.random.default_rng(seed), spec.evaluate.n_targets)
    assert artifacts.to_json(first.metrics) == artifacts.to_json(again.metrics), (
        f"{method.name}: a second evaluate gives other metrics"
    )


def check_wear(method: type[Method], plant: str) -> None:
    """A learning method meets wear scheduled halfway through what its budget costs the plant,
    while it learns: the plant's clock passes ``at`` during ``fit``, and the change is met there
    (the plant owns the clock; no method can skip it). Applies to learning methods on a plant
    kind that names an ``example_wear``."""
    spec = runner.resolve(smoke_spec(method, plant), quick=True)
    clean = spec.plant.build((), streams(spec.seed).plant)
    method(spec.method).fit(clean, streams(spec.seed).train, spec.budget.trials)
    half = clean.cost // 2
    assert half > 0, f"{method.name}: learning cost the plant nothing ({clean.cost} {clean.cost_unit})"
    data = spec.model_dump(mode="json") | {"perturb": [PLANTS.get(plant).example_wear | {"at": half}]}
    worn = validate_spec(data, "<conformance>")
    cell = worn.plant.build(worn.perturb, streams(spec.seed).plant)
    with watching_plants([plant]) as intruders:
        method(worn.method).fit(cell, streams(spec.seed).train, spec.budget.trials)
    assert not intruders, f"{method.name}: {'; '.join(dict.fromkeys(intruders))} (only a plant meets its wear)"
    assert not cell.pending, f"{method.name}: wear at {half} {cell.cost_unit} was not met in {cell.cost} of learning"
    [(clock, _)] = cell.happened
    assert half <= clock < cell.cost, (
        f"{method.name}: wear at {half} was met at {clock} of {cell.cost} {cell.cost_unit}"
    )


def _wears(method: type[Method], plant: str) -> bool:
    return method.learns and getattr(PLANTS.get(plant), "example_wear", None) is not None


METHOD_CHECKS: dict[str, Callable[[type[Method], str], None]] = {
    "wear": check_wear,
    "contract": check_contract,
    "spec-roundtrip": check_spec_roundtrip,
    "determinism": check_determinism,
    "metrics": check_metrics,
    "quick-budget": check_quick_budget,
    "keeps-clock": check_plant_keeps_its_clock,
}


def plant_cases(plants: Sequence[type[Config]] | None = None) -> list[tuple[str, Callable[[], None]]]:
    """(id, thunk) for every plant check on every registered plant (or on ``plants``)."""
    return [
        (f"{p.name}-{c}", (lambda p=p, f=f: f(p)))
        for p in (PLANTS if plants is None else plants)
        for c, (f, applies) in PLANT_CHECKS.items()
        if applies(p)
    ]


def method_cases(methods: Sequence[type[Method]] | None = None) -> list[tuple[str, Callable[[], None]]]:
    """(id, thunk) for every method check on every (method, accepted plant) pair (of every
    registered method, or of ``methods``)."""
    return [
        (f"{m.name}-{plant}-{c}", (lambda m=m, plant=plant, f=f: f(m, plant)))
        for m in (METHODS if methods is None else methods)
        for plant in m.plants
        for c, f in METHOD_CHECKS.items()
        if c != "wear" or _wears(m, plant)
    ]
