"""Feedback-error learning and its baselines: the basis, the loop, learning, wear, divergence."""

from __future__ import annotations

import numpy as np
import pytest

from nrc_cli import runner
from nrc_cli.errors import SpecError
from nrc_cli.methods.dynamics.feedback_error import F_BOOK, G_BOOK, GENERAL_ONLY, FeedbackError, TableBasis
from nrc_cli.plants import Arm3, Arm3Dynamics, LinkInertia
from nrc_cli.plants.arms.arm3_dynamics import default_links, stepper
from nrc_cli.spec import validate_spec

from .newton_euler import rne_inverse_dynamics

PE = {
    "kind": "sinusoids",
    "amplitude": [[0.5, 0.3], [0.25, 0.15], [0.3, 0.2]],
    "omega": [[1.3, 2.9], [1.7, 3.4], [2.3, 3.9]],
    "phase": [[0.0, 0.7], [1.1, 0.2], [0.4, 1.9]],
}


def spec(method: dict, seconds: int, plant: dict | None = None, **extra):
    return validate_spec(
        {
            "name": "t",
            "seed": 1,
            "plant": {"kind": "arm3-dynamics", **(plant or {})},
            "method": method,
            "budget": {"trials": seconds},
            **extra,
        },
        "<t>",
    )


def general_arm(seed: int = 3) -> Arm3Dynamics:
    rng = np.random.default_rng(seed)
    links = []
    for m in (4.0, 3.0, 2.0):
        A = rng.normal(scale=0.1, size=(3, 3))
        links.append(LinkInertia(m, rng.uniform(-0.2, 0.2, 3), A @ A.T + 0.01 * np.eye(3), 0.2))
    return Arm3Dynamics(Arm3(0.4, 0.5, 0.4), links, payload=0.3)


def states(n: int, seed: int):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))


# -- the basis ---------------------------------------------------------------------------------------
def test_the_book_basis_times_the_true_weights_is_the_inverse_dynamics():
    """Table 8.1 (corrected) is exact for links with centres on their axes, payload included;
    checked against Newton-Euler, the independent derivation."""
    d = Arm3Dynamics(Arm3(0.4, 0.6, 0.45), default_links(0.4, 0.6, 0.45), payload=0.4)
    q, qd, qdd = states(500, 0)
    basis = TableBasis(general=False)
    tau = np.einsum("nkl,kl->nk", basis.features(q, qd, qdd), basis.true_weights(d.p))
    assert np.abs(tau - rne_inverse_dynamics(d, q, qd, qdd)).max() < 1e-9
    assert [len(r) for r in basis.rows] == [len(F_BOOK), len(G_BOOK), len(G_BOOK)] == [11, 15, 15]


def test_a_general_mass_distribution_needs_the_general_basis():
    d = general_arm()
    q, qd, qdd = states(500, 1)
    tau = rne_inverse_dynamics(d, q, qd, qdd)
    book, general = TableBasis(general=False), TableBasis(general=True)
    exact = np.einsum("nkl,kl->nk", general.features(q, qd, qdd), general.true_weights(d.p))
    short = np.einsum("nkl,kl->nk", book.features(q, qd, qdd), book.true_weights(d.p))
    assert np.abs(exact - tau).max() < 1e-9
    assert np.abs(short - tau).max() > 1e-2  # the book's terms miss the off-axis and product terms
    assert all(abs(getattr(d.p, name)) > 0 for name in GENERAL_ONLY)


def test_auto_picks_the_basis_the_arm_needs():
    sample = (np.zeros((4, 3)), np.zeros((4, 3)), np.zeros((4, 3)))
    m = FeedbackError(spec({"kind": "feedback-error"}, 1).method)
    plain = spec({"kind": "feedback-error"}, 1).plant.build()
    assert len(m._basis(plain, sample, np.random.default_rng(0)).rows[0]) == 11
    links = [
        {"m": 5, "r": [0, -0.25, 0], "I": [0.1, 0.01, 0.1]},
        {"m": 3, "r": [-0.25, 0.02, 0], "I": [0.001, 0.06, 0.06]},  # centre of mass off the x axis
        {"m": 2, "r": [-0.25, 0, 0], "I": [0.001, 0.04, 0.04]},
    ]
    offset = {"links": links}
    assert len(m._basis(spec({"kind": "feedback-error"}, 1, offset).plant.build(), sample, None).rows[0]) > 11


