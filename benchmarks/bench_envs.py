"""Steps a second of nrc's Gymnasium environments beside Gymnasium's Pendulum-v1 and MuJoCo's
Reacher-v5, in one run, alternated.

    pip install -e ".[bench]" && python benchmarks/bench_envs.py [--steps 3000] [--repeat 5]

Each environment is made with ``gymnasium.make`` (its wrappers included), reset with a seed and
stepped with actions drawn in advance (resetting where an episode ends); every round steps each
environment in turn. Targets (one core): ``PlanarReach`` and ``Arm3Reach`` at least 2x
Reacher-v5's steps a second, ``SoftArmReach`` at least 0.5x, ``Arm3Track`` within 1.5x of its
own physics (the integration steps of one control step, timed in the same rounds), ``Rooms``
and ``RoadFollow`` at least 1,000 steps a second; the arm environments' vector forms (16
batched, ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``) per environment
step beside them. Reacher-v5 comes from the benchmark's extra
(``gymnasium[mujoco]``), never nrc's runtime. Minimum and median of each, the ratio of minima.
"""

from __future__ import annotations

import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy is imported

import argparse  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import gymnasium  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402
from timing import MIN_ROUNDS, alternate_reported, min_median  # noqa: E402

import nrc_cli.envs  # noqa: E402, F401  (registers the nrc/ environments)

PEERS = ("Pendulum-v1", "Reacher-v5")
#: id -> (steps a round, the target as a ratio to Reacher-v5's steps a second or an absolute rate)
NRC = {
    "nrc/PlanarReach-v0": (1.0, ">= 2x Reacher-v5"),
    "nrc/Arm3Reach-v0": (1.0, ">= 2x Reacher-v5"),
    "nrc/SoftArmReach-v0": (1.0, ">= 0.5x Reacher-v5"),
    "nrc/Arm3Track-v0": (1.0, "<= 1.5x its physics"),
    "nrc/Rooms-v0": (0.2, ">= 1,000 steps/s"),
    "nrc/RoadFollow-v0": (0.2, ">= 1,000 steps/s"),
}


def stepper(env_id: str, steps: int, num_envs: int = 0):
    """A function that steps ``env_id`` ``steps`` times and returns the seconds it took: made
    with ``gymnasium.make`` and reset where an episode ends, or with ``num_envs`` its vector form
    (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``), which resets the
    environments that end itself."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if num_envs:
            env = gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
        else:
            env = gymnasium.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]

    def run() -> float:
        t0 = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if not num_envs and (terminated or truncated):
                env.reset()
        return time.perf_counter() - t0

    return run


#: The vector forms timed, and how many environments each batches.
VECTOR = {"nrc/PlanarReach-v0": 16, "nrc/Arm3Reach-v0": 16, "nrc/Arm3Track-v0": 16}


def physics(steps: int):
    """Arm3Track's physics alone: one control step's integration (the plant's ``act``) a step."""
    env = gymnasium.make("nrc/Arm3Track-v0").unwrapped
    env.reset(seed=0)
    x = tuple(float(v) for v in env.x)
    held = (1.0, 2.0, 0.5)

    def run() -> float:
        t0 = time.perf_counter()
        for _ in range(steps):
            env.plant.act(x, lambda i, *state: held, steps=env.substeps)
        return time.perf_counter() - t0

    return run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeat", type=int, default=MIN_ROUNDS)
    args = ap.parse_args()
    runs, counts = {}, {}
    for env_id in PEERS:
        try:
            runs[env_id], counts[env_id] = stepper(env_id, args.steps), args.steps
        except (gymnasium.error.Error, ImportError, ModuleNotFoundError) as exc:
            print(f"{env_id}: not available ({exc}); pip install -e '.[bench]'")
    for env_id, (share, _) in NRC.items():
        n = max(10, int(args.steps * share))
        runs[env_id], counts[env_id] = stepper(env_id, n), n
    runs["Arm3Track physics"], counts["Arm3Track physics"] = physics(args.steps), args.steps
    for env_id, n in VECTOR.items():
        name = f"{env_id} vector x{n}"
        calls = max(10, args.steps // n)
        runs[name], counts[name] = stepper(env_id, calls, num_envs=n), calls * n  # environment steps
    seconds = alternate_reported(runs, args.repeat)
    rate = {k: counts[k] / min(v) for k, v in seconds.items()}
    table = Table(title=f"steps a second through gymnasium.make, one core, {args.repeat} alternated rounds")
    for col in ("environment", "µs a step, min / median", "steps/s", "against", "target"):
        table.add_column(col, justify="left" if col in ("environment", "target") else "right")
    reacher = rate.get("Reacher-v5")
    for k, v in seconds.items():
        us = [1e6 * s / counts[k] for s in v]
        against = ""
        if k.startswith("nrc/Arm3Track-v0"):
            against = f"{rate['Arm3Track physics'] / rate[k]:.2f}x its physics"
        elif reacher and k != "Arm3Track physics":
            against = f"{rate[k] / reacher:.2f}x Reacher-v5"
        target = NRC.get(k, NRC.get(k.split(" vector")[0], (0, "")))[1]
        table.add_row(k, min_median(us, 1, 1), f"{rate[k]:,.0f}", against, target)
    Console(width=150).print(table)
    if reacher is None:
        print("Reacher-v5 needs MuJoCo: pip install -e '.[bench]'")


if __name__ == "__main__":
    main()
