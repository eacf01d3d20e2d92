"""The pneumatic rubber-muscle arm (section 8.2's closing remark; Hesselroth et al. 1994): the
static muscle model, hysteresis from the friction band, temperature drift, the nominal model."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from nrc_cli.cli import app
from nrc_cli.plants.arms.soft_arm import BAR, Muscles, SoftArmConfig, muscle_torque, settle, static_inverse

runner = CliRunner()


def arm(**kw):
    return SoftArmConfig(kind="soft-arm", **kw).build()


def test_the_braid_angle_gives_chou_and_hannafords_constants():
    m = Muscles()
    assert math.isclose(m.a, 3 / math.tan(math.radians(22)) ** 2) and round(m.a, 2) == 18.38
    assert round(m.b, 2) == 7.13
    # more pressure on the first muscle pulls the joint towards positive angles; its slope is a stiffness
    tau, slope = muscle_torque(m, 0.0, 1.0 * BAR)
    assert tau > 0 and slope < 0


def test_without_friction_the_same_command_gives_the_same_posture_whatever_came_before():
    p = arm()
    dp = np.array([0.5, -0.3, 0.8])
    p.act(np.array([-2.0, -2.0, -2.0]))
    from_below = p.act(dp)
    p.act(np.array([2.0, 2.0, 2.0]))
    from_above = p.act(dp)
    assert np.allclose(from_below, from_above, atol=1e-9)


def test_with_friction_the_posture_depends_on_the_way_it_came_and_the_loop_is_about_a_degree():
    p = arm(friction=0.075)
    dp = np.array([0.5, -0.3, 0.8])
    p.act(np.array([-2.0, -2.0, -2.0]))
    from_below = p.theta.copy() if p.act(dp) is not None else None
    p.act(np.array([2.0, 2.0, 2.0]))
    p.act(dp)
    gap = np.degrees(np.abs(p.theta - from_below))
    assert np.all(gap > 0.3) and np.all(gap < 3.0), gap
    assert 0.9 < p.loop_width(2) < 1.3  # the reference's 1.0-1.1 degrees at mu_f = 0.075
    assert 7.5 < arm(friction=0.6).loop_width(2) < 9.0


def test_a_command_inside_the_friction_band_does_not_move_the_arm():
    p = arm(friction=0.3)
    p.act(np.array([1.0, 0.0, 0.0]))
    before = p.theta.copy()
    p.act(np.array([0.99, 0.0, 0.0]))  # a hundredth of a bar back: well inside the band
    assert np.array_equal(p.theta, before)


def test_warming_drifts_the_arm_and_the_wear_is_met_on_the_plants_clock():
    spec = SoftArmConfig(kind="soft-arm")
    from nrc_cli.plants.arms.configs import TemperatureChange

    p = spec.build([TemperatureChange(kind="temperature", at=3, delta_c=10.0)])
    dp = np.array([0.4, 0.2, -0.5])
    cold = [p.act(dp) for _ in range(3)]
    warm = p.act(dp)
    assert p.happened and p.happened[0][0] == 3 and p.temperature == 10.0
    assert np.allclose(cold[0], cold[2]) and np.linalg.norm(warm - cold[0]) > 1e-3  # millimetres of drift
    assert math.isclose(p.muscles.eps0, 1 - 0.85 / 1.01)  # the reference's 0.150 -> 0.158
    assert math.isclose(p.muscles.k_el, 3.0 * 0.9)
    assert p.reset().temperature == 0.0 and not p.reset().happened


def test_the_nominal_model_is_exact_or_off_by_the_datasheet_error_and_never_has_friction():
    exact = arm(friction=0.3)
    assert exact.model.mu_f == 0.0 and exact.model.alpha0_deg == 22.0
    off = arm(nominal={"braid_deg": 0.5, "mass_scale": 1.1})
    assert off.model.alpha0_deg == 22.5 and math.isclose(off.model.masses[1], 0.66)
    # the exact model's inverse puts the frictionless arm where it was asked; the datasheet's misses
    theta = exact.theta_n + np.array([0.2, -0.3, 0.4])
    for plant, close in ((arm(), True), (off, False)):
        dp = static_inverse(plant.model, plant.arm, plant.theta_n, theta)
        rest = settle(plant.muscles, plant.arm, plant.theta_n, dp * BAR, np.zeros(3), plant.phi_max)
        miss = np.linalg.norm(plant.hand(rest) - plant.arm.fk(theta))
        assert (miss < 1e-9) if close else (miss > 1e-3), miss


def test_the_targets_are_seen_by_both_cameras_and_need_less_than_half_the_pressure_range():
    p = arm()
    rng = np.random.default_rng(0)
    x = p.targets(300, rng)
    assert np.all(p.sensor.in_view(x))
    sols, ok = p.arm.ik(x)
    need = []
    for s, o in zip(sols, ok, strict=True):
        cands = s[o]
        phi = np.angle(np.exp(1j * (cands - p.theta_n)))
        best = phi[np.argmin(np.max(np.abs(phi), axis=1))]
        need.append(np.max(np.abs(static_inverse(p.model, p.arm, p.theta_n, p.theta_n + best))))
    assert max(need) < 0.5 * p.command.upper[0]


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("plant: {kind: soft-arm, mean_bar: 4, max_bar: 4}", "mean_bar: 4 bar leaves no room"),
        ("plant: {kind: soft-arm, friction: -1}", "plant.friction"),
        ("plant: {kind: soft-arm, nominal: datasheet}", "plant.nominal"),
        ("plant: {kind: arm3}\nperturb: [{kind: temperature, at: 10}]", "needs the soft-arm plant"),
    ],
)
def test_bad_soft_arm_settings_are_one_line_naming_the_key(write, setting, message):
    spec = write(f"{setting}\nmethod: {{kind: analytic-ik}}\n")
    r = runner.invoke(app, ["validate", str(spec)])
    assert r.exit_code == 2 and message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_kinematic_wear_is_not_modelled_on_the_soft_arm():
    from nrc_cli.plants.arms.configs import JointOffset, LinkLengthChange

    plant = SoftArmConfig(kind="soft-arm")
    for wear in (LinkLengthChange(kind="link-length"), JointOffset(kind="joint-offset")):
        assert "not modelled on soft-arm (its wear and tear is temperature)" in wear.problem(plant)


def test_the_nominal_controller_is_camera_limited_with_an_exact_model_and_hysteresis_spoils_it():
    from nrc_cli.methods.reaching.nominal_model import NominalModel, NominalModelConfig

    def err(correction=False, **kw):
        plant = arm(**kw)
        method = NominalModel(NominalModelConfig(kind="nominal-model", correction=correction))
        return method.evaluate(plant, np.random.default_rng(1), 150).metrics

    exact = err()
    assert exact["pos_err_mean_mm"] < 1.5 and exact["loop_width_deg"] < 0.05  # the cameras' ~1 mm
    stuck = err(friction=0.3)
    assert stuck["pos_err_mean_mm"] > 10 * exact["pos_err_mean_mm"]
    corrected = err(correction=True, friction=0.3)
    assert corrected["correction_ratio"] > 3  # it always undershoots from one side, so a second look helps
    assert err(nominal={"braid_deg": 0.5})["pos_err_mean_mm"] > 3 * exact["pos_err_mean_mm"]


def test_the_map_learns_pressures_and_its_jacobians_survive_the_friction_dead_band():
    """som-jacobian on the soft arm: theta_k a pressure vector, A_k a 3 x 4 Jacobian from retina
    to pressures (Hesselroth et al. 1994); its held-out error falls well below the untrained
    map's; with a 4-degree loop the normalised eq. 8.9 keeps A finite where the plain one
    divides by a fine move that hardly moved the hand."""
    from nrc_cli.methods.reaching.som_jacobian import SOMJacobian, SOMJacobianConfig

    def run(trials, friction=0.0, eps=1.0, offset=True):
        plant = arm(friction=friction)
        cfg = SOMJacobianConfig(kind="som-jacobian", shape=(4, 6, 3), gamma=(0.5, 0.02), sigma=(2.0, 0.5),
                                gamma_out=(0.5, 0.08), sigma_out=(2.0, 0.5), explore=(0.5, 0.03),
                                theta_lower=[-1.5] * 3, theta_upper=[1.5] * 3, wh_eps_px=eps,
                                anneal_trials=max(1, trials), curve_targets=50,
                                neighbour_offset=offset)  # fmt: skip
        method = SOMJacobian(cfg).fit(plant, np.random.default_rng(2), trials)
        return method.evaluate(plant, np.random.default_rng(3), 100).metrics

    untrained, trained = run(0), run(3000)
    assert trained["pos_err_mean_mm"] < 0.25 * untrained["pos_err_mean_mm"], (trained, untrained)
    assert trained["extra_move_err_pct_L"] < trained["pos_err_pct_L"]  # the corrective move helps
    # the book's rule pulls each neighbour's pressures towards the winner's: a bias the offset removes
    assert run(3000, offset=False)["pos_err_mean_mm"] > 1.3 * trained["pos_err_mean_mm"]
    stuck = run(3000, friction=0.3)
    assert np.isfinite(stuck["pos_err_mean_mm"]) and stuck["pos_err_mean_mm"] < untrained["pos_err_mean_mm"]


def test_a_settle_that_never_comes_to_rest_says_so():
    from nrc_cli.errors import Diverged

    p = arm()
    with pytest.raises(Diverged, match="did not come to rest"):
        settle(p.muscles, p.arm, p.theta_n, np.array([1.0, -1.0, 2.0]) * BAR, np.zeros(3), p.phi_max, sweeps=1)


def test_the_joint_in_motion_comes_to_rest_where_the_static_model_says():
    """The dynamic mode without friction comes to rest where the elbow's static torque balance
    is zero (the other joints held); with friction it sticks inside the band; a swing from below
    and one from above stop apart at the same pressure: the loop's two branches."""
    j = arm().joint_in_motion()
    j.act(1.0, 6.0)  # hold 1 bar for 6 s: the motion dies out (damping ratio 0.1)
    assert abs(j.torque(j.phi, j.dp)) < 0.01 and abs(j.phi_dot) < 1e-3 and j.phi > 0.1  # within 0.4 mrad
    rough = arm(friction=0.3).joint_in_motion()
    rough.act(1.0, 4.0)
    assert rough.phi_dot == 0.0 and abs(rough.torque(rough.phi, rough.dp)) <= rough.muscles.band + 1e-9
    up = arm(friction=0.3).joint_in_motion()
    up.act(-1.0, 3.0)
    down = copy.deepcopy(up)
    up.act(0.0, 3.0)  # to 0 bar from below ...
    down.act(1.0, 3.0)
    down.act(0.0, 3.0)  # ... and from above
    assert down.phi - up.phi > np.radians(2.0)


