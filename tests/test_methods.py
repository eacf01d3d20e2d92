"""The two baselines behave as documented."""

from __future__ import annotations

import numpy as np
import pytest

from nrc_cli import runner
from nrc_cli.spec import validate_spec


def run(method: dict, plant: dict, n: int = 400, seed: int = 3):
    spec = validate_spec(
        {"name": "m", "seed": seed, "plant": plant, "method": method, "evaluate": {"n_targets": n}}, "<t>"
    )
    return runner.run(spec)


BOX = {"kind": "box", "lo": [-1.2, -1.2], "hi": [1.2, 1.2]}


def test_analytic_ik_declines_unreachable_targets_and_hits_the_rest():
    r = run({"kind": "analytic-ik"}, {"kind": "planar-arm", "lengths": [0.6, 0.3], "workspace": BOX})
    m = r.metrics
    assert m["unreachable_targets"] > 50 and m["success_rate"] == 1.0 and m["pos_err_max_mm"] < 1e-6
    moved = ~np.isnan(r.arrays["reached"]).any(axis=1)
    assert moved.sum() == 400 - m["unreachable_targets"]


def test_analytic_ik_branch_choice():
    plant = {"kind": "arm3", "workspace": {"kind": "box", "lo": [0.3, -0.3, 0.3], "hi": [0.7, 0.3, 0.7]}}
    up = run({"kind": "analytic-ik", "branch": "elbow-up"}, plant).arrays["postures"]
    down = run({"kind": "analytic-ik", "branch": "elbow-down"}, plant).arrays["postures"]
    assert (up[:, 2] <= 0).all() and (down[:, 2] >= 0).all()


def test_analytic_ik_with_only_back_solutions_allowed_by_limits():
    plant = {
        "kind": "arm3",
        "lower": [-np.pi, np.pi / 2, -np.pi],
        "upper": [np.pi, np.pi, np.pi],
        "workspace": {"kind": "box", "lo": [0.3, -0.3, 0.6], "hi": [0.7, 0.3, 0.9]},
    }
    r = run({"kind": "analytic-ik"}, plant)
    assert r.metrics["success_rate"] == 1.0
    assert (r.arrays["postures"][:, 1] >= np.pi / 2 - 1e-12).all()  # reached over the top from behind


def test_dls_ik_converges_declines_unreachable_and_counts_iterations():
    r = run({"kind": "dls-ik"}, {"kind": "planar-arm", "lengths": [0.6, 0.3], "workspace": BOX})
    m = r.metrics
    assert m["success_rate"] >= 0.999 and m["pos_err_max_mm"] <= 1e-3
    assert m["unsolved_targets"] <= 0.001 * (400 - m["unreachable_targets"])
    assert 1 <= m["iterations_mean"] <= m["iterations_max"]
    assert r.history["converged_fraction"][-1] >= 0.99 * (400 - m["unreachable_targets"]) / 400


def test_dls_ik_respects_clipped_joint_limits():
    plant = {"kind": "arm3", "lower": [-1.0, 0.0, -2.5], "upper": [1.0, 1.2, 0.0]}
    r = run({"kind": "dls-ik", "start": "random"}, plant)
    q = r.arrays["postures"]
    q = q[~np.isnan(q).any(axis=1)]
    assert r.metrics["success_rate"] > 0.99
    assert (q >= [-1.0 - 1e-12, -1e-12, -2.5 - 1e-12]).all() and (q <= [1.0 + 1e-12, 1.2 + 1e-12, 1e-12]).all()


def test_noisy_stereo_error_is_the_triangulation_error():
    plant = {
        "kind": "arm3",
        "sensor": {"kind": "stereo", "noise_px": 1.0},
        "workspace": {"kind": "box", "lo": [0.3, -0.3, 0.3], "hi": [0.7, 0.3, 0.7]},
    }
    m = run({"kind": "analytic-ik"}, plant).metrics
    assert abs(m["pos_err_mean_mm"] - m["target_est_err_mean_mm"]) < 1e-9  # the error is the estimate's
    # and the triangulation error is linear in the pixel noise (small noise, same draws)
    twice = run({"kind": "analytic-ik"}, {**plant, "sensor": {"kind": "stereo", "noise_px": 2.0}}).metrics
    assert twice["pos_err_mean_mm"] == pytest.approx(2 * m["pos_err_mean_mm"], rel=0.01)
    assert (
        m["pos_err_mean_mm"]
        > 100 * run({"kind": "analytic-ik"}, {**plant, "sensor": {"kind": "stereo"}}).metrics["pos_err_mean_mm"]
    )
