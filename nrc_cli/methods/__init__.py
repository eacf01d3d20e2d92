"""Learning schemes and baselines, one readable file each. ``METHODS`` is the one list of
methods a spec can name; ``nrc list-methods`` prints it."""

from __future__ import annotations

import numpy as np

from nrc_cli.methods.analytic_ik import AnalyticIK, AnalyticIKConfig
from nrc_cli.methods.base import PERTURB_METRICS, POSITIONING_METRICS, Method, ik_memory
from nrc_cli.methods.computed_torque import ComputedTorque, ComputedTorqueConfig
from nrc_cli.methods.dls_ik import DLSIK, DLSIKConfig
from nrc_cli.methods.eye_in_hand import EyeInHand, EyeInHandConfig
from nrc_cli.methods.eye_in_hand_base import EYE_METRICS, EYE_PERTURB_METRICS, eye_memory
from nrc_cli.methods.feedback_error import (
    FEEDBACK_ERROR_METRICS,
    PAYLOAD_METRICS,
    FeedbackError,
    FeedbackErrorConfig,
    feedback_error_memory,
    feedback_error_metrics,
)
from nrc_cli.methods.ffn_base import FFN_METRICS, ffn_memory
from nrc_cli.methods.ffn_general import FFNGeneral, FFNGeneralConfig
from nrc_cli.methods.ffn_hybrid import FFNHybrid, FFNHybridConfig
from nrc_cli.methods.ffn_indirect import FFNIndirect, FFNIndirectConfig
from nrc_cli.methods.ffn_specialised import FFNSpecialised, FFNSpecialisedConfig
from nrc_cli.methods.pd_feedback import PDFeedback, PDFeedbackConfig
from nrc_cli.methods.reconstruct_ik import ReconstructIK, ReconstructIKConfig
from nrc_cli.methods.som_jacobian import SOM_METRICS, SOMJacobian, SOMJacobianConfig, som_memory
from nrc_cli.methods.tracking_base import TRACK_METRICS, tracking_check, tracking_memory
from nrc_cli.methods.visual_servo import VisualServo, VisualServoConfig
from nrc_cli.registry import MethodEntry, Registry


def _dof(plant_config) -> int:
    return len(plant_config.lengths) if plant_config.kind == "planar-arm" else 3


def _needs_closed_form(plant_config, method_config) -> str | None:
    """The method (or its measurements) needs closed-form IK of the arm."""
    if plant_config.kind == "planar-arm" and len(plant_config.lengths) != 2:
        return (
            f"plant: {method_config.kind} needs closed-form inverse kinematics, which a "
            f"{len(plant_config.lengths)}-link planar arm does not have (it is redundant for a 2-D target); "
            "use dls-ik, or 2 links"
        )
    return None


def _ffn_check(plant_config, method_config) -> str | None:
    """Closed-form IK for the measurements, and joint boxes with one value per joint."""
    if why := _needs_closed_form(plant_config, method_config):
        return why
    dof = _dof(plant_config)
    for name in ("joint_lower", "joint_upper", "sample_lower", "sample_upper"):
        value = getattr(method_config, name, None)
        if value is not None and len(value) != dof:
            return f"method.{name}: needs {dof} values, one per joint, got {len(value)}"
    return None


def _eye_check(plant_config, method_config) -> str | None:
    """A reach starts with the hand above the object, higher than the goal depth by
    start_depth: some such hand positions must be within the arm's reach."""
    if plant_config.sensor.kind != "hand-camera":
        return None
    cell = plant_config.build()
    objects = cell.targets(256, np.random.default_rng(0))
    lift = plant_config.sensor.goal_depth + np.array(method_config.start_depth)
    hands = np.concatenate([objects + np.array([0.0, 0.0, z]) for z in lift])
    if not np.asarray(cell.arm.reachable(hands)).any():
        return (
            "plant.workspace: the arm cannot reach above any object of this workspace at the start heights "
            f"(goal_depth + start_depth = {lift[0]:g}..{lift[1]:g} m): no reach could start; move the workspace "
            "within reach"
        )
    return None