# -- the plant in the loop ----------------------------------------------------------------------------
def test_the_float_and_the_batched_steppers_agree():
    d = general_arm()
    x = (0.1, 0.5, -1.0, 0.3, -0.2, 0.4)
    tau = (1.0, 15.0, 3.0)
    for integrator in ("semi-implicit", "rk4"):
        one = stepper(d.p, 1e-3, integrator)(*x, *tau)
        many = stepper(d.p, 1e-3, integrator, np.sin, np.cos)(
            *(np.full(5, v) for v in x), *(np.full(5, t) for t in tau)
        )
        assert np.allclose(np.array(many)[:, 3], one, rtol=0, atol=1e-14)


@pytest.mark.parametrize(("integrator", "order"), [("semi-implicit", 1), ("rk4", 4)])
def test_the_integrators_converge_at_their_order(integrator, order):
    """Halving dt divides the error after 1 s of free swing (against RK4 at a tenth of the
    step) by about 2^order."""
    d = general_arm()
    x0 = (0.3, 0.4, -1.0, 0.5, -0.3, 0.8)

    def after_1s(integrator: str, dt: float) -> np.ndarray:
        step, x = stepper(d.p, dt, integrator), x0
        for _ in range(round(1.0 / dt)):
            x = step(*x, 0.0, 5.0, 1.0)
        return np.array(x)

    truth = after_1s("rk4", 1e-4)
    coarse, fine = (np.abs(after_1s(integrator, dt) - truth).max() for dt in (4e-3, 2e-3))
    assert 0.7 * 2**order < coarse / fine < 1.4 * 2**order


def test_computed_torque_with_the_exact_model_beats_pd_by_far():
    pd = runner.run(spec({"kind": "pd-feedback", "window_s": 5, "test_s": 3}, 0))
    ct = runner.run(spec({"kind": "computed-torque", "window_s": 5, "test_s": 3}, 0))
    off = runner.run(spec({"kind": "computed-torque", "window_s": 5, "test_s": 3, "model_error": 0.2}, 0))
    for k in (1, 2, 3):
        assert ct.metrics[f"rms_err_j{k}_mrad"] < 0.05 * pd.metrics[f"rms_err_j{k}_mrad"]
        assert off.metrics[f"rms_err_j{k}_mrad"] > 3 * ct.metrics[f"rms_err_j{k}_mrad"]
    assert pd.metrics["share_max"] == 1.0


# -- learning --------------------------------------------------------------------------------------
def test_learning_takes_the_work_from_the_feedback_loop():
    result = runner.run(spec({"kind": "feedback-error", "window_s": 5, "test_s": 3}, 40))
    assert result.status == "ok", result.error
    h = result.history
    assert h["share_j2"][-5:].mean() < 0.3 * h["share_j2"][:5].mean()
    assert result.metrics["share_max"] < 0.1


def test_whitened_learning_on_an_exciting_pattern_finds_the_true_weights():
    """A short, honest version of the suite's claim: two sinusoids per joint, decorrelated
    subsystems, 120 simulated s: the weights that matter come out near the true ones."""
    method = {"kind": "feedback-error", "trajectory": PE, "scale": "whiten", "window_s": 10, "test_s": 5}
    result = runner.run(spec(method, 120))
    assert result.status == "ok", result.error
    assert result.metrics["weight_err_median_pct"] < 5
    assert result.metrics["fast_share_max"] < 0.05


