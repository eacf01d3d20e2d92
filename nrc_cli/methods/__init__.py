"""Learning schemes and baselines, one readable file each. ``METHODS`` is the one list of
methods a spec can name; ``nrc list-methods`` prints it."""

from __future__ import annotations

from nrc_cli.methods.analytic_ik import AnalyticIK, AnalyticIKConfig
from nrc_cli.methods.base import POSITIONING_METRICS, Method
from nrc_cli.methods.dls_ik import DLSIK, DLSIKConfig
from nrc_cli.registry import MethodEntry, Registry


def _needs_closed_form(plant_config) -> str | None:
    if plant_config.kind == "planar-arm" and len(plant_config.lengths) != 2:
        return (
            f"analytic-ik needs closed-form inverse kinematics, which a {len(plant_config.lengths)}-link "
            "planar arm does not have (it is redundant for a 2-D target); use dls-ik, or 2 links"
        )
    return None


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
        ),
        MethodEntry(
            name="dls-ik",
            config=DLSIKConfig,
            factory=DLSIK,
            plants=("planar-arm", "arm3"),
            summary="damped-least-squares (Levenberg-Marquardt) iterative IK with random restarts",
            reference="ch. 8 introduction (inverse kinematics), eq. 8.5; Wampler 1986, Nakamura & Hanafusa 1986",
            metrics=(*POSITIONING_METRICS, "iterations_mean", "iterations_max"),
        ),
    ],
)

__all__ = ["METHODS", "Method"]
