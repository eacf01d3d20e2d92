"""The Kohonen lattice with Jacobians: its parts, its learning, the pitfall and its remedy."""

from __future__ import annotations

import numpy as np
import pytest

from nrc_cli import runner
from nrc_cli.methods.reaching.som_jacobian import widrow_hoff
from nrc_cli.nets.som import JacobianLattice, exponential
from nrc_cli.spec import validate_spec

PLANT = {
    "kind": "arm3",
    "sensor": {"kind": "stereo"},
    "workspace": {"kind": "box", "lo": [0.4, -0.3, 0.3], "hi": [0.75, 0.3, 0.5]},
}


def run(method: dict, trials: int, seed: int = 1, status: str = "ok", **extra):
    spec = validate_spec(
        {
            "name": "t",
            "seed": seed,
            "plant": PLANT,
            "method": {"kind": "som-jacobian", **method},
            "budget": {"trials": trials},
            "evaluate": {"n_targets": 500},
            **extra,
        },
        "<t>",
    )
    r = runner.run(spec)
    assert r.status == status, r.error
    return r


def test_lattice_neighbourhood_winner_and_edges():
    lat = JacobianLattice(
        (2, 3, 2), np.arange(12 * 4, dtype=float).reshape(12, 4), np.zeros((12, 3)), np.zeros((12, 3, 4))
    )
    assert lat.winner(lat.w[5] + 0.1) == 5 and list(lat.winners(lat.w[[3, 7]])) == [3, 7]
    g = lat.neighbourhood(0, 1.0)
    assert g[0] == 1.0 and np.isclose(g[1], np.exp(-0.5)) and np.argmin(g) == 11
    assert lat.neighbourhood(4, 0).tolist() == [0, 0, 0, 0, 1] + [0] * 7
    assert len(lat.edges()) == 3 * 2 + 2 * 2 * 2 + 2 * 3 * 1  # (a-1) b c + a (b-1) c + a b (c-1)
    assert np.isclose(exponential(1.0, 0.01, 0.5), 0.1)


def test_widrow_hoff_update_recovers_a_linear_map_from_explored_moves():
    """eq. 8.9 with explored moves: A converges to the true inverse Jacobian."""
    rng = np.random.default_rng(0)
    B = rng.normal(size=(4, 3))  # the plant's true d x / d theta
    A = np.zeros((3, 4))
    for _ in range(300):
        d_theta = rng.normal(size=3) * 0.01 + A @ rng.normal(size=4) * 0.01
        A = widrow_hoff(A, d_theta, B @ d_theta)
    assert np.allclose(A @ B, np.eye(3), atol=1e-6)
    assert np.array_equal(widrow_hoff(A, np.ones(3), np.zeros(4)), A)  # the hand did not move: nothing learned
    # on a batch of maps (lock-step training) it is the same rule, map by map, to the last bit
    As, moves = rng.normal(size=(5, 3, 4)), rng.normal(size=(5, 3))
    seen = np.vstack([(B @ moves[:4].T).T, np.zeros(4)])  # the last hand did not move
    batch = widrow_hoff(As, moves, seen)
    assert all(np.array_equal(batch[i], widrow_hoff(As[i], moves[i], seen[i])) for i in range(5))
    # one step maps the move seen onto the move made exactly
    d_theta, A0 = rng.normal(size=3), rng.normal(size=(3, 4))
    assert np.allclose(widrow_hoff(A0, d_theta, B @ d_theta) @ (B @ d_theta), d_theta)


def test_the_map_learns_and_reports_its_limit():
    r = run({"shape": [4, 6, 2]}, 2000)
    m = r.metrics
    assert r.history["pos_err_pct_L"][-1] < 0.2 * r.history["pos_err_pct_L"][0]
    assert m["plant_calls"] == 4000 and 0 < m["lattice_limit_pct_L"] < m["pos_err_pct_L"] * 1.2
    assert m["extra_move_err_pct_L"] < m["pos_err_pct_L"]
    assert {"lattice_hand", "lattice_edges"} <= set(r.arrays)


def test_zero_jacobians_learn_nothing_without_exploration():
    # with A = 0 and no exploration theta* = theta_k: the neighbourhoods pull every posture to one
    book = run({"shape": [4, 6, 2], "explore": [0.0, 0.0]}, 1000, status="collapsed").metrics
    ours = run({"shape": [4, 6, 2]}, 1000).metrics
    assert book["rank_deficient_fraction"] == 1.0 and ours["rank_deficient_fraction"] == 0.0
    assert ours["pos_err_pct_L"] < 0.2 * book["pos_err_pct_L"]
    assert book["collapse_spread_ratio"] < 0.05 < ours["collapse_spread_ratio"]


def test_without_neighbourhood_units_stay_dead():
    m = run({"shape": [4, 6, 2], "neighbourhood": False}, 1000).metrics
    assert m["dead_unit_fraction"] > 0.2


def test_wear_is_met_on_the_plants_clock_two_plant_calls_a_trial():
    r = run(
        {"shape": [4, 6, 2], "eval_every": 50},
        2000,
        perturb=[{"kind": "link-length", "at": 3000, "link": 2, "scale": 1.05}],
    )
    m = r.metrics
    assert m["err_after_perturb_mm"] > m["err_before_perturb_mm"] and "recovered" in m
    # the curve's points just before and after the change are both at trial 1500 (3,000 plant calls)
    trials = list(r.history["trial"])
    assert trials.count(1500) == 3  # the regular point, and the two around the change


def test_wear_due_between_the_gross_and_the_fine_move_is_met_there():
    r = run({"shape": [4, 6, 2], "eval_every": 50}, 400, perturb=[{"kind": "link-length", "at": 301, "link": 2}])
    trials = list(r.history["trial"])
    assert "err_after_perturb_mm" in r.metrics
    assert any(t % 50 for t in trials)  # the point after the trial in which it was met (off the grid of 50)


@pytest.mark.parametrize("options", [{}, {"neighbour_offset": True, "anneal_trials": 200}])
def test_lock_step_training_ends_where_the_single_runs_do(options):
    from nrc_cli.methods.reaching.som_jacobian import SOMJacobianConfig, fit_lockstep
    from nrc_cli.plants import Arm3Config

    cfg = SOMJacobianConfig(kind="som-jacobian", shape=(3, 4, 2), **options)
    plant_cfg = Arm3Config(kind="arm3", sensor={"kind": "stereo", "noise_px": 0.5}, workspace=PLANT["workspace"])
    batch = fit_lockstep(cfg, [plant_cfg.build(), plant_cfg.build()], [np.random.default_rng(s) for s in (1, 2)], 300)
    from nrc_cli.methods.reaching.som_jacobian import SOMJacobian

    for seed, together in zip((1, 2), batch, strict=True):
        alone = SOMJacobian(cfg).fit(plant_cfg.build(), np.random.default_rng(seed), 300)
        for name in ("w", "theta", "A"):
            assert np.allclose(getattr(together.lattice_, name), getattr(alone.lattice_, name), atol=1e-12)
        assert np.array_equal(together.lattice_.wins, alone.lattice_.wins)
        assert together.plant_calls_ == alone.plant_calls_
