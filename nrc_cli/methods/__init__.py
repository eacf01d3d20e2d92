"""Learning schemes and baselines, one readable file each. ``METHODS`` is the one list of
methods a spec can name; ``nrc list-methods`` prints it. What each method is (its config, the
plants it works on, its metrics and budget, ...) is declared on its class: see
:class:`~nrc_cli.methods.base.Method`."""

from __future__ import annotations

import sys

from nrc_cli.lazy import Listing
from nrc_cli.methods.base import Method
from nrc_cli.methods.driving.alvinn import Alvinn
from nrc_cli.methods.driving.oracle import PurePursuitOracle
from nrc_cli.methods.driving.road_follower import RoadFollower
from nrc_cli.methods.dynamics.computed_torque import ComputedTorque
from nrc_cli.methods.dynamics.feedback_error import FeedbackError
from nrc_cli.methods.dynamics.muscle_feedback_error import MuscleFeedbackError
from nrc_cli.methods.dynamics.pd_feedback import PDFeedback
from nrc_cli.methods.mobile.baselines import NearestMap, ScanOnly, StoredMap
from nrc_cli.methods.mobile.hopfield_map import HopfieldMap
from nrc_cli.methods.mobile.path_planning import PathPlanning
from nrc_cli.methods.reaching.analytic_ik import AnalyticIK
from nrc_cli.methods.reaching.dls_ik import DLSIK
from nrc_cli.methods.reaching.eye_in_hand import EyeInHand
from nrc_cli.methods.reaching.ffn_general import FFNGeneral
from nrc_cli.methods.reaching.ffn_hybrid import FFNHybrid
from nrc_cli.methods.reaching.ffn_indirect import FFNIndirect
from nrc_cli.methods.reaching.ffn_specialised import FFNSpecialised
from nrc_cli.methods.reaching.nominal_model import NominalModel
from nrc_cli.methods.reaching.reconstruct_ik import ReconstructIK
from nrc_cli.methods.reaching.som_jacobian import SOMJacobian
from nrc_cli.methods.reaching.visual_servo import VisualServo
from nrc_cli.registry import Registry

METHODS: Registry[type[Method]] = Registry(
    "method",
    [
        AnalyticIK,
        DLSIK,
        FFNSpecialised,
        FFNGeneral,
        FFNIndirect,
        FFNHybrid,
        EyeInHand,
        VisualServo,
        ReconstructIK,
        SOMJacobian,
        FeedbackError,
        PDFeedback,
        ComputedTorque,
        HopfieldMap,
        NearestMap,
        ScanOnly,
        StoredMap,
        PathPlanning,
        Alvinn,
        RoadFollower,
        PurePursuitOracle,
        NominalModel,
        MuscleFeedbackError,
    ],
)

__all__ = ["METHODS", "Method"]

# nrc_cli.methods() lists them (the Python API's nrc.methods(); see nrc_cli.lazy.Listing)
sys.modules[__name__].__class__ = Listing
