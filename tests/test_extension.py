"""The contracts are the whole story: a plant and a method written here, in this one file, are
registered, pass the whole conformance suite and run from the command line, touching no other
file of nrc.

The plant is a motor on a rail: commanded with a voltage u, the carriage goes to x = k u. The
method learns the inverse gain by the delta rule from its own moves, u = w x*, w += eta (x* -
x) x* (a one-weight specialised learner)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import ClassVar, Literal

import numpy as np
import pytest
from pydantic import Field
from typer.testing import CliRunner

from nrc_cli.cli import app
from nrc_cli.methods.base import Evaluation, Method
from nrc_cli.plants.base import Command, Traits
from nrc_cli.registry import Config
from nrc_cli.testing import method_cases, plant_cases, registered


# -- the plant: one file's worth ---------------------------------------------------------------------
@dataclass
class Rail:
    """A carriage on a rail driven by a motor of gain k (m per volt); targets in [lo, hi] m."""

    k: float
    lo: float
    hi: float
    moves: int = 0
    pending: list = field(default_factory=list)
    happened: list = field(default_factory=list)
    kind = "rail"
    cost_unit = "plant calls"
    traits: ClassVar[Traits] = Traits()  # what it is: no arm, no dynamics, no muscles

    @property
    def command(self) -> Command:
        return Command("motor voltage", "V", 1, np.array([-10.0]), np.array([10.0]))

    @property
    def cost(self) -> int:
        return self.moves

    def targets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(self.lo, self.hi, size=n)

    def act(self, u: np.ndarray) -> np.ndarray:
        """The one verb: the motor given voltages u; where the carriage goes. Counted."""
        u = np.clip(np.asarray(u, dtype=float), -10.0, 10.0)
        self.moves += u.size
        return self.k * u

    def due(self) -> bool:  # a rail accepts no wear (the spec's perturb list has no kind for it)
        return False

    def apply_due(self, everything: bool = False) -> list:
        return []

    def reset(self, rng: np.random.Generator | None = None) -> Rail:
        return Rail(self.k, self.lo, self.hi)


class RailConfig(Config):
    """A motor on a rail: the carriage goes to k u for a voltage u."""

    name: ClassVar[str] = "rail"
    summary: ClassVar[str] = "a carriage on a rail, x = k u"
    reference: ClassVar[str] = "tests/test_extension.py"

    kind: Literal["rail"]
    k: float = Field(0.05, gt=0, le=10, description="Motor gain, m per volt.")
    lo: float = Field(0.0, ge=-1, le=1, description="Lowest target, m.")
    hi: float = Field(0.4, ge=-1, le=1, description="Highest target, m.")

    def build(self, perturb=(), rng=None) -> Rail:
        return Rail(self.k, self.lo, self.hi)


# -- the method: one file's worth --------------------------------------------------------------------
class GainConfig(Config):
    """Learn the inverse gain by the delta rule."""

    kind: Literal["gain"]
    eta: float = Field(20.0, gt=0, le=1e3, description="Learning rate, V per m^2.")
    tolerance_mm: float = Field(1.0, gt=0, description="A target counts as reached within this, mm.")


class GainLearner(Method):
    """u = w x*; after each move, w += eta (x* - x) x*."""

    name = "gain"
    config_model = GainConfig
    summary = "one weight, the inverse motor gain, learned by the delta rule from its own moves"
    reference = "tests/test_extension.py"
    plants = ("rail",)
    sensors = ()
    metrics = ("pos_err_mean_mm", "success_rate", "gain_err_pct")
    learns = True
    budget_unit = "plant calls"
    default_trials = 400
    quick_trials = 200
    seeded = "targets"
    figures = ("learning_curve",)

    def fit(self, plant: Rail, rng: np.random.Generator, trials: int, progress=None) -> GainLearner:
        self.w_ = 0.0
        curve = []
        for _ in range(trials):
            x_star = plant.targets(1, rng)[0]
            x = plant.act(np.array([self.w_ * x_star]))[0]
            self.w_ += self.config.eta * (x_star - x) * x_star
            curve.append(abs(self.w_ * plant.k - 1.0))
        self.curve_ = np.array(curve)
        return self

    def evaluate(self, plant: Rail, rng: np.random.Generator, n: int) -> Evaluation:
        x_star = plant.targets(n, rng)
        err_mm = 1000 * np.abs(plant.act(self.w_ * x_star) - x_star)
        metrics = {
            "pos_err_mean_mm": float(err_mm.mean()),
            "success_rate": float(np.mean(err_mm <= self.config.tolerance_mm)),
            "gain_err_pct": float(100 * abs(self.w_ * plant.k - 1.0)),
        }
        history = {"plant_calls": np.arange(1.0, len(self.curve_) + 1), "gain_err": self.curve_}
        return Evaluation(metrics, history=history)


# -- the proof ---------------------------------------------------------------------------------------
@pytest.fixture
def tiny():
    with registered(plants=[RailConfig], methods=[GainLearner]):
        yield


def test_the_conformance_suite_passes_on_a_plant_and_a_method_written_here(tiny):
    cases = plant_cases([RailConfig]) + method_cases([GainLearner])
    assert {c.rsplit("-", 1)[-1] for c, _ in cases} >= {"protocol", "contract", "determinism", "metrics"}
    for _, check in cases:
        check()


def test_a_plant_that_declares_no_traits_fails_conformance_saying_so():
    """Conformance chooses a plant's checks by its declared traits; a plant class without them
    gets a failing case that says so, never a silent skip of the checks that would apply."""

    class Untold(Rail):
        traits = None  # as a class that never declared them reads

    class UntoldConfig(RailConfig):
        name: ClassVar[str] = "untold"
        kind: Literal["untold"]

        def build(self, perturb=(), rng=None) -> Untold:
            return Untold(self.k, self.lo, self.hi)

    cases = dict(plant_cases([UntoldConfig]))
    with pytest.raises(AssertionError, match="declares no traits"):
        cases["untold-traits"]()


def test_the_lock_step_trainers_and_the_environments_leave_the_plants_clocks_to_the_plants():
    """What the conformance suite's keeps-clock cases check for every method's run, here for the
    code that drives plants outside a run: the lock-step trainers over seeds and the Gymnasium
    environments. An assignment to a plant's counters or wear from outside it is caught."""
    from nrc_cli.envs import ENVS, gymnasium
    from nrc_cli.methods.dynamics.feedback_error import FeedbackError, FeedbackErrorConfig
    from nrc_cli.methods.reaching.som_jacobian import fit_lockstep
    from nrc_cli.plants.arms.arm3_dynamics import Arm3DynamicsConfig
    from nrc_cli.spec import validate_spec
    from nrc_cli.testing import watching_plants

    with watching_plants() as intruders:
        som = validate_spec({"plant": {"kind": "arm3", "sensor": {"kind": "stereo"}},
                             "method": {"kind": "som-jacobian", "shape": [3, 3, 3]}}, "<t>")  # fmt: skip
        fit_lockstep(som.method, [som.plant.build(), som.plant.build()], [np.random.default_rng(s) for s in (1, 2)], 20)
        dyn = Arm3DynamicsConfig(kind="arm3-dynamics")
        FeedbackError(FeedbackErrorConfig(kind="feedback-error")).fit_lockstep([dyn.build(), dyn.build()], 2)
        for name in ENVS:
            env = gymnasium.make(name)
            env.reset(seed=1)
            for _ in range(30):
                env.step(env.action_space.sample())
            env.close()
    assert not intruders, sorted(set(intruders))


