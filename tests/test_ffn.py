"""The feed-forward controllers at small budgets: each learns, fails or recovers as documented."""

from __future__ import annotations

import numpy as np
import pytest

from nrc_cli import runner
from nrc_cli.methods.reaching.ffn_specialised import measured_jacobian
from nrc_cli.plants import PlanarArmConfig
from nrc_cli.spec import validate_spec

RING = {"kind": "planar-arm", "workspace": {"kind": "ring"}}


def run(method: dict, trials: int, plant: dict = RING, seed: int = 1, status: str = "ok", **extra):
    spec = validate_spec(
        {
            "name": "t",
            "seed": seed,
            "plant": plant,
            "method": method,
            "budget": {"trials": trials},
            "evaluate": {"n_targets": 1000},
            **extra,
        },
        "<t>",
    )
    result = runner.run(spec)
    assert result.status == status, result.error
    return result


def test_specialised_learning_reduces_the_error_and_counts_plant_calls():
    r = run({"kind": "ffn-specialised", "hidden": [32, 32]}, 60_000)
    curve = r.history["pos_err_mean_mm"]
    assert r.metrics["plant_calls"] == 60_000 == r.history["plant_calls"][-1]
    assert curve[-1] < 0.05 * curve[0] and r.metrics["pos_err_mean_mm"] < 40
    assert r.metrics["elbow_up_fraction"] == 1.0  # the tanh output box holds the branch


def test_finite_difference_jacobian_costs_dof_extra_calls_and_matches_the_analytic_one():
    cell = PlanarArmConfig(kind="planar-arm").build()
    theta = cell.arm.sample_joints(50, np.random.default_rng(0))
    x = cell.act(theta)
    J = measured_jacobian(cell, np.random.default_rng(1), theta, x, 1e-6)
    assert cell.moves == 50 * 3
    assert np.abs(J - cell.arm.jacobian(theta)).max() < 1e-5
    r = run({"kind": "ffn-specialised", "jacobian": "finite-difference", "hidden": [16]}, 9_000)
    assert r.metrics["plant_calls"] == 9_000  # 3 calls per sample, exactly used up


def test_indirect_learning_collapses_from_a_near_constant_start_only():
    healthy = run({"kind": "ffn-indirect", "hidden": [32, 32]}, 30_000)
    collapsed = run({"kind": "ffn-indirect", "hidden": [32, 32], "init_gain": 0.01}, 30_000, status="collapsed")
    assert collapsed.metrics["collapse_spread_ratio"] < 0.1 < 0.5 < healthy.metrics["collapse_spread_ratio"]
    assert "collapse_spread_ratio" in collapsed.error and collapsed.metrics  # reported, metrics kept
    assert collapsed.metrics["pos_err_mean_mm"] > 5 * healthy.metrics["pos_err_mean_mm"]


def test_general_learning_over_both_branches_averages_them_into_a_straight_arm():
    r = run(
        {
            "kind": "ffn-general",
            "hidden": [32, 32],
            "branch": "free",
            "sample_lower": [-1.3, -2.55],
            "sample_upper": [2.85, 2.55],
        },
        30_000,
    )
    m = r.metrics
    assert m["elbow_bend_ratio"] < 0.3
    assert 0.6 < m["pos_err_mean_mm"] / m["averaged_branches_err_mean_mm"] < 1.4


def test_hybrid_switches_after_its_general_share():
    spec = validate_spec(
        {
            "name": "t",
            "seed": 1,
            "plant": RING,
            "budget": {"trials": 10_000},
            "method": {"kind": "ffn-hybrid", "hidden": [16], "general_share": 0.3},
        },
        "<t>",
    )
    from nrc_cli.methods import METHODS

    method = METHODS.get("ffn-hybrid")(spec.method)
    cell = spec.plant.build()
    method.fit(cell, np.random.default_rng(0), 10_000)
    assert method.switch_ == 3_000 and cell.moves == 10_000