def test_a_temperature_ramp_is_met_in_twenty_steps():
    from nrc_cli.plants.arms.configs import TemperatureChange

    plant = SoftArmConfig(kind="soft-arm").build([TemperatureChange(kind="temperature", at=10, delta_c=10.0, over=100)])
    assert len(plant.pending) == 20 and plant.pending[0].at == 10 and plant.pending[-1].at == 110
    temps = []
    for _ in range(120):
        plant.act(np.zeros(3))
        temps.append(plant.temperature)
    assert temps[5] == 0.0 and 0.0 < temps[60] < 10.0 and temps[-1] == pytest.approx(10.0)


def _fel(trials, **kw):
    from nrc_cli.methods.dynamics.muscle_feedback_error import MuscleFeedbackError, MuscleFeedbackErrorConfig

    plant_kw = kw.pop("plant", {"friction": 0.3})
    plant = arm(**plant_kw)
    method = MuscleFeedbackError(MuscleFeedbackErrorConfig(kind="muscle-feedback-error", **kw))
    return method.fit(plant, np.random.default_rng(1), trials).evaluate(plant, np.random.default_rng(2), 1)


def test_feedback_error_learning_takes_over_from_the_pd_loop_on_a_muscle_joint():
    """eq. 8.11 on the elbow with a 4-degree loop and a 50 ms lag: in 40 periods the learned
    feed-forward command does most of the work and tracks far better than the PD loop alone."""
    ev = _fel(40, window_periods=5)
    m = ev.metrics
    assert m["rms_err_deg"] < 0.3 * m["first_rms_err_deg"], m
    assert ev.history["rms_err_deg"][-1] < ev.history["rms_err_deg"][0]
    pd_alone = _fel(40, window_periods=5, learn=False).metrics  # the same joint, start and periods
    assert m["share"] < 0.25 and m["rms_err_deg"] < pd_alone["rms_err_deg"] / 3, (m, pd_alone)
    assert pd_alone["share"] == pytest.approx(1.0) and pd_alone["weight_norm_bar"] == 0.0


