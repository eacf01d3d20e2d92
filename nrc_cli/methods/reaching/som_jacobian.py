"""``som-jacobian``: the topology-conserving map of Ritter, Martinetz & Schulten (1989) with a
posture and a Jacobian per neuron; section 8.1.1, Approach 2, eqs. 8.7-8.9, figure 8.4.

Two fixed cameras see the target as a 4-D retinal vector x. Each trial:

- the neuron k whose w_k is nearest to x wins; the gross move sends the arm to theta_k and the
  cameras see the hand at x_g;
- the fine move corrects for the lattice's discreteness with the neuron's Jacobian,
  theta_final = theta_k + A_k (x - w_k) (eq. 8.7), and the cameras see the hand at x_f;
- improved estimates: theta* = theta_k + A_k (x - x_f) (eq. 8.8), and the Widrow-Hoff rule
  A* = A_k + (delta_theta - A_k delta_x) delta_x^T / |delta_x|^2 with delta_x = x_f - x_g and
  delta_theta the fine move (eq. 8.9);
- every neuron j learns, weighted by Gaussian neighbourhoods of lattice distance:
  w_j += gamma(t) g_jk (x - w_j), (theta, A)_j += gamma'(t) g'_jk ((theta, A)* - (theta, A)_j).

Widths and rates anneal exponentially from their initial to their final values over the budget.
``neighbourhood: false`` makes g = g' = delta ("similar to perceptron learning").

A second option, ``neighbour_offset``: in the book's rule every neighbour j is pulled towards the
winner's estimate theta*, the posture for the winner's centre w_k, not for its own w_j; a
neighbourhood that stays wide (as it must on an arm that keeps changing, the soft arm's floors)
then biases every posture towards its neighbours'. With the option each neighbour learns the
winner's estimate carried to its own centre by the winner's Jacobian, theta* + A* (w_j - w_k),
kept within the commands the plant takes (an early, wild A* would otherwise carry it off); on
the soft arm without friction 4.0 mm in place of 11.0 at sigma' = 0.6.

A deviation from the book, and why. In eq. 8.9 the fine move delta_theta = A_k (x - w_k) lies in
the range of A_k, so the Widrow-Hoff update can keep or lower A's rank but never raise it: a map
whose early fine moves go astray can lose a joint direction for good, and A initialised at zero
learns nothing at all (there is no fine move, delta_x = 0). nrc adds a small exploration
perturbation xi ~ N(0, explore(t)^2) to each training fine move, annealed to nothing, and
computes the estimates from the move actually made: delta_theta = A_k (x - w_k) + xi in eq. 8.9,
and theta* = theta_k + xi + A_k (x - x_f), the posture that would have put the hand on x had the
neuron been used with its own fine move. ``explore: [0, 0]`` is the book's rule.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.bounds import Radians, Setting
from nrc_cli.errors import Diverged, Stalled
from nrc_cli.methods.base import Evaluation, Method, Progress, collapse_reason, targets_memory
from nrc_cli.methods.reaching.base import PERTURB_METRICS, recovery_metrics
from nrc_cli.methods.reaching.ffn_base import collapse_spread_ratio, true_inverse
from nrc_cli.nets.som import JacobianLattice, exponential, learn_input, learn_output
from nrc_cli.plants.arms.arm3 import ARM3_STEREO
from nrc_cli.plants.arms.workcell import Workcell, WorkcellBatch
from nrc_cli.registry import Config

#: A side of the lattice: 1 to 100 neurons (the usual 7 x 12 x 4 has 336).
LatticeSide = Annotated[int, Field(ge=1, le=100)]
Rate = Annotated[float, Field(gt=0, le=1e6)]
Range = tuple[Rate, Rate]

SOM_METRICS = (
    "pos_err_mean_mm",
    "pos_err_p95_mm",
    "pos_err_pct_L",
    "extra_move_err_pct_L",
    "lattice_limit_pct_L",
    "limit_ratio",
    "untrained_winner_fraction",
    "dead_unit_fraction",
    "rank_deficient_fraction",
    "collapse_spread_ratio",
    "plant_calls",
)


class SOMJacobianConfig(Config):
    """The topology-conserving map with per-neuron postures and Jacobians."""

    kind: Literal["som-jacobian"]
    shape: tuple[LatticeSide, LatticeSide, LatticeSide] = Field(
        (7, 12, 4), description="Lattice shape (the size usually quoted for Ritter et al.)."
    )
    neighbourhood: bool = Field(True, description="Gaussian neighbourhoods; false: g = g' = delta.")
    gamma: Range = Field((1.0, 0.005), description="Learning rate of w, initial and final.")
    sigma: Range = Field((3.0, 0.1), description="Width of g (lattice units), initial and final.")
    gamma_out: Range = Field((0.9, 0.5), description="Learning rate of theta and A, initial and final.")
    sigma_out: Range = Field((2.0, 0.1), description="Width of g', initial and final.")
    explore: tuple[Setting, Setting] = Field(
        (0.1, 0.0005),
        description="Exploration on the training fine move, initial and final, in the plant's command unit (rad "
        "for arm3, bar for soft-arm); [0, 0] is the book's rule.",
    )
    theta_lower: list[Radians] = Field(
        [-1.5708, -1.5708, -3.1416],
        description="Initial commands are drawn in this box, in the plant's command unit (rad for arm3's postures).",
    )
    theta_upper: list[Radians] = Field(
        [1.5708, 1.5708, 0.0], description="Initial commands are drawn in this box (the upper corner)."
    )
    wh_eps_px: float = Field(
        0.0,
        ge=0,
        le=1e4,
        description="eq. 8.9 divided by |delta_x|^2 + eps^2 (pixels; 0: the book's rule): keeps a fine move that "
        "hardly moved the hand (inside a friction dead band) from blowing up A.",
    )
    anneal_trials: int | None = Field(
        None,
        ge=1,
        le=10**9,
        description="Rates, widths and exploration anneal over this many trials and then stay at their final "
        "values (the floors the map keeps adapting at); default the whole budget.",
    )
    neighbour_offset: bool = Field(
        False,
        description="Each neighbour j learns the winner's estimate carried to its own centre, theta* + A* (w_j - w_k), "
        "in place of theta* itself (the book's rule, which pulls a neighbour's posture towards the winner's).",
    )
    a_init: float = Field(0.0, ge=0, le=1e3, description="Scale of random initial Jacobians, rad per pixel (0: zero).")
    extra_moves: int = Field(1, ge=0, le=10, description="Extra corrective fine moves measured at evaluation.")
    eval_every: int | None = Field(
        None, ge=1, le=10**9, description="Trials between learning-curve points; default 1/100 of the budget."
    )
    curve_targets: int = Field(
        500, ge=10, le=100_000, description="Held-out targets the learning curve is measured on."
    )
    limit_per_cell: int = Field(
        60,
        ge=10,
        le=1000,
        description="Targets per neuron the lattice limit (lattice_limit_pct_L) is fitted on (a quarter as many "
        "measure it); 10 at least: a neuron's affine fit needs six of its own.",
    )

    retired: ClassVar[dict[str, str]] = {
        "baselines": "the nominal-model controller is a method of its own (nominal-model); experiments.yaml runs "
        "it beside the map on the arm the map meets (soft-arm-nominal-1deg-warm)"
    }

    @model_validator(mode="after")
    def _annealed(self) -> SOMJacobianConfig:
        a, b = self.explore
        if not ((a == b == 0) or (0 < a <= 10 and 0 < b <= 10)):
            raise ValueError(
                f"explore: both ends must be above 0 (at most 10 rad) to anneal between, or both 0 (the book's "
                f"rule), got {[a, b]}"
            )
        if len(self.theta_lower) != 3 or len(self.theta_upper) != 3:
            raise ValueError("theta_lower and theta_upper need 3 joint angles each")
        return self


class SOMJacobian(Method):
    name = "som-jacobian"
    config_model = SOMJacobianConfig
    summary = "3-D Kohonen lattice with a posture and a Jacobian per neuron, two-camera reaching"
    reference = "ch. 8.1.1 Approach 2, eqs. 8.7-8.9, fig. 8.4; Ritter, Martinetz & Schulten 1989"
    plants = ("arm3", "soft-arm")
    sensors = ("stereo",)
    example_plant = ARM3_STEREO
    metrics = SOM_METRICS
    perturb_metrics = (*PERTURB_METRICS, "recover_trials_within_1p5", "recovered_within_1p5")
    learns = True
    default_trials = 30_000
    quick_trials = 500
    #: a smoke run measures its learning curve and fits the lattice limit on fewer targets (the
    #: curve's points and the limit's fit do not shrink with the budget)
    quick_caps: ClassVar[dict[str, int]] = {"curve_targets": 50, "limit_per_cell": 15}
    budget_unit = "trials (a gross and a fine move each)"
    seeded = "targets, initial lattice, exploration, pixel noise"
    figures = ("reach", "learning_curve", "lattice", "hysteresis")

    #: measured from the suite: 30,000 trials on arm3 in about 45 s; a reach of the soft arm
    #: settles its muscles (about 0.5 ms measured, 17,000 reaches in 8.4 s), and a trial makes two
    trial_s = 1.5e-3
    target_s = 0.5e-3
    soft_reach_s: ClassVar[float] = 0.5e-3

    @classmethod
    def work(cls, spec) -> list[tuple[float, str]]:
        trials, n = spec.budget.trials or 0, spec.evaluate.n_targets
        reach = cls.soft_reach_s if spec.plant.kind == "soft-arm" else 0.0
        fit = int(np.prod(spec.method.shape)) * spec.method.limit_per_cell  # the lattice limit's targets
        return [
            (trials * (cls.trial_s + 2 * reach), f"budget.trials = {trials:,} {cls.budget_unit} on {spec.plant.kind}"),
            (n * (cls.target_s + 2 * reach), f"evaluate.n_targets = {n:,} held-out reaches"),
            (fit * (cls.target_s + reach) + fit / 4 * 2 * reach, f"the lattice limit's {fit:,} targets"),
        ]

    @classmethod
    def memory(cls, spec) -> list[tuple[float, str]]:
        """The trials' targets are drawn at once (position and retinal view, twice over), each
        held-out target's distance to every neuron is one matrix, and so is the lattice limit's
        per-cell fit."""
        cfg, trials = spec.method, spec.budget.trials
        size = int(np.prod(cfg.shape))
        points = trials // (cfg.eval_every or max(1, trials // 100)) + 2
        return [
            (trials * 7 * 8.0 * 3, f"budget.trials = {trials:,} targets drawn at once"),
            *targets_memory(spec, size * 8.0 * 2.2 + 200),
            (
                cfg.limit_per_cell * size * size * 8 * 2.2,
                f"the lattice limit's fit over a {'x'.join(map(str, cfg.shape))} lattice",
            ),
            (points * (cfg.curve_targets * size * 8 * 2.2 + 4 * 40.0), f"a learning curve of {points:,} points"),
        ]

    def fit(
        self, plant: Workcell, rng: np.random.Generator, trials: int, progress: Progress | None = None
    ) -> SOMJacobian:
        cfg = self.config
        cams = plant.sensor
        seen_targets = self.setup(plant, rng, trials)
        every = cfg.eval_every or max(1, trials // 100)
        lat = self.lattice_
        command = plant.command
        met = 0  # the wear met so far (the plant meets it on its own clock, plant calls)
        for t in range(trials):
            if plant.due():  # look at the map just before the plant changes, and just after
                before = self.record(plant, t)
                plant.apply_due()
                self.events_.append((before, self.record(plant, t)))
            elif len(plant.happened) > met:  # met during the last trial's moves: after it, then
                self.events_.append((len(self.curve_["trial"]) - 1, self.record(plant, t)))
            met = len(plant.happened)
            if t % every == 0:
                self.record(plant, t)
                if progress:
                    progress(t, trials)
            frac = annealed(t, trials, cfg.anneal_trials)
            x = seen_targets[t]  # the target, seen by both cameras
            if np.isnan(x).any():
                continue
            k = lat.winner(x)
            lat.wins[k] += 1
            x_g = cams.observe(plant.act(lat.theta[k]), rng)  # gross move
            xi = exponential(*cfg.explore, frac) * rng.normal(size=3) if cfg.explore[0] > 0 else np.zeros(3)
            d_theta = fine_move(lat.A[k], lat.w[k], x, xi)
            x_f = cams.observe(plant.act(lat.theta[k] + d_theta), rng)  # fine move (eq. 8.7)
            if np.isnan(x_g).any() or np.isnan(x_f).any():
                continue
            theta_star = posture_estimate(lat.theta[k], lat.A[k], x, x_f, xi)  # eq. 8.8
            A_star = widrow_hoff(lat.A[k], d_theta, x_f - x_g, cfg.wh_eps_px)  # eq. 8.9
            sig, sig_out = (
                (exponential(*cfg.sigma, frac), exponential(*cfg.sigma_out, frac)) if cfg.neighbourhood else (0, 0)
            )
            if cfg.neighbour_offset:  # theta*_j = theta* + A* (w_j - w_k), within the commands the plant takes
                theta_star = np.clip(theta_star + (lat.w - lat.w[k]) @ A_star.T, command.lower, command.upper)
            lat.learn_input(x, lat.neighbourhood(k, sig), exponential(*cfg.gamma, frac))
            lat.learn_output(theta_star, A_star, lat.neighbourhood(k, sig_out), exponential(*cfg.gamma_out, frac))
        self.record(plant, trials)
        self.plant_calls_ = plant.moves
        if trials and not np.isfinite(seen_targets).all(axis=1).any():
            raise Stalled(f"none of the {trials} trials' targets was seen by both cameras: nothing was learned")
        return self

    def setup(self, plant: Workcell, rng: np.random.Generator, trials: int) -> np.ndarray:
        """The lattice (w spread over the cameras' view of the workspace, random postures, A at
        a_init) and the curve's held-out set; returns the trials' targets as the cameras see
        them (they do not depend on what the map learns, so they are drawn at once)."""
        cfg, cams = self.config, plant.sensor
        sample = plant.targets(4096, rng)
        U = cams.project(sample)
        n = int(np.prod(cfg.shape))
        lo, hi = np.nanmin(U, axis=0), np.nanmax(U, axis=0)
        self.lattice_ = JacobianLattice(
            cfg.shape,
            w=rng.uniform(lo, hi, size=(n, 4)),
            theta=rng.uniform(cfg.theta_lower, cfg.theta_upper, size=(n, 3)),
            A=cfg.a_init * rng.normal(size=(n, 3, 4)),
        )
        self.L_ = float(np.max(sample.max(axis=0) - sample.min(axis=0)))  # linear size of the workspace
        self.curve_rng_ = np.random.default_rng(rng.integers(2**63))
        self.curve_x_ = plant.targets(cfg.curve_targets, self.curve_rng_)
        self.curve_: dict[str, list[float]] = {
            "trial": [],
            "plant_calls": [],
            "pos_err_mean_mm": [],
            "pos_err_pct_L": [],
        }
        self.events_: list[tuple[int, int]] = []
        return cams.observe(plant.targets(trials, rng), rng)

    # -- using the map -----------------------------------------------------------------------------
    def postures(self, U: np.ndarray) -> np.ndarray:
        """The fine move's posture for each retinal target (N, 4): theta_k + A_k (x - w_k) (eq. 8.7)."""
        lat = self.lattice_
        k = lat.winners(U)
        return lat.theta[k] + np.einsum("nij,nj->ni", lat.A[k], U - lat.w[k])

    def reach(self, plant: Workcell, U: np.ndarray, extra: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Gross and fine move for each retinal target (N, 4), then ``extra`` corrective fine
        moves theta += A_k (x - x_f); returns (hand positions after the fine move, after the
        last extra move). Measured (not counted) with the real hand."""
        lat = self.lattice_
        k = lat.winners(U)
        theta = lat.theta[k] + np.einsum("nij,nj->ni", lat.A[k], U - lat.w[k])
        if plant.traits.history:  # an arm whose rest depends on its history: move by move, as trained
            return _reach_in_turn(plant, lat.theta[k], theta, lat.A[k], U, extra)
        first = plant.hand(theta)
        hand = first
        for _ in range(extra):
            u_f = plant.sensor.project(hand)
            theta = theta + np.einsum("nij,nj->ni", lat.A[k], U - u_f)
            hand = plant.hand(theta)
        return first, hand

    def record(self, plant: Workcell, trial: int) -> int:
        """A learning-curve point, after checking that the lattice is sane; returns its index."""
        size = max(float(np.max(np.abs(self.lattice_.theta))), float(np.max(np.abs(self.lattice_.A))))
        if not np.isfinite(size) or size > 1e6:
            raise Diverged(
                f"the lattice's postures or Jacobians exploded (max |theta|, |A| = {size:.3g}) by trial {trial}; "
                "lower method.gamma_out"
            )
        U = plant.sensor.observe(self.curve_x_, self.curve_rng_)
        first, _ = self.reach(plant, U)
        err = 1000.0 * np.linalg.norm(first - self.curve_x_, axis=1)
        err = err[np.asarray(plant.arm.reachable(self.curve_x_))]  # over the reachable targets
        c = self.curve_
        c["trial"].append(trial)
        c["plant_calls"].append(plant.moves)
        c["pos_err_mean_mm"].append(float(np.nanmean(err)))
        c["pos_err_pct_L"].append(float(np.nanmean(err) / (10.0 * self.L_)))
        return len(c["trial"]) - 1

    # -- measurement ---------------------------------------------------------------------------
    def evaluate(self, plant: Workcell, rng: np.random.Generator, n: int) -> Evaluation:
        lat, cfg = self.lattice_, self.config
        targets = plant.targets(n, rng)
        U = plant.sensor.observe(targets, rng)
        seen = np.isfinite(U).all(axis=1)
        targets, U = targets[seen], U[seen]
        first, last = self.reach(plant, U, cfg.extra_moves)  # measured with the real hand, not counted
        reachable = np.asarray(plant.arm.reachable(targets))  # errors over these, as positioning_metrics
        err = 1000.0 * np.linalg.norm(first - targets, axis=1)[reachable]
        err_extra = 1000.0 * np.linalg.norm(last - targets, axis=1)[reachable]
        k = lat.winners(U)
        limit = self.lattice_limit(plant, rng, cfg.limit_per_cell)
        mean_pct = float(err.mean() / (10.0 * self.L_))
        sv = np.linalg.svd(lat.A, compute_uv=False)
        metrics = {
            "pos_err_mean_mm": float(err.mean()),
            "pos_err_p95_mm": float(np.percentile(err, 95)),
            "pos_err_pct_L": mean_pct,
            "extra_move_err_pct_L": float(err_extra.mean() / (10.0 * self.L_)),
            "lattice_limit_pct_L": limit,
            "limit_ratio": mean_pct / limit,
            "untrained_winner_fraction": float(np.mean(lat.wins[k] == 0)),
            "dead_unit_fraction": float(np.mean(lat.wins == 0)),
            "rank_deficient_fraction": float(np.mean(sv[:, -1] <= 1e-3 * sv[:, 0])),
            "collapse_spread_ratio": collapse_spread_ratio(self.postures(U), _true(plant, targets)),
            "plant_calls": float(self.plant_calls_),
        }
        if self.events_:
            metrics.update(recovery_metrics(self.curve_["trial"], self.curve_["pos_err_mean_mm"], *self.events_[0]))
            near = recovery_metrics(self.curve_["trial"], self.curve_["pos_err_mean_mm"], *self.events_[0], within=1.5)
            metrics["recover_trials_within_1p5"] = near["recover_plant_calls"]  # this curve's clock is trials
            metrics["recovered_within_1p5"] = near["recovered"]
        arrays = {
            "targets": targets,
            "reached": first,
            "w": lat.w.copy(),
            "theta": lat.theta.copy(),
            "A": lat.A.copy(),
            "lattice_hand": plant.hands(lat.theta) if plant.traits.history else plant.hand(lat.theta),
            "lattice_edges": lat.edges(),
            "wins": lat.wins.copy(),
        }
        if plant.traits.muscles:
            arrays["hysteresis_loop"] = plant.loop(2)
        return Evaluation(
            metrics,
            history={k: np.asarray(v, dtype=float) for k, v in self.curve_.items()},
            arrays=arrays,
            collapsed=collapse_reason(metrics["collapse_spread_ratio"]),
        )

    def lattice_limit(self, plant: Workcell, rng: np.random.Generator, per_cell: int) -> float:
        """The best any map with these w can do: per neuron, theta and A fitted by least squares
        to the exact inverse kinematics (front, elbow up) over the targets of its cell (the
        targets it wins), then measured on other targets. Mean error in % of L."""
        lat = self.lattice_
        n = per_cell * lat.size
        fit_x, test_x = plant.targets(n, rng), plant.targets(n // 4, rng)
        fit_u, test_u = plant.sensor.project(fit_x), plant.sensor.project(test_x)
        if plant.traits.muscles:  # the commands that hold each posture, frictionless
            true = plant.true_commands(fit_x)
            ok = np.isfinite(true).all(axis=1) & np.isfinite(fit_u).all(axis=1)
            fit_u, true = fit_u[ok], true[ok]
        else:
            sols, valid = plant.arm.ik(fit_x)
            ok = valid[:, 0] & np.isfinite(fit_u).all(axis=1)
            fit_u, true = fit_u[ok], sols[ok, 0]
        k = lat.winners(fit_u)
        theta, A = lat.theta.copy(), lat.A.copy()
        for j in np.unique(k):
            cell = k == j
            if cell.sum() < 6:
                continue
            design = np.hstack([np.ones((cell.sum(), 1)), fit_u[cell] - lat.w[j]])
            coef, *_ = np.linalg.lstsq(design, true[cell], rcond=None)
            theta[j], A[j] = coef[0], coef[1:].T
        test_ok = np.isfinite(test_u).all(axis=1)
        kt = lat.winners(test_u[test_ok])
        q = theta[kt] + np.einsum("nij,nj->ni", A[kt], test_u[test_ok] - lat.w[kt])
        if plant.traits.history:  # the map's own procedure: gross move, then fine move
            hands, _ = _reach_in_turn(plant, theta[kt], q, A[kt], test_u[test_ok], 0)
        else:
            hands = plant.hand(q)
        err = 1000.0 * np.linalg.norm(hands - test_x[test_ok], axis=1)
        return float(err.mean() / (10.0 * self.L_))


def _true(plant, targets: np.ndarray) -> np.ndarray:
    """The exact inverse in the plant's command unit: postures (elbow up), or for the muscle
    arm the pressures that hold them without friction."""
    return plant.true_commands(targets) if plant.traits.muscles else true_inverse(plant, targets, "elbow-up")


def _reach_in_turn(
    plant, gross: np.ndarray, fine: np.ndarray, A: np.ndarray, U: np.ndarray, extra: int
) -> tuple[np.ndarray, np.ndarray]:
    """The map's procedure on an arm whose rest depends on its history, target after target on
    a copy of the arm as it is (each reach from where the last left it): the gross move to the
    winner's command, the fine move (eq. 8.7), then ``extra`` corrective moves
    cmd += A_k (x - x_f). Training makes the same gross-then-fine moves, so what the map learned
    about the arm's hysteresis is used the way it was learned. Returns the hands after the fine
    move and after the last extra move. Not counted."""
    arm = plant.measuring_copy()
    first, last = np.empty((len(fine), 3)), np.empty((len(fine), 3))
    for i in range(len(fine)):
        arm.act(gross[i])
        cmd = fine[i]
        first[i] = hand = arm.act(cmd)
        for _ in range(extra):
            cmd = cmd + A[i] @ (U[i] - arm.sensor.project(hand[None])[0])
            hand = arm.act(cmd)
        last[i] = hand
    return first, last


def annealed(t: int, trials: int, anneal_trials: int | None) -> float:
    """How far trial t is along the annealing, 0 to 1: over the whole budget, or over
    ``anneal_trials`` and then at the floors."""
    if anneal_trials is None:
        return t / max(1, trials - 1)
    return min(1.0, t / max(1, anneal_trials - 1))


# The learning rule's steps, for one map or (with a leading axis over maps) for many in lock-step.
def fine_move(A_k: np.ndarray, w_k: np.ndarray, x: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """eq. 8.7: delta_theta = A_k (x - w_k) + xi, the fine move from the winner's posture (with
    the exploration xi)."""
    return (A_k @ (x - w_k)[..., :, None])[..., 0] + xi


def posture_estimate(theta_k: np.ndarray, A_k: np.ndarray, x: np.ndarray, x_f: np.ndarray, xi: np.ndarray):
    """eq. 8.8: theta* = theta_k + xi + A_k (x - x_f), the posture that would have hit x,
    estimated from the fine move made and where it landed, x_f."""
    return theta_k + xi + (A_k @ (x - x_f)[..., :, None])[..., 0]


def widrow_hoff(A: np.ndarray, d_theta: np.ndarray, d_x: np.ndarray, eps: float = 0.0) -> np.ndarray:
    """eq. 8.9: A* = A + (delta_theta - A delta_x) delta_x^T / |delta_x|^2, the Widrow-Hoff step
    that makes A map the move seen, delta_x, onto the move made, delta_theta (A itself when the
    hand did not move). ``eps`` > 0 divides by |delta_x|^2 + eps^2 instead (normalised LMS): a
    move seen as a pixel or less then changes A by little, not by the move over its noise."""
    nrm = (d_x[..., None, :] @ d_x[..., :, None])[..., 0, 0]
    moved = nrm > 1e-12
    if eps:
        nrm = nrm + eps * eps
    step = (d_theta - (A @ d_x[..., :, None])[..., 0])[..., :, None] * d_x[..., None, :]
    return np.where(moved[..., None, None], A + step / np.where(moved, nrm, 1.0)[..., None, None], A)


def fit_lockstep(
    config: SOMJacobianConfig, plants: list[Workcell], rngs: list[np.random.Generator], trials: int
) -> list[SOMJacobian]:
    """Train one map per (plant, generator) in lock-step, as whole-batch array operations over
    the maps (for seed sweeps). Each map draws from its own generator in the same order as
    :meth:`SOMJacobian.fit`, so it ends where its own run would (up to rounding); the plants must
    be alike (one arm and camera pair) and meet no wear and tear, and no learning curve is kept.
    """
    if any(p.pending for p in plants):
        raise ValueError("lock-step training does not take perturbations")
    cells = WorkcellBatch(plants)
    cfg, S = config, len(plants)
    maps = [SOMJacobian(cfg) for _ in plants]
    X = np.stack([m.setup(p, r, trials) for m, p, r in zip(maps, plants, rngs, strict=True)], axis=1)  # (T, S, 4)
    W = np.stack([m.lattice_.w for m in maps])
    TH = np.stack([m.lattice_.theta for m in maps])
    A = np.stack([m.lattice_.A for m in maps])
    for s_, m in enumerate(maps):  # the maps keep views into the stacked arrays
        m.lattice_.w, m.lattice_.theta, m.lattice_.A = W[s_], TH[s_], A[s_]
    cams, lattice_d2 = plants[0].sensor, maps[0].lattice_.d2
    command = plants[0].command
    noise = cams.noise_px
    rows = np.arange(S)

    def move_and_look(theta: np.ndarray, pixel_noise: np.ndarray, live: np.ndarray) -> np.ndarray:
        """The live maps' arms sent to their postures (a plant call each), the cameras' view."""
        hands = cells.act(theta, live)
        u = cams.project(hands) + pixel_noise
        u[~cams.in_view(hands)] = np.nan
        return u

    for t in range(trials):
        frac = annealed(t, trials, cfg.anneal_trials)
        x = X[t]
        live = np.isfinite(x).all(axis=1)
        if not live.any():
            continue
        # each map's random draws, in the order its own run makes them: gross-move pixel noise,
        # exploration, fine-move pixel noise (none for a trial whose target is unseen)
        n_g, xi, n_f = np.zeros((S, 4)), np.zeros((S, 3)), np.zeros((S, 4))
        sd = exponential(*cfg.explore, frac)
        for s_ in np.flatnonzero(live):
            r = rngs[s_]
            if noise > 0:
                n_g[s_] = r.normal(size=4) * noise
            if cfg.explore[0] > 0:
                xi[s_] = sd * r.normal(size=3)
            if noise > 0:
                n_f[s_] = r.normal(size=4) * noise
        k = np.argmin(np.sum((W - np.where(live[:, None], x, 0.0)[:, None, :]) ** 2, axis=2), axis=1)
        Ak, wk, thk = A[rows, k], W[rows, k], TH[rows, k]
        x_g = move_and_look(thk, n_g, live)  # gross moves
        d_theta = fine_move(Ak, wk, np.where(live[:, None], x, wk), xi)
        x_f = move_and_look(thk + d_theta, n_f, live)  # fine moves (eq. 8.7)
        ok = live & np.isfinite(x_g).all(axis=1) & np.isfinite(x_f).all(axis=1)
        for s_ in np.flatnonzero(live):
            maps[s_].lattice_.wins[k[s_]] += 1
        if not ok.any():
            continue
        x_f_ok = np.where(ok[:, None], x_f, 0.0)  # the maps whose trial failed learn nothing (h = 0)
        theta_star = posture_estimate(thk, Ak, np.where(ok[:, None], x, 0.0), x_f_ok, xi)
        A_star = widrow_hoff(Ak, d_theta, x_f_ok - np.where(ok[:, None], x_g, 0.0), config.wh_eps_px)
        d2 = lattice_d2[k]  # (S, n): each map's winner's lattice distances
        if cfg.neighbourhood:
            g = np.exp(-d2 / (2 * exponential(*cfg.sigma, frac) ** 2))
            g_out = np.exp(-d2 / (2 * exponential(*cfg.sigma_out, frac) ** 2))
        else:
            g = g_out = (d2 == 0).astype(float)
        h = exponential(*cfg.gamma, frac) * g * ok[:, None]
        h_out = exponential(*cfg.gamma_out, frac) * g_out * ok[:, None]
        if cfg.neighbour_offset:  # theta*_j = theta* + A* (w_j - w_k), per map, within the commands
            theta_star = theta_star[:, None, :] + np.einsum("snj,sij->sni", W - wk[:, None, :], A_star)
            theta_star = np.clip(theta_star, command.lower, command.upper)
        learn_input(W, np.nan_to_num(x), h)  # the same steps as a single map's, over the maps
        learn_output(TH, A, theta_star, A_star, h_out)
    for m, p in zip(maps, plants, strict=True):
        m.record(p, trials)
        m.plant_calls_ = p.moves
    return maps
