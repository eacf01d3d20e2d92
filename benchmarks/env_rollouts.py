"""Seeded rollouts of nrc's Gymnasium environments, saved and compared: whether a change kept
what the environments observe for a seed.

    python benchmarks/env_rollouts.py save before.npz     # in one checkout (or PYTHONPATH=...)
    python benchmarks/env_rollouts.py save after.npz      # in the other
    python benchmarks/env_rollouts.py compare before.npz after.npz

Every environment (and a reach with a noisy sensor) is reset with seeds 0, 1 and 2 and stepped
with the same drawn actions (300 steps; 60 for the rooms and the road), resetting where an
episode ends; the observations, ``info["raw_observation"]`` (or the observation, where there is
none) and the rewards are saved. ``compare`` prints the largest difference of each and exits 1
if any observation or reward differs by more than 1e-12.
"""

from __future__ import annotations

import argparse
import sys
import warnings

import gymnasium
import numpy as np

import nrc_cli.envs  # noqa: F401  (registers the nrc/ environments)

#: id -> the settings each is made with (the defaults, and a noisy sensor for the reaches)
SETTINGS = {
    "nrc/PlanarReach-v0": [{}, {"sensor": {"kind": "direct", "noise_m": 0.01}}],
    "nrc/Arm3Reach-v0": [{}, {"sensor": {"kind": "stereo", "noise_px": 0.5}}],
    "nrc/SoftArmReach-v0": [{}],
    "nrc/Arm3Track-v0": [{}],
    "nrc/Rooms-v0": [{}],
    "nrc/RoadFollow-v0": [{}],
}
TOLERANCE = 1e-12


def rollouts() -> dict[str, np.ndarray]:
    out = {}
    for env_id, variants in SETTINGS.items():
        for k, settings in enumerate(variants):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                env = gymnasium.make(env_id, **settings)
            env.action_space.seed(5)
            actions = [
                env.action_space.sample() for _ in range(60 if env_id in ("nrc/Rooms-v0", "nrc/RoadFollow-v0") else 300)
            ]
            for seed in range(3):
                obs, info = env.reset(seed=seed)
                observed, raw, rewards = [obs], [info.get("raw_observation", obs)], []
                for a in actions:
                    obs, r, terminated, truncated, info = env.step(a)
                    observed.append(obs)
                    raw.append(info.get("raw_observation", obs))
                    rewards.append(r)
                    if terminated or truncated:
                        obs, info = env.reset()
                        observed.append(obs)
                        raw.append(info.get("raw_observation", obs))
                key = f"{env_id} {k} seed {seed}"
                out[f"{key} obs"] = np.array(observed, dtype=float)
                out[f"{key} raw"] = np.array(raw, dtype=float)
                out[f"{key} reward"] = np.array(rewards, dtype=float)
    return out


def compare(a_path: str, b_path: str) -> int:
    a, b = np.load(a_path), np.load(b_path)
    worst = 0
    for key in a.files:
        if key not in b.files or a[key].shape != b[key].shape:
            print(f"{key}: not in both, or of another shape")
            worst = max(worst, 2)
            continue
        diff = float(np.abs(a[key] - b[key]).max()) if a[key].size else 0.0
        print(f"{key}: largest difference {diff:.3g}")
        if diff > TOLERANCE and not key.endswith(" raw"):
            worst = max(worst, 1)
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    sub.add_parser("save").add_argument("file")
    c = sub.add_parser("compare")
    c.add_argument("before")
    c.add_argument("after")
    args = ap.parse_args()
    if args.what == "save":
        np.savez(args.file, **rollouts())
        print(f"saved {args.file}")
    else:
        sys.exit(compare(args.before, args.after))


if __name__ == "__main__":
    main()