def test_the_pd_loop_alone_draws_nothing_so_a_run_of_its_own_is_the_learners_baseline():
    """``learn: false`` drives the joint as the learner's run does, without the features: on the
    same seed it is the PD loop the suite compares the learner with, whatever the features."""
    few = _fel(5, window_periods=3, learn=False, features=10).metrics
    many = _fel(5, window_periods=3, learn=False, features=300).metrics
    assert few["rms_err_deg"] == many["rms_err_deg"] and few["max_err_deg"] == many["max_err_deg"]


def test_with_no_budget_the_untrained_controller_is_measured():
    """No periods of learning: the report is the PD loop alone over the window, finite, the
    feedback doing all the work."""
    m = _fel(0, window_periods=3).metrics
    assert all(np.isfinite(v) for v in m.values()), m
    assert m["share"] == pytest.approx(1.0) and m["weight_norm_bar"] == 0.0


def test_feedback_error_learning_that_makes_tracking_worse_ends_diverged_saying_so():
    """Without friction and without rate feedback the learned command excites the joint's lightly
    damped mode: the error grows past twice its best period's (or past holding still), and the
    run ends diverged, saying so, its metrics kept (it ended ok before)."""
    ev = _fel(30, kd=0.0, eta=2.0, plant={"friction": 0.0})
    assert ev.metrics["rms_err_deg"] > ev.metrics["first_rms_err_deg"]
    assert ev.diverged and ("grew while learning" in ev.diverged or "unstable" in ev.diverged), ev.diverged


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("plant: {kind: soft-arm}\nmethod: {kind: muscle-feedback-error, offset: 0.8, amplitude: 0.5}",
         "reaches the joint's stops"),
        ("plant: {kind: soft-arm, dynamics: {joint: 1}}\nmethod: {kind: muscle-feedback-error}",
         "plant.dynamics.joint"),
        ("plant: {kind: soft-arm}\nmethod: {kind: muscle-feedback-error, period_s: 0.05}",
         "fewer than 10 control steps"),
    ],
)  # fmt: skip
def test_bad_muscle_settings_are_refused_in_one_line(write, setting, message):
    r = runner.invoke(app, ["validate", str(write(setting + "\n"))])
    assert r.exit_code == 2 and message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
