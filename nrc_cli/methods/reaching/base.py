"""What the reaching methods share: the positioning report (over reachable targets, the
unreachable ones apart with their floor), recovery from wear read off a learning curve, the
arms to draw, and the family base of the inverse-kinematics baselines."""

from __future__ import annotations

from typing import Any

import numpy as np

from nrc_cli.arrays import project_into_limits
from nrc_cli.methods.base import Method, targets_memory
from nrc_cli.plants.arms.workcell import Workcell


def needs_closed_form(plant_config: Any, method_config: Any) -> str | None:
    """The method (or its measurements) needs closed-form IK of the arm."""
    if not plant_config.closed_form_ik:
        return (
            f"plant: {method_config.kind} needs closed-form inverse kinematics, which a "
            f"{plant_config.dof}-link planar arm does not have (it is redundant for a 2-D target); "
            "use dls-ik, or 2 links"
        )
    return None


#: The metrics :func:`positioning_metrics` returns, for the registry entries that use it.
POSITIONING_METRICS = (
    "pos_err_mean_mm",
    "pos_err_p95_mm",
    "pos_err_max_mm",
    "pos_err_mean_pct_reach",
    "success_rate",
    "unreachable_targets",
    "unreachable_err_mean_mm",
    "unreachable_floor_mm",
    "unsolved_targets",
    "unseen_targets",
)


#: What a learning method adds when the spec perturbs the plant (see ``perturb`` in the spec).
PERTURB_METRICS = (
    "err_before_perturb_mm",
    "err_after_perturb_mm",
    "recover_plant_calls",
    "recovered",
)


def recovery_metrics(
    clock: list[float], err: list[float], before: int, after: int, within: float = 2.0
) -> dict[str, float]:
    """The PERTURB_METRICS from a learning curve (``clock``: plant calls or trials; ``err``: held-out
    error in mm) and the indices of its points just before and just after a perturbation.

    The error before is the mean of the last five points (one alone is noisy); recovery is the
    first point after at or below ``within`` times that (twice), counted from the change
    (``recovered`` 0, and the rest of the run counted, if it never gets there).
    """
    level = float(np.mean(err[max(0, before - 4) : before + 1]))
    back = next((i for i in range(after, len(err)) if err[i] <= within * level), None)
    return {
        "err_before_perturb_mm": level,
        "err_after_perturb_mm": float(err[after]),
        "recover_plant_calls": float((clock[back] if back is not None else clock[-1]) - clock[after]),
        "recovered": float(back is not None),
    }


def positioning_metrics(
    plant: Workcell, targets: np.ndarray, reached: np.ndarray, tolerance_mm: float
) -> dict[str, float]:
    """The positioning report shared by every reaching method.

    ``reached`` holds where the hand went, NaN for targets the controller declined to move to
    (it found no solution, or its sensor did not see the target). The errors (``pos_err_*``) are
    over the reachable targets it moved to, so that a workspace poking outside the arm's reach
    does not dominate them (a learned controller always moves; analytic-ik declines an
    unreachable target); the unreachable targets it moved to are reported apart
    (``unreachable_err_mean_mm``) beside the least error any controller can have on them, their
    distance to the nearest point the arm reaches (``unreachable_floor_mm``); both 0 when every
    target is reachable. ``success_rate`` is the fraction of the reachable targets it reached
    within ``tolerance_mm``, so declining a reachable target counts against it and declining an
    unreachable one does not.
    """
    reachable = np.asarray(plant.arm.reachable(targets))
    moved = ~np.isnan(reached).any(axis=1)
    err_all = 1000.0 * np.linalg.norm(reached - targets, axis=1)  # NaN where not moved
    counted = moved & reachable
    err_mm = err_all[counted] if counted.any() else np.array([np.nan])
    hit = counted & (err_all <= tolerance_mm)
    n_reachable = int(reachable.sum())
    out_moved = moved & ~reachable
    return {
        "pos_err_mean_mm": float(np.mean(err_mm)),
        "pos_err_p95_mm": float(np.percentile(err_mm, 95)),
        "pos_err_max_mm": float(np.max(err_mm)),
        "pos_err_mean_pct_reach": float(np.mean(err_mm) / (10.0 * plant.arm.reach)),
        "success_rate": float(hit.sum() / n_reachable) if n_reachable else float("nan"),
        "unreachable_targets": float(len(targets) - n_reachable),
        "unreachable_err_mean_mm": float(err_all[out_moved].mean()) if out_moved.any() else 0.0,
        "unreachable_floor_mm": float(reach_floor_mm(plant.arm, targets[~reachable]).mean())
        if n_reachable < len(targets)
        else 0.0,
        "unsolved_targets": float((reachable & ~moved).sum()),
        "unseen_targets": float((~np.asarray(plant.sensor.in_view(targets))).sum()),
    }