#: A camera in the hand and a table of objects within comfortable reach below it.
EYE_IN_HAND_PLANT = {
    "sensor": {"kind": "hand-camera"},
    "workspace": {"kind": "box", "lo": [0.4, -0.3, 0.0], "hi": [0.7, 0.3, 0.05]},
}

#: The two fixed cameras and a block of targets in front of the robot, reachable elbow up.
SOM_PLANT = {"sensor": {"kind": "stereo"}, "workspace": {"kind": "box", "lo": [0.3, -0.4, 0.2], "hi": [0.8, 0.4, 0.8]}}

#: What the feed-forward controllers share in the registry: plants, measurements, budgets, checks.
FFN = {
    "plants": ("planar-arm", "arm3"),
    "metrics": FFN_METRICS,
    "perturb_metrics": PERTURB_METRICS,
    "default_trials": 500_000,
    "quick_trials": 4_000,
    "check": _ffn_check,
    "learns": True,
    "budget_unit": "plant calls",
    "memory": ffn_memory,
    "seeded": "targets, initial weights, training samples, sensor noise",
}
#: ... and the eye-in-hand controllers: arm3 with the hand camera, trials counted in reaches.
EYE = {
    "plants": ("arm3",),
    "sensors": ("hand-camera",),
    "example_plant": EYE_IN_HAND_PLANT,
    "metrics": EYE_METRICS,
    "perturb_metrics": EYE_PERTURB_METRICS,
    "default_trials": 100,
    "quick_trials": 8,
    "check": _eye_check,
    "budget_unit": "reaches",
    "memory": eye_memory,
    "seeded": "objects, start postures, pixel noise (and the learner's weights and exploration)",
}

#: ... and the dynamic controllers: arm3 with dynamics, trials counted in simulated seconds.
TRACK = {
    "plants": ("arm3-dynamics",),
    "sensors": ("direct",),
    "check": tracking_check,
    "quick_caps": {"window_s": 5, "test_s": 5},
    "budget_unit": "simulated seconds",
    "memory": tracking_memory,
    "seeded": "the point-to-point test moves (unless moves.seed is given); the other trajectories are fixed",
}

