"""nrc's plants as Gymnasium environments: Gymnasium's own checker, seeded rollouts, wear in an
episode, and the spec's sentences for bad settings."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import nrc_cli.envs  # registers the nrc/ environments
from nrc_cli.errors import SpecError

ENV_IDS = list(nrc_cli.envs.ENVS)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_environment_passes_gymnasiums_checker_without_a_warning(env_id):
    env = gymnasium.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker warns where it would not fail: none of those either
        check_env(env.unwrapped)  # its render check too


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_environment_renders_its_live_state_and_an_episode_makes_a_gif(env_id, tmp_path):
    """render_mode="rgb_array": an (H, W, 3) uint8 frame of the plant as it is now (a frame
    differs as the state does), and an episode's frames make a GIF (pillow, as matplotlib has it)."""
    from PIL import Image

    env = gymnasium.make(env_id, render_mode="rgb_array")
    assert "rgb_array" in env.metadata["render_modes"] and env.render_mode == "rgb_array"
    env.reset(seed=3)
    env.action_space.seed(3)
    frames = [env.render()]
    for _ in range(4):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        frames.append(env.render())
        if terminated or truncated:
            break
    assert all(f.dtype == np.uint8 and f.ndim == 3 and f.shape[2] == 3 and f.shape == frames[0].shape for f in frames)
    assert any(not np.array_equal(frames[0], f) for f in frames[1:]) and frames[0].std() > 5
    gif = tmp_path / "episode.gif"
    rest = [Image.fromarray(f) for f in frames[1:]]
    Image.fromarray(frames[0]).save(gif, save_all=True, append_images=rest, duration=100, loop=0)
    assert Image.open(gif).n_frames == len(frames)
    plain = gymnasium.make(env_id)
    plain.reset(seed=3)
    assert plain.render() is None  # no render_mode, no frame
    with pytest.raises(SpecError, match="render_mode"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # Gymnasium's own warning of the unknown mode, before nrc refuses it
            gymnasium.make(env_id, render_mode="nonsense")


@pytest.mark.parametrize(("env_id", "limit"), [(k, v[1]) for k, v in nrc_cli.envs.ENVS.items()])
def test_the_episode_limit_is_registered_and_truncation_is_time_limits(env_id, limit):
    env = gymnasium.make(env_id)
    assert env.spec.max_episode_steps == limit and limit > 0
    short = gymnasium.make(env_id, max_episode_steps=2)
    short.reset(seed=0)
    short.action_space.seed(0)
    for _ in range(2):
        _, _, terminated, truncated, _ = short.step(short.action_space.sample())
        if terminated:
            break
    assert terminated or truncated
    with pytest.raises(SpecError, match="max_episode_steps"):
        gymnasium.make(env_id, max_steps=5)


@pytest.mark.parametrize(
    "env_id", ["nrc/PlanarReach-v0", "nrc/Arm3Reach-v0", "nrc/SoftArmReach-v0", "nrc/Arm3Track-v0"]
)
def test_observations_are_scaled_and_the_raw_values_are_in_info(env_id):
    """Pixels, metres, radians, bars and rad/s are observed scaled to within about [-1, 1]
    (documented per environment); the raw values are info["raw_observation"]."""
    env = gymnasium.make(env_id)
    obs, info = env.reset(seed=2)
    env.action_space.seed(2)
    for _ in range(10):
        raw = info["raw_observation"]
        assert obs.dtype == np.float32 and np.all(np.abs(obs) <= 1.0 + 1e-6), obs
        unwrapped = env.unwrapped
        if hasattr(unwrapped, "flags"):  # a reach: each raw value from its range to [-1, 1], flags as they are
            lo, hi = unwrapped.raw_low, unwrapped.raw_high
            back = np.where(unwrapped.flags, obs, lo + (obs + 1.0) * (hi - lo) / 2.0)
            assert np.allclose(back, raw, rtol=1e-5, atol=1e-4 * np.maximum(1.0, hi - lo))
            assert raw.max() > 2.0 or env_id == "nrc/PlanarReach-v0"  # the cameras' pixels, unscaled
        else:
            assert np.allclose(obs * unwrapped.scale, raw, rtol=1e-6, atol=1e-6)
        obs, _, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            break


def rollout(env_id: str, seed: int, steps: int = 25, **kw):
    env = gymnasium.make(env_id, **kw)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    trace = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        trace.append(np.append(obs, reward))
        if terminated or truncated:
            break
    return np.concatenate(trace), info


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_random_rollout_is_the_same_for_a_seed_and_another_for_another(env_id):
    a, _ = rollout(env_id, 4)
    b, _ = rollout(env_id, 4)
    c, _ = rollout(env_id, 5)
    assert np.array_equal(a, b)
    assert not (len(a) == len(c) and np.array_equal(a, c))


def test_reaching_ends_at_the_tolerance_and_the_reward_is_minus_the_distance():
    env = gymnasium.make("nrc/PlanarReach-v0", tolerance_mm=1e4)  # every pose is within 10 m
    env.reset(seed=1)
    _, reward, terminated, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert terminated and info["is_success"] and reward == pytest.approx(-info["distance_m"])
    env = gymnasium.make("nrc/Arm3Reach-v0", max_episode_steps=3)  # the limit is Gymnasium's TimeLimit
    env.reset(seed=1)
    for _ in range(3):
        _, _, terminated, truncated, _ = env.step(np.zeros(3, dtype=np.float32))
    assert truncated and not terminated


def test_the_plants_settings_are_the_spec_models_and_bad_ones_are_refused_in_its_words():
    env = gymnasium.make("nrc/Arm3Reach-v0", l2=0.6)
    assert env.unwrapped.config.l2 == 0.6
    with pytest.raises(SpecError, match=r"plant.l2"):
        gymnasium.make("nrc/Arm3Reach-v0", l2=-1)
    with pytest.raises(SpecError, match=r"plant.*extra|not a setting|unknown|plant.wings"):
        gymnasium.make("nrc/Arm3Reach-v0", wings=2)
    with pytest.raises(SpecError, match=r"max_torque: must be a finite number above 0"):
        gymnasium.make("nrc/Arm3Track-v0", max_torque=-5)
    with pytest.raises(SpecError, match=r"wear\[0\]: .*not modelled on soft-arm"):
        gymnasium.make("nrc/SoftArmReach-v0", wear=[{"kind": "link-length", "at": 3, "link": 2}])
    with pytest.raises(SpecError, match=r"wear\[0\]\.delta: unknown key 'delta'; valid: at, kind, link, scale"):
        gymnasium.make("nrc/Arm3Reach-v0", wear=[{"kind": "link-length", "delta": 0.1}])
    with pytest.raises(SpecError, match=r"wear\[1\]: unknown kind 'link-lenght' \(did you mean 'link-length'\?\)"):
        gymnasium.make("nrc/Arm3Reach-v0", wear=[{"kind": "link-length", "at": 5}, {"kind": "link-lenght"}])
    with pytest.raises(SpecError, match=r"plant.sensor: a reach sees .* not a 'hand-camera' one"):
        gymnasium.make("nrc/Arm3Reach-v0", sensor={"kind": "hand-camera"})


def test_wear_is_met_during_an_episode_on_the_plants_clock():
    """The forearm 20% longer from the 5th plant call: the same actions put the hand elsewhere
    from then on, and not before."""
    wear = [{"kind": "link-length", "at": 5, "link": 3, "scale": 1.2}]
    plain, _ = rollout("nrc/Arm3Reach-v0", 2, steps=10)
    worn, info = rollout("nrc/Arm3Reach-v0", 2, steps=10, wear=wear)
    size = gymnasium.make("nrc/Arm3Reach-v0").observation_space.shape[0] + 1
    first, later = slice(0, size * 3), slice(size * 7, None)
    assert np.array_equal(plain[first], worn[first]) and not np.array_equal(plain[later], worn[later])
    assert info["plant_calls"] == 11  # the start and ten steps


def test_the_soft_arm_meets_a_temperature_change_in_an_episode():
    env = gymnasium.make("nrc/SoftArmReach-v0", wear=[{"kind": "temperature", "at": 3, "delta_c": 10}])
    env.reset(seed=1)
    for _ in range(4):
        env.step(np.zeros(3, dtype=np.float32))
    assert env.unwrapped.plant.temperature == 10.0


def test_tracking_is_rewarded_by_minus_the_squared_error_and_a_flung_arm_ends_the_episode():
    env = gymnasium.make("nrc/Arm3Track-v0", seconds=0.5)
    env.reset(seed=1)
    _, reward, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
    assert reward == pytest.approx(-info["tracking_err_rad2"]) and not terminated
    steps = 1
    while not (terminated or truncated):
        _, _, terminated, truncated, _ = env.step(np.zeros(3, dtype=np.float32))
        steps += 1
    assert truncated and steps == 50  # 0.5 s at 10 ms a step
    bare = env.unwrapped  # stepped past the end without a reset, the pattern's table grows to where it is read
    for _ in range(200):
        raw = bare.step(np.zeros(3, dtype=np.float32))[4]["raw_observation"]
    q, v, _ = bare.pattern(np.array([bare.t]))
    assert np.array_equal(raw[6:], np.concatenate([q[0], v[0]]))
    assert len(bare.times) < 1000  # grown as far as it was read, a block at a time
    long = gymnasium.make("nrc/Arm3Track-v0", seconds=1e7).unwrapped  # a long episode costs nothing to make
    assert len(long.times) == 1


def test_the_car_ends_its_episode_at_an_intervention():
    env = gymnasium.make("nrc/RoadFollow-v0")
    env.reset(seed=1)
    terminated = False
    for _ in range(200):  # full lock to one side leaves the road within a few seconds
        _, _, terminated, truncated, info = env.step(np.ones(1, dtype=np.float32))
        if terminated or truncated:
            break
    assert terminated and info["intervention"]


def test_the_rooms_robot_pays_for_its_steps_and_a_wall_ends_the_episode():
    env = gymnasium.make("nrc/Rooms-v0")
    obs, info = env.reset(seed=1)
    n = env.unwrapped.rooms.cells
    assert set(np.unique(obs[:n])) <= {-1.0, 0.0, 1.0} and (obs[:n] != 0).any()  # the sonar saw something
    _, reward, _, _, info = env.step(0)  # one step up, into the room
    assert reward == -1.0 and not info["collided"] and info["scans"] == 2
    env.reset(seed=1)
    for _ in range(100):  # keep going down, back through the bottom wall: a collision
        _, reward, terminated, _, info = env.step(4)
        if terminated:
            break
    assert terminated and info["collided"] and reward == -10.0


@pytest.mark.parametrize(
    ("env_id", "settings"),
    [
        ("nrc/PlanarReach-v0", {}),
        ("nrc/PlanarReach-v0", {"tolerance_mm": 300.0}),  # episodes end and autoreset often
        ("nrc/Arm3Reach-v0", {"sensor": {"kind": "stereo", "noise_px": 0.5}}),  # each env's own noise
        ("nrc/Arm3Track-v0", {"seconds": 0.5}),  # the pattern ends (truncation) every 50 steps
        ("nrc/Arm3Track-v0", {"max_torque": 5000.0, "seconds": 0.5}),  # arms flung off (termination) too
    ],
)
def test_the_vector_form_observes_what_a_sync_vector_of_the_single_environment_does(env_id, settings):
    """make_vec(..., "vector_entry_point") batches the plant in numpy; for the same seeds its
    observations, rewards, terminations and truncations are SyncVectorEnv's of the single
    environment, through episodes that end, are truncated at the registered limit and reset."""
    n = 5
    vec = gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **settings)
    sync = gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="sync", **settings)
    assert type(vec.unwrapped).__name__ in ("ReachVectorEnv", "TrackVectorEnv")
    assert vec.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    assert vec.single_observation_space == sync.single_observation_space
    ov, _ = vec.reset(seed=7)
    os_, _ = sync.reset(seed=7)
    np.testing.assert_allclose(ov, os_, rtol=0, atol=1e-6)
    rng = np.random.default_rng(1)
    ended = 0
    for _ in range(230):  # past the 200-step limit
        a = rng.uniform(-1, 1, (n, *vec.single_action_space.shape)).astype(np.float32)
        (ov, rv, tv, uv, _), (os_, rs, ts, us, _) = vec.step(a), sync.step(a)
        np.testing.assert_allclose(ov, os_, rtol=0, atol=1e-6)  # float32 observations, a batched product's bits
        np.testing.assert_allclose(rv, rs, rtol=0, atol=1e-12)
        assert np.array_equal(tv, ts) and np.array_equal(uv, us)
        ended += int(tv.sum() + uv.sum())
    assert ended >= n


def test_the_vector_form_refuses_wear_and_a_dynamic_plant():
    with pytest.raises(SpecError, match="wear"):
        nrc_cli.envs.ReachVectorEnv("planar-arm", 4, wear=[{"kind": "link-length", "at": 10, "link": 1, "scale": 1.1}])
    with pytest.raises(SpecError, match="kinematic"):
        nrc_cli.envs.ReachVectorEnv("soft-arm", 4)
    with pytest.raises(SpecError, match="wear"):
        nrc_cli.envs.TrackVectorEnv(4, wear=[{"kind": "payload", "forearm_fraction": 0.2}])


@pytest.mark.parametrize("env_id", ["nrc/PlanarReach-v0", "nrc/Arm3Track-v0"])
def test_the_vector_form_refuses_actions_of_the_wrong_shape_or_not_finite(env_id):
    vec = gymnasium.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    shape = vec.action_space.shape
    with pytest.raises(ValueError, match=r"actions of shape \(9,\)"):
        vec.step(np.zeros(9))  # flat (or of the wrong size): a reshape would have taken some of these
    bad = np.zeros(shape)
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        vec.step(bad)
