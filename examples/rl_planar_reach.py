"""Reinforcement learning on nrc's planar arm: SAC or PPO (stable-baselines3) learns to reach.

    python -m venv .venv-rl && . .venv-rl/bin/activate
    pip install torch --index-url https://download.pytorch.org/whl/cpu   # a CPU build, ~200 MB, not CUDA's 5 GB
    pip install stable-baselines3 -e ".[gym]"
    python examples/rl_planar_reach.py [--algo sac] [--steps 50000] [--tolerance-mm 20]

The task is nrc/PlanarReach-v0 with a 20 mm tolerance (the environment's default, 1 mm, is a
controller's precision, not a first RL task); the episode limit is the registered 200 steps.
The discount is 0.9: the reward is minus the distance at every step and an episode ends when
the hand arrives, so a short horizon is what the task needs (measured at 50,000 SAC steps: 82%
success with 0.9, 62% with 0.95, 38% with the library's 0.99, which had 38% at 100,000 too;
PPO, 1,000,000 steps on 4 environments at 0.9: 64% in 158 s).
SAC trains on one environment, PPO on 4, in this process with one torch thread (torch's
default of one thread a core makes these small networks slower, not faster); then it reports
the success rate (reached within the tolerance before the limit) over 200 held-out episodes
with the deterministic policy, and the wall time. Not run by the tests: the README gives what
it measured.
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np

import nrc_cli.envs  # noqa: F401  (registers the nrc/ environments)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--algo", choices=("sac", "ppo"), default="sac")
    ap.add_argument("--steps", type=int, default=50_000)
    ap.add_argument("--tolerance-mm", type=float, default=20.0)
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--gamma", type=float, default=0.9, help="the discount (Stable-Baselines3's default is 0.99)")
    args = ap.parse_args()
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    kwargs = {"tolerance_mm": args.tolerance_mm}
    if args.algo == "sac":
        env = gymnasium.make("nrc/PlanarReach-v0", **kwargs)
        model = SAC("MlpPolicy", env, seed=args.seed, verbose=0, gamma=args.gamma)
    else:
        env = make_vec_env("nrc/PlanarReach-v0", n_envs=4, seed=args.seed, env_kwargs=kwargs)
        model = PPO("MlpPolicy", env, seed=args.seed, verbose=0, n_steps=512, batch_size=256, gamma=args.gamma)
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    train_s = time.perf_counter() - t0
    test = gymnasium.make("nrc/PlanarReach-v0", tolerance_mm=args.tolerance_mm)
    successes, lengths = 0, []
    for episode in range(args.episodes):
        obs, _ = test.reset(seed=10_000 + episode)
        steps, done = 0, False
        while not done:  # TimeLimit truncates at the registered 200 steps
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = test.step(action)
            steps, done = steps + 1, terminated or truncated
        successes += bool(info.get("is_success"))
        lengths.append(steps)
    print(
        f"{args.algo.upper()} on nrc/PlanarReach-v0 (tolerance {args.tolerance_mm:g} mm), "
        f"{args.steps:,} steps in {train_s:.0f} s: "
        f"success {successes}/{args.episodes} = {successes / args.episodes:.0%} of held-out episodes, "
        f"median {np.median(lengths):.0f} steps"
    )


if __name__ == "__main__":
    main()