def drawn_arms(plant: Workcell, postures: np.ndarray, n: int = 3) -> np.ndarray:
    """The real arm (as it stands, worn or not) in the first ``n`` of the postures it was sent to,
    as link positions (n, links + 1, dim), for the reach figure."""
    q = postures[~np.isnan(postures).any(axis=1)][:n]
    return plant.arm.link_positions(q + plant.offset) if len(q) else np.zeros((0, plant.arm.dof + 1, plant.arm.dim))


def reach_floor_mm(arm, x: np.ndarray, starts: int = 8, iterations: int = 60) -> np.ndarray:
    """Distance from each target x (N, dim) to the nearest point the arm can reach, mm: the
    least error any controller can have on it. Damped Gauss-Newton steps on |x - fk(q)|^2,
    clipped to 0.5 rad and projected into the joint limits (as dls-ik's), from the home posture and ``starts``
    postures drawn with a fixed generator (so it is deterministic); the least residual wins.
    Near the singular stretched or folded arm the steps converge slowly: the floor is good to
    about a millimetre, an upper bound of the true distance."""
    rng = np.random.default_rng(0)
    best = np.full(len(x), np.inf)
    eye = np.eye(arm.dim)
    for k in range(starts + 1):
        q = np.tile(arm.home(), (len(x), 1)) if k == 0 else arm.sample_joints(len(x), rng)
        for _ in range(iterations):
            e = x - arm.fk(q)
            J = arm.jacobian(q)
            Jt = np.swapaxes(J, 1, 2)
            dq = (Jt @ np.linalg.solve(J @ Jt + 1e-4 * eye, e[..., None]))[..., 0]
            dq *= np.minimum(1.0, 0.5 / np.maximum(np.linalg.norm(dq, axis=1), 1e-300))[:, None]
            q = project_into_limits(q + dq, arm.lower, arm.upper)
        best = np.minimum(best, np.linalg.norm(x - arm.fk(q), axis=1))
    return 1000.0 * best


#: reach_floor_mm's descents, per target out of reach (measured: analytic-ik-planar's box, 100,000
#: targets of which 34,600 out of reach, in 10.4 s).
FLOOR_S = 300e-6


def floor_work(spec: Any) -> list[tuple[float, str]]:
    """The time positioning_metrics spends on the reach floor (reach_floor_mm) of the targets out
    of reach, their share counted on 1,000 targets of the spec's workspace."""
    plant = spec.plant.build(spec.perturb, np.random.default_rng(0))
    out = 1.0 - float(np.mean(plant.arm.reachable(plant.targets(1000, np.random.default_rng(0)))))
    n = round(out * spec.evaluate.n_targets)
    return (
        [(n * FLOOR_S, f"about {n:,} of evaluate.n_targets out of reach, searched for the nearest reach")] if n else []
    )


class IKMethod(Method):
    """What the inverse-kinematics baselines share: the arms, every target solved at once."""

    target_s = 40e-6  # measured from the suite: dls-ik on 10,000 targets in 0.4 s

    plants = ("planar-arm", "arm3")
    figures = ("reach", "learning_curve")
    metrics = POSITIONING_METRICS
    seeded = "targets, sensor noise"

    @classmethod
    def work(cls, spec: Any) -> list[tuple[float, str]]:
        return super().work(spec) + floor_work(spec)

    @classmethod
    def memory(cls, spec: Any) -> list[tuple[float, str]]:
        """Every target's solutions, postures and hand at once."""
        return targets_memory(spec, 1000.0)
