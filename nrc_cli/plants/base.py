"""What every plant offers, and what every arm offers on top (the Gymnasium ``core.py`` of nrc).

A *plant* is what a method controls. Its spec section is a pydantic config model that names
the kind, a one-line summary and a reference, and whose ``build(perturb, rng)`` makes the runtime
plant (``rng`` is the plant's own stream of the run's seed, for a plant that draws something
to be built, such as the rooms of the grid world); ``PLANTS`` (in ``nrc_cli/plants/__init__.py``)
is the plain list of those config classes, so a new plant kind is one file (the runtime class
and its config) and one line there.

The runtime plant, :class:`Plant`:

- ``kind``: the config kind it was built from;
- ``command``: what it is commanded with (joint angles, torques, muscle pressures, steering),
  as a :class:`Command` with its unit, its size and its bounds;
- ``cost`` and ``cost_unit``: the counter of its own cost (plant calls of an arm, simulated
  seconds of a dynamic arm), the clock its wear and tear (``perturb``) runs on;
- ``pending`` and ``happened``: the wear still to come and the wear met (with the plant's
  cost when it was met). The plant owns this clock: a perturbation fires when the plant's own
  counter reaches its ``at``, whatever the method does (a workcell checks before every move, a
  dynamic arm at every simulated second). A method that wants to look at itself just before
  may ask ``due()`` and call ``apply_due()`` first; :class:`WearAndTear` is that bookkeeping;
- ``reset(rng)``: the plant as it was built (counters at zero, no wear met), for a new episode;
- ``act(...)``: the one verb, the plant acted on with its command (an arm sent to postures, the
  muscles given pressures, a second of torques, a frame of steering, a path followed in a room);
  a plant's cost is counted by the plant alone, in ``act`` and in its own sensing (a sonar
  scan, a rendered frame), and no code outside a plant changes its counters or its wear;
- ``traits``: what the plant is (:class:`Traits`), declared on its class: conformance chooses
  its checks by these and methods read them, never probing for attributes.

Every arm, :class:`Arm`, is a plain class over numpy arrays, vectorised over a leading batch
axis: ``dof`` and ``dim``, joint limits, ``fk``, the analytic ``jacobian``, ``ik`` with all
closed-form solutions (and ``has_closed_form_ik``), ``reach`` and ``reachable``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np


@dataclass(frozen=True)
class Command:
    """What a plant is commanded with: ``name`` (joint angles, joint torques, ...), ``unit``,
    ``size`` (values per command) and elementwise bounds (``None``: unbounded)."""

    name: str
    unit: str
    size: int
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None


class Arm(Protocol):
    """A manipulator's kinematics (SI units: m, rad). Every method takes batches: ``q`` (N, dof),
    ``x`` (N, dim); a single posture or target (dof,) / (dim,) gives unbatched results."""

    kind: str
    dof: int
    dim: int
    lower: np.ndarray
    upper: np.ndarray
    #: Index of the elbow joint, whose sign picks the elbow branch.
    ELBOW: int
    #: Which closed-form solutions (indices into ik's second axis) make up each elbow branch.
    BRANCHES: ClassVar[dict[str, tuple[int, ...]]]

    @property
    def reach(self) -> float:
        """The largest distance from ``origin`` the hand can reach, m."""

    @property
    def origin(self) -> np.ndarray:
        """The centre of the arm's reach (the base of a planar arm, arm3's shoulder), (dim,)."""

    @property
    def has_closed_form_ik(self) -> bool: ...

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Hand position(s) of posture(s) q."""

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """d fk / d q, (N, dim, dof)."""

    def ik(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All closed-form solutions (N, n_solutions, dof) and which are valid (N, n_solutions)."""

    def reachable(self, x: np.ndarray) -> np.ndarray:
        """Whether each target can be reached within the joint limits."""

    def link_positions(self, q: np.ndarray) -> np.ndarray:
        """Base, joints and hand of posture(s) q, (N, links + 1, dim)."""

    def elbow_up(self, q: np.ndarray) -> np.ndarray: ...
    def home(self) -> np.ndarray: ...
    def sample_joints(self, n: int, rng: np.random.Generator) -> np.ndarray: ...
    def copy(self) -> Arm: ...
    def with_link_scaled(self, link: int, scale: float) -> Arm: ...


@dataclass(frozen=True)
class Traits:
    """What a plant is, declared on its class as ``traits``.

    - ``arm``: it has a manipulator's kinematics, ``plant.arm`` (an :class:`Arm`; closed-form
      inverse where ``plant.arm.has_closed_form_ik``);
    - ``dynamics``: rigid-body joint dynamics, ``plant.dyn``, acted on a simulated second of
      torques at a time;
    - ``muscles``: pneumatic muscles: commanded with pressure differences, a static model
      (``plant.model``, ``true_commands``) and a hysteresis loop (``loop``, ``loop_width``);
    - ``history``: where it comes to rest depends on where it was, so that reaches are made one
      after the other (``hands``: commands in turn, on a copy of the plant).
    """

    arm: bool = False
    dynamics: bool = False
    muscles: bool = False
    history: bool = False


class Perturbation(Protocol):
    """Wear and tear: something that changes the real plant when its counter reaches ``at``."""

    at: int

    def apply(self, plant: Plant) -> None: ...


class Plant(Protocol):
    """What every plant offers; see the module's docstring."""

    kind: str
    traits: ClassVar[Traits]
    command: Command
    cost_unit: str
    pending: list[Perturbation]
    happened: list[tuple[int, Perturbation]]

    @property
    def cost(self) -> int:
        """The plant's own cost so far, in ``cost_unit``."""

    def act(self, *command): ...
    def due(self) -> bool: ...
    def apply_due(self, everything: bool = False) -> list[Perturbation]: ...
    def reset(self, rng: np.random.Generator) -> Plant: ...


class WearAndTear:
    """The wear of a plant on the plant's own clock, its ``cost``: a perturbation is due when
    the cost has reached its ``at``. A plant calls :meth:`apply_due` wherever its counter
    advances (so that no method can miss it); ``pending`` is kept sorted by ``at``."""

    pending: list[Perturbation]
    happened: list[tuple[int, Perturbation]]

    def due(self) -> bool:
        """Whether a perturbation's time has come: its ``at`` reached by the plant's cost."""
        return bool(self.pending) and self.pending[0].at <= self.cost

    def apply_due(self, everything: bool = False) -> list[Perturbation]:
        """Apply the perturbations whose time has come (all of them with ``everything``), noting
        the cost at which each was met."""
        done = []
        while self.pending and (everything or self.pending[0].at <= self.cost):
            event = self.pending.pop(0)
            event.apply(self)
            self.happened.append((self.cost, event))
            done.append(event)
        return done