def test_a_payload_is_grabbed_when_its_second_comes():
    extra = {"perturb": [{"kind": "payload", "at": 20, "forearm_fraction": 0.2}]}
    result = runner.run(spec({"kind": "feedback-error", "window_s": 5, "test_s": 3}, 40, **extra))
    assert result.status == "ok", result.error
    assert {"payload_share_peak", "payload_recover_s", "payload_recovered"} <= set(result.metrics)
    h = result.history
    assert h["share_j2"][20:23].mean() > h["share_j2"][17:20].mean()  # the grab shows in the share


def test_too_large_a_rate_is_reported_as_diverged_with_the_rate():
    result = runner.run(spec({"kind": "feedback-error", "lr": 50.0, "window_s": 5, "test_s": 3}, 20))
    assert result.status == "diverged"
    assert "lr = 50" in result.error and result.metrics == {}
    expected = runner.run(spec({"kind": "feedback-error", "lr": 50.0, "window_s": 5}, 20, expect_status="diverged"))
    assert expected.passed


def test_the_same_seed_gives_the_same_weights():
    method = {"kind": "feedback-error", "basis": "random-features", "features": 40, "lr": 0.02, "window_s": 2}
    s = spec({**method, "test_s": 2}, 4)
    a, b = runner.run(s), runner.run(s)
    assert a.metrics == b.metrics and np.array_equal(a.history["share_j1"], b.history["share_j1"])


# -- bad input -------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"method": {"kind": "feedback-error", "kv_rule": True}}, "K_v rule needs point-to-point"),
        ({"method": {"kind": "feedback-error"}, "plant": {"kind": "arm3"}}, "does not work on plant"),
        (
            {
                "perturb": [{"kind": "payload", "at": 1, "mass": 0.1}],
                "plant": {"kind": "arm3"},
                "method": {"kind": "analytic-ik"},
            },
            "needs a plant with dynamics",
        ),
        ({"perturb": [{"kind": "payload", "at": 1}]}, "exactly one of mass"),
        ({"perturb": [{"kind": "link-length", "at": 1}]}, "not modelled on arm3-dynamics"),
        ({"plant": {"kind": "arm3-dynamics", "links": [{"m": 1, "r": [0, 0, 0], "I": [1, 0.1, 0.1]}] * 3}}, "triangle"),
        (
            {
                "method": {
                    "kind": "feedback-error",
                    "trajectory": {"kind": "sinusoids", "amplitude": [[1]], "omega": [[1]]},
                }
            },
            "three rows",
        ),
    ],
)
def test_bad_specs_are_refused_in_one_sentence(data, message):
    base = {"name": "t", "plant": {"kind": "arm3-dynamics"}, "method": {"kind": "feedback-error"}}
    with pytest.raises(SpecError) as err:
        validate_spec({**base, **data}, "<t>")
    assert message in str(err.value)


def test_arms_in_lockstep_learn_as_they_would_alone():
    specs = [spec({"kind": "feedback-error", "window_s": 5}, 8, {"payload": kg}) for kg in (0.0, 0.8)]
    together = FeedbackError(specs[0].method).fit_lockstep([s.plant.build() for s in specs], 8)
    for s, res in zip(specs, together, strict=True):
        alone = FeedbackError(s.method).fit(s.plant.build(), np.random.default_rng(0), 8).online_
        assert res["diverged"] == 0.0
        assert all(abs(res[k] - alone[k]) <= 1e-9 * abs(alone[k]) for k in alone)


def test_the_kv_rule_on_point_to_point_trajectories():
    """The book's rule (K_v only near the objective point) on via points and a trapezoid: the
    arm still arrives; without damping on the way, joint 1 (no gravity, so the damping is what
    its loop has) follows worse than with K_v throughout, and better than with no K_v at all."""
    via = {
        "kind": "via-points",
        "points": [[0, 0.6, -1.2], [0.8, 0.9, -0.9], [-0.5, 0.4, -1.5]],
        "durations": [1.5, 1.5],
    }
    trap = {"kind": "trapezoid"}
    common = {"kind": "pd-feedback", "trajectory": via, "fast": trap, "moves": via, "window_s": 4, "test_s": 4}
    rule = runner.run(spec({**common, "kv_rule": True}, 0))
    always = runner.run(spec(common, 0))
    never = runner.run(spec({**common, "kv": [0.0, 0.0, 0.0]}, 0))
    assert rule.status == always.status == never.status == "ok", rule.error
    assert rule.metrics["rms_err_j1_mrad"] > always.metrics["rms_err_j1_mrad"]
    assert rule.metrics["fast_rms_err_j1_mrad"] > 1.5 * always.metrics["fast_rms_err_j1_mrad"]
    # ... and the damping it keeps near the objective point is worth having: better than none
    assert rule.metrics["fast_rms_err_j1_mrad"] < never.metrics["fast_rms_err_j1_mrad"]