def test_nrc_runs_them_from_a_spec(tiny, tmp_path):
    spec = tmp_path / "rail.yaml"
    spec.write_text(
        "seed: 3\nplant: {kind: rail, k: 0.05}\nmethod: {kind: gain}\nevaluate: {n_targets: 100}\n"
        "expect: {gain_err_pct: {le: 1.0}}\n"
    )
    r = CliRunner().invoke(app, ["run", str(spec), "--out", str(tmp_path / "runs"), "-f", "json"])
    assert r.exit_code == 0, r.stderr
    [run] = json.loads(r.stdout)
    assert run["plant"] == "rail" and run["metrics"]["gain_err_pct"] <= 1.0 and run["passed"]
    assert (tmp_path / "runs" / "rail").is_dir()
    listed = json.loads(CliRunner().invoke(app, ["list-methods", "-f", "json"]).stdout)
    assert "gain" in {m["name"] for m in listed}
    bad = CliRunner().invoke(app, ["validate", str(spec), "--set", "method.kind=gian"])
    assert bad.exit_code == 2 and "did you mean 'gain'" in bad.stderr


def test_they_are_gone_after_the_block(tmp_path):
    with registered(plants=[RailConfig], methods=[GainLearner]):
        pass
    spec = tmp_path / "rail.yaml"
    spec.write_text("plant: {kind: rail}\nmethod: {kind: gain}\n")
    r = CliRunner().invoke(app, ["validate", str(spec)])
    assert r.exit_code == 2 and "unknown kind 'rail'" in r.stderr and "unknown kind 'gain'" in r.stderr