METHODS: Registry[MethodEntry] = Registry(
    "method",
    [
        MethodEntry(
            name="analytic-ik",
            config=AnalyticIKConfig,
            factory=AnalyticIK,
            plants=("planar-arm", "arm3"),
            summary="the perfect controller R: locate the target, closed-form IK on the factory model, move",
            reference="ch. 8.1, eq. 8.2; Craig 1989",
            metrics=(*POSITIONING_METRICS, "target_est_err_mean_mm"),
            check=_needs_closed_form,
            memory=ik_memory,
            seeded="targets, sensor noise",
        ),
        MethodEntry(
            name="dls-ik",
            config=DLSIKConfig,
            factory=DLSIK,
            plants=("planar-arm", "arm3"),
            summary="damped-least-squares (Levenberg-Marquardt) iterative IK with random restarts",
            reference="ch. 8 introduction (inverse kinematics), eq. 8.5; Wampler 1986, Nakamura & Hanafusa 1986",
            metrics=(*POSITIONING_METRICS, "iterations_mean", "iterations_max"),
            memory=ik_memory,
            seeded="targets, sensor noise, restart postures",
        ),
        MethodEntry(
            name="ffn-specialised",
            config=FFNSpecialisedConfig,
            factory=FFNSpecialised,
            summary="specialised learning: back-propagate x - x' through the plant Jacobian (analytic or measured)",
            reference="ch. 8.1.1 Approach 1, fig. 8.3, eqs. 8.5-8.6; Psaltis, Sideris & Yamamura 1988",
            **FFN,
        ),
        MethodEntry(
            name="ffn-general",
            config=FFNGeneralConfig,
            factory=FFNGeneral,
            summary="general learning: supervised on (x, theta) from postures theta the user chooses to sample",
            reference="ch. 8.1.1 Approach 1; Psaltis, Sideris & Yamamura 1988; Jordan & Rumelhart 1992",
            **{**FFN, "metrics": (*FFN_METRICS, "averaged_branches_err_mean_mm")},
        ),
        MethodEntry(
            name="ffn-indirect",
            config=FFNIndirectConfig,
            factory=FFNIndirect,
            summary="indirect learning: train N(x') towards theta = N(x); can collapse onto a point or a curve",
            reference="ch. 8.1.1 Approach 1, fig. 8.2; Psaltis, Sideris & Yamamura 1988",
            **{**FFN, "default_trials": 200_000},
        ),
        MethodEntry(
            name="ffn-hybrid",
            config=FFNHybridConfig,
            factory=FFNHybrid,
            summary="general learning first, then specialised, with a fresh optimiser warming up at the switch",
            reference="ch. 8.1.1 Approach 1; Psaltis, Sideris & Yamamura 1988",
            **FFN,
        ),
        MethodEntry(
            name="ffn-eye-in-hand",
            config=EyeInHandConfig,
            factory=EyeInHand,
            summary="eye-in-hand learner: teach ((x - R x', theta), delta_theta) from its own moves, online",
            reference="ch. 8.1.1 (six steps); van der Smagt & Kröse 1991",
            **{**EYE, "metrics": (*EYE_METRICS, "saturated_fraction")},
            learns=True,
        ),
        MethodEntry(
            name="visual-servo",
            config=VisualServoConfig,
            factory=VisualServo,
            summary="image-based visual servoing with the analytic interaction matrix (nominal models)",
            reference="Espiau, Chaumette & Rives 1992; Hutchinson, Hager & Corke 1996",
            **EYE,
        ),
        MethodEntry(
            name="reconstruct-ik",
            config=ReconstructIKConfig,
            factory=ReconstructIK,
            summary="reconstruct the object from the nominal hand-camera model, then closed-form IK",
            reference="ch. 8.1 (the traditional pipeline); Craig 1989",
            **EYE,
        ),
        MethodEntry(
            name="som-jacobian",
            config=SOMJacobianConfig,
            factory=SOMJacobian,
            plants=("arm3",),
            sensors=("stereo",),
            summary="3-D Kohonen lattice with a posture and a Jacobian per neuron, two-camera reaching",
            reference="ch. 8.1.1 Approach 2, eqs. 8.7-8.9, fig. 8.4; Ritter, Martinetz & Schulten 1989",
            metrics=SOM_METRICS,
            perturb_metrics=PERTURB_METRICS,
            default_trials=30_000,
            quick_trials=500,
            learns=True,
            example_plant=SOM_PLANT,
            memory=som_memory,
            seeded="targets, initial lattice, exploration, pixel noise",
        ),
        MethodEntry(
            name="feedback-error",
            config=FeedbackErrorConfig,
            factory=FeedbackError,
            summary="neurons over nonlinear subsystems of theta_d, trained online by the feedback torque (delta rule)",
            reference="ch. 8.2, figs. 8.5-8.7, table 8.1, eqs. 8.10-8.11; Kawato, Furukawa & Suzuki 1987",
            metrics=FEEDBACK_ERROR_METRICS,
            config_metrics=feedback_error_metrics,
            perturb_metrics=PAYLOAD_METRICS,
            default_trials=1200,
            quick_trials=20,
            learns=True,
            **{**TRACK, "memory": feedback_error_memory},
        ),
        MethodEntry(
            name="pd-feedback",
            config=PDFeedbackConfig,
            factory=PDFeedback,
            summary="the PD feedback loop of fig. 8.5 alone (the book's gains), no feedforward",
            reference="ch. 8.2, fig. 8.5; Kawato, Furukawa & Suzuki 1987",
            metrics=TRACK_METRICS,
            **TRACK,
        ),
        MethodEntry(
            name="computed-torque",
            config=ComputedTorqueConfig,
            factory=ComputedTorque,
            summary="computed-torque control with the exact model or one whose parameters are off",
            reference="ch. 8 introduction (dynamics); Craig 1989, ch. 10",
            metrics=TRACK_METRICS,
            **{**TRACK, "seeded": f"the signs of the model's errors; {TRACK['seeded']}"},
        ),
    ],
)

__all__ = ["METHODS", "Method"]