def test_wear_is_applied_on_time_and_recovery_is_measured():
    r = run(
        {"kind": "ffn-specialised", "hidden": [32, 32], "eval_every": 250, "average": 0.0},
        30_000,
        perturb=[{"kind": "link-length", "at": 20_000, "link": 2, "scale": 1.4}],
    )
    m = r.metrics
    assert m["err_after_perturb_mm"] > m["err_before_perturb_mm"] + 50  # a 20 cm longer forearm
    assert {"recovered", "recover_plant_calls"} <= set(m)
    i = list(r.history["plant_calls"]).index(20_000)  # the points just before and after the change
    assert r.history["pos_err_mean_mm"][i + 1] > r.history["pos_err_mean_mm"][i] + 50


def test_the_analytic_baseline_meets_all_wear_before_it_is_measured():
    spec = {"kind": "analytic-ik"}
    wear = [{"kind": "link-length", "at": 10**9, "link": 2, "scale": 1.05}]
    m = run(spec, 0, perturb=wear).metrics
    assert np.isclose(m["pos_err_mean_mm"], 25.0)  # the hand slides 5% of 0.5 m along the forearm


def test_joint_offset_and_camera_move_change_the_real_plant():
    from nrc_cli.plants import Arm3Config
    from nrc_cli.plants.arms.configs import CameraMove, JointOffset

    cell = Arm3Config(kind="arm3", sensor={"kind": "stereo"}).build(
        [
            JointOffset(kind="joint-offset", at=5, joint=1, offset=0.1),
            CameraMove(kind="camera", at=5, camera="left", rotate_deg=(10.0, 0.0, 0.0)),
        ]
    )
    q = np.array([[0.2, 0.3, -0.6]])
    before = cell.hand(q)
    u_before = cell.sensor.project(before)
    cell.act(np.zeros((5, 3)))
    assert cell.due()
    cell.apply_due()
    assert not cell.due() and len(cell.happened) == 2
    assert np.allclose(cell.hand(q), cell.arm.fk(q + np.array([0.1, 0, 0])))
    assert not np.allclose(cell.sensor.project(before)[:, :2], u_before[:, :2])  # left camera rolled
    assert np.allclose(cell.sensor.project(before)[:, 2:], u_before[:, 2:])  # right camera did not


def test_an_absurd_learning_rate_is_reported_as_diverged():
    spec = validate_spec(
        {
            "name": "t",
            "seed": 1,
            "plant": RING,
            "budget": {"trials": 5_000},
            "method": {
                "kind": "ffn-general",
                "output": "linear",
                "lr": 1e4,
                "lr_final": 1e4,
                "warmup": 0,
                "optimizer": "sgd",
            },
        },
        "<t>",
    )
    r = runner.run(spec)
    assert r.status == "diverged" and "lower method.lr" in r.error


@pytest.mark.parametrize(
    "bad",
    [
        {"kind": "link-length", "link": 3},
        {"kind": "camera"},
    ],
)
def test_perturbations_are_checked_against_the_plant(bad):
    from nrc_cli.errors import SpecError

    with pytest.raises(SpecError, match="perturb"):
        validate_spec({"plant": RING, "method": {"kind": "ffn-specialised"}, "perturb": [bad]}, "<t>")


def test_damped_inverse_through_the_plant_is_a_joint_correction():
    """With no damping the error sent back is -J^-1 eps: for a small posture error it is the
    posture error itself (the move that would correct it)."""
    from nrc_cli.methods.reaching.ffn_specialised import error_through_plant

    cell = PlanarArmConfig(kind="planar-arm").build()
    theta = np.array([[0.4, -1.2], [1.0, -2.0]])
    d = np.array([[1e-4, -2e-4], [-3e-4, 1e-4]])
    eps = cell.arm.fk(theta + d) - cell.arm.fk(theta)
    J = cell.arm.jacobian(theta)
    back = error_through_plant(J, eps, "damped-inverse", damping=1e-9)
    assert np.allclose(-back, d, rtol=1e-3)
    assert np.allclose(error_through_plant(J, eps, "transpose", 0.0), -np.einsum("nij,ni->nj", J, eps))


def test_joint_boxes_must_have_one_value_per_joint():
    from nrc_cli.errors import SpecError

    with pytest.raises(SpecError, match=r"method\.sample_lower: needs 2 values, one per joint, got 3"):
        validate_spec(
            {"plant": RING, "method": {"kind": "ffn-general", "sample_lower": [0, 0, 0], "sample_upper": [1, 1, 1]}},
            "<t>",
        )
