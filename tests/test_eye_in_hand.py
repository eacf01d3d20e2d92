"""The eye-in-hand controllers: the camera's geometry, the learner's six steps, the baselines."""

from __future__ import annotations

import numpy as np
import pytest

from nrc_cli import runner
from nrc_cli.methods.reaching.eye_in_hand import EyeInHand
from nrc_cli.sensors.hand_camera import HandCameraConfig, base_rotation
from nrc_cli.spec import validate_spec

PLANT = {
    "kind": "arm3",
    "sensor": {"kind": "hand-camera"},
    "workspace": {"kind": "box", "lo": [0.4, -0.3, 0.0], "hi": [0.7, 0.3, 0.05]},
}


def run(method: dict, trials: int = 30, seed: int = 1, **extra):
    spec = validate_spec(
        {"name": "t", "seed": seed, "plant": PLANT, "method": method, "budget": {"trials": trials}, **extra}, "<t>"
    )
    r = runner.run(spec)
    assert r.status == "ok", r.error
    return r


def test_camera_sees_an_object_below_at_the_centre_and_its_size_gives_its_depth():
    cam = HandCameraConfig(kind="hand-camera").build(3)
    hand, obj = np.array([0.5, 0.1, 0.3]), np.array([0.5, 0.1, 0.1])
    s = cam.features(np.array([0.2, 0.0, 0.0]), hand, obj, np.random.default_rng(0))
    assert np.allclose(s[:2], cam.centre) and np.isclose(s[2], cam.goal_radius_px)
    assert np.allclose(cam.camera_coordinates(s), [0, 0, 0.2])
    above = cam.features(np.zeros(3), hand, obj + np.array([0, 0, 0.5]), np.random.default_rng(0))
    assert np.isnan(above).all()  # behind the camera: not seen


def test_the_image_rotation_undoes_a_base_turn():
    """x - R x' is the camera's displacement in the first frame: for a pure turn of the base
    about a point directly under the camera's axis, R x' equals x."""
    offset = np.array([0.03, -0.02, 0.15])  # the object in the first camera frame
    R1, R2 = base_rotation(0.3), base_rotation(0.3 + 0.2)
    world = R1.T @ offset  # object relative to the camera, in the world
    x2 = R2 @ world  # the same object seen after the base turned by 0.2 (camera not translated)
    assert np.allclose(EyeInHand.image_rotation(0.2) @ x2, offset)


def test_the_learner_gets_better_from_its_own_moves():
    r = run({"kind": "ffn-eye-in-hand"}, trials=40)
    steps = r.history["steps"]
    success = r.history["success"]
    assert success[20:].mean() >= 0.9 and steps[20:].mean() < steps[:5].mean()
    assert r.metrics["plant_calls"] == steps.sum()  # one plant call per step


def test_an_exact_model_reconstructs_in_one_move_and_the_servo_converges():
    rec = run({"kind": "reconstruct-ik"}, trials=20).metrics
    assert rec["success_rate"] == 1.0 and rec["steps_steady"] == 1.0 and rec["hand_err_p95_mm"] < 1e-6
    servo = run({"kind": "visual-servo", "gain": 0.5}, trials=20).metrics
    bolder = run({"kind": "visual-servo", "gain": 1.0}, trials=20).metrics
    assert servo["success_rate"] == 1.0
    # a gain of 0.5 halves the image error per step (ideally): from a start error of tens of pixels to
    # the 1 px tolerance takes several steps, more than the full gain needs
    assert servo["steps_steady"] > bolder["steps_steady"] > rec["steps_steady"]


def after_reaches(method: dict, n: int) -> int:
    """The plant calls the method's first n reaches make (the plant's clock, which wear runs on)."""
    return int(run(method, trials=n).metrics["plant_calls"])


def test_a_rolled_camera_defeats_the_servo_and_the_frozen_learner():
    def roll(at):
        return [{"kind": "hand-camera", "at": at, "roll_deg": 90}]

    servo_cfg, frozen_cfg = {"kind": "visual-servo"}, {"kind": "ffn-eye-in-hand", "freeze_at": 30}
    servo = run(servo_cfg, trials=45, perturb=roll(after_reaches(servo_cfg, 30))).metrics
    frozen = run(frozen_cfg, trials=45, perturb=roll(after_reaches(frozen_cfg, 30))).metrics
    assert servo["success_rate_50_after_perturb"] < 0.5 and frozen["success_rate_50_after_perturb"] < 0.5
    assert servo["success_rate_before_perturb"] > 0.8


def test_wear_due_in_the_middle_of_a_reach_is_met_there_and_the_next_reach_is_the_first_after():
    """The plant meets wear on its own clock, plant calls, even inside a reach."""
    from nrc_cli.seeding import streams

    cfg = {"kind": "ffn-eye-in-hand"}
    at = after_reaches(cfg, 10) + 1  # one plant call into reach 11
    spec = validate_spec(
        {
            "name": "t",
            "seed": 1,
            "plant": PLANT,
            "method": cfg,
            "budget": {"trials": 20},
            "perturb": [{"kind": "hand-camera", "at": at, "focal_scale": 0.9}],
        },
        "<t>",
    )
    cell = spec.plant.build(spec.perturb)
    method = EyeInHand(spec.method).fit(cell, streams(1).train, 20)
    [(clock, event)] = cell.happened
    assert clock == at and event.focal_scale == 0.9
    assert method.perturbed_at_ == 12  # reach 11 was made partly on the old camera


def test_eye_in_hand_methods_need_the_hand_camera_and_others_refuse_it():
    from nrc_cli.errors import SpecError

    with pytest.raises(SpecError, match="does not work with the 'direct' sensor"):
        validate_spec({"plant": {"kind": "arm3"}, "method": {"kind": "ffn-eye-in-hand"}}, "<t>")
    with pytest.raises(SpecError, match="does not work with the 'hand-camera' sensor"):
        validate_spec({"plant": PLANT, "method": {"kind": "analytic-ik"}}, "<t>")
