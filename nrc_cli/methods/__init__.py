"""Learning schemes and baselines, one readable file each. ``METHODS`` is the one list of
methods a spec can name; ``nrc list-methods`` prints it. What each method is (its config, the
plants it works on, its metrics and budget, ...) is declared on its class: see
:class:`~nrc_cli.methods.base.Method`. A method's module is imported when a spec first names it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from nrc_cli.registry import Registry

if TYPE_CHECKING:
    from nrc_cli.methods.base import Method

METHODS: Registry[type[Method]] = Registry(
    "method",
    {
        "analytic-ik": "reaching.analytic_ik:AnalyticIK",
        "dls-ik": "reaching.dls_ik:DLSIK",
        "ffn-specialised": "reaching.ffn_specialised:FFNSpecialised",
        "ffn-general": "reaching.ffn_general:FFNGeneral",
        "ffn-indirect": "reaching.ffn_indirect:FFNIndirect",
        "ffn-hybrid": "reaching.ffn_hybrid:FFNHybrid",
        "ffn-eye-in-hand": "reaching.eye_in_hand:EyeInHand",
        "visual-servo": "reaching.visual_servo:VisualServo",
        "reconstruct-ik": "reaching.reconstruct_ik:ReconstructIK",
        "som-jacobian": "reaching.som_jacobian:SOMJacobian",
        "feedback-error": "dynamics.feedback_error:FeedbackError",
        "pd-feedback": "dynamics.pd_feedback:PDFeedback",
        "computed-torque": "dynamics.computed_torque:ComputedTorque",
        "hopfield-map": "mobile.hopfield_map:HopfieldMap",
        "nearest-map": "mobile.baselines:NearestMap",
        "scan-only": "mobile.baselines:ScanOnly",
        "stored-map": "mobile.baselines:StoredMap",
        "path-planning": "mobile.path_planning:PathPlanning",
        "alvinn": "driving.alvinn:Alvinn",
        "road-follower": "driving.road_follower:RoadFollower",
        "pure-pursuit-oracle": "driving.oracle:PurePursuitOracle",
        "nominal-model": "reaching.nominal_model:NominalModel",
        "muscle-feedback-error": "dynamics.muscle_feedback_error:MuscleFeedbackError",
    },
    package=__name__,
)

__all__ = ["METHODS", "Method"]


def __getattr__(name: str):
    if name == "Method":
        from nrc_cli.methods.base import Method

        return Method
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), "Method"])