def test_lockstep_arms_that_diverge_are_let_go_and_reported():
    calm, wild = (spec({"kind": "feedback-error", "window_s": 5, "lr": lr}, 8) for lr in (0.3, 60.0))
    batch = [wild.plant.build() for _ in range(2)]
    assert [r["diverged"] for r in FeedbackError(wild.method).fit_lockstep(batch, 8)] == [1.0, 1.0]
    assert [p.seconds for p in batch] == [8, 8]  # every arm's own clock counted the seconds
    assert FeedbackError(calm.method).fit_lockstep([calm.plant.build()], 8)[0]["diverged"] == 0.0


def test_the_dynamic_plant_steps_counts_its_seconds_and_meets_its_wear_on_its_own_clock():
    from nrc_cli.plants.arms.arm3_dynamics import DynamicBatch
    from nrc_cli.plants.arms.configs import PayloadChange

    cell = spec({"kind": "pd-feedback"}, 3).plant.build([PayloadChange(kind="payload", at=2, mass=1.0)])
    x0 = (0.0, 0.6, -1.2, 0.0, 0.0, 0.0)
    hold = cell.dyn.gravity(np.array(x0[:3])).tolist()  # the torque that holds the start posture

    def law(i, q1, q2, q3, v1, v2, v3):
        return tuple(hold)

    x = cell.act(x0, law)
    assert cell.seconds == 1 and np.allclose(x, x0, atol=1e-9)  # gravity compensated: it stays
    x = cell.act(cell.act(x, law), law)  # the payload comes at second 2: it sags in the third
    assert cell.seconds == 3 and [c for c, _ in cell.happened] == [2]
    assert x[2] < x0[2] - 1e-3 or x[1] < x0[1] - 1e-3
    with pytest.raises(ValueError, match="no wear"):
        DynamicBatch([spec({"kind": "pd-feedback"}, 3).plant.build([PayloadChange(kind="payload", at=2, mass=1.0)])])


def test_a_second_acted_on_in_pieces_is_the_second_acted_on_at_once_and_meets_its_wear():
    """``act(x, torque, steps=n)``, for a controller faster than a second (an environment's):
    the pieces of a second give the state the whole second gives, the second is counted when it
    completes, and wear due at a second is met as that second starts, changing the dynamics."""
    from nrc_cli.plants.arms.configs import PayloadChange

    x0 = (0.0, 0.6, -1.2, 0.3, -0.2, 0.1)

    def law(i, q1, q2, q3, v1, v2, v3):
        return (1.0 - 0.001 * i, 20.0, 5.0)

    whole, pieces = (spec({"kind": "pd-feedback"}, 3).plant.build() for _ in range(2))
    a = whole.act(x0, law)
    b = pieces.act(x0, law, steps=300)
    assert pieces.seconds == 0 and pieces.into_second == 300
    b = pieces.act(b, law, steps=700)
    assert b == a and pieces.seconds == whole.seconds == 1 and pieces.into_second == 0
    worn = spec({"kind": "pd-feedback"}, 3).plant.build([PayloadChange(kind="payload", at=1, mass=2.0)])
    c = worn.act(worn.act(x0, law, steps=1000), law, steps=10)  # the payload is met as second 1 starts
    assert [clock for clock, _ in worn.happened] == [1]
    d = whole.act(a, law, steps=10)  # the same ten steps without it
    assert c[:3] != d[:3]
