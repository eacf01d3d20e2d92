"""Speed of arm3's dynamics and of feedback-error learning at 1 ms steps.

    pip install -e ".[bench]" && python benchmarks/bench_dynamics.py [--minutes 20] [--arms 1000]

Targets (one core): the learning loop of one arm at >= 20x real time (20 simulated minutes in
under 60 s) with the default integrator; many arms in lock-step (``fit_lockstep``, for sweeps)
at >= 500 arm-seconds per second; and batched inverse-dynamics evaluations per second against
Robotics Toolbox for Python's ``rne`` on the same arm, printed as the ratio from one run
(> 1: nrc faster).
"""

from __future__ import annotations

import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy is imported

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402
from timing import MIN_ROUNDS, alternate, min_median, ratio  # noqa: E402

from nrc_cli.methods.dynamics.feedback_error import FeedbackError, FeedbackErrorConfig  # noqa: E402
from nrc_cli.plants import Arm3DynamicsConfig  # noqa: E402
from nrc_cli.testing import toolbox_model  # noqa: E402


def learning_loop(seconds: int, integrator: str) -> float:
    """Wall seconds of ``seconds`` simulated seconds of online learning, one arm."""
    cell = Arm3DynamicsConfig(kind="arm3-dynamics", integrator=integrator).build()
    method = FeedbackError(FeedbackErrorConfig(kind="feedback-error"))
    start = time.perf_counter()
    method.fit(cell, np.random.default_rng(0), seconds)
    return time.perf_counter() - start


def lockstep(arms: int, seconds: int) -> float:
    """Wall seconds of ``seconds`` simulated seconds of learning on ``arms`` arms at once, their
    payloads spread over 0-1 kg."""
    cells = [Arm3DynamicsConfig(kind="arm3-dynamics", payload=kg).build() for kg in np.linspace(0, 1, arms)]
    start = time.perf_counter()
    FeedbackError(FeedbackErrorConfig(kind="feedback-error")).fit_lockstep(cells, seconds)
    return time.perf_counter() - start


def inverse_dynamics_seconds(n: int, rounds: int) -> dict[str, list[float]]:
    """Seconds of a batch of n evaluations: nrc's closed form and, alternated with it, the
    Toolbox's rne (absent if it is not installed)."""
    dyn = Arm3DynamicsConfig(kind="arm3-dynamics").build().dyn
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, (n, 3)), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    runs = {"nrc": lambda: dyn.inverse_dynamics(q, qd, qdd)}
    try:
        robot = toolbox_model(dyn)
    except ImportError:
        return alternate(runs, rounds)
    assert (
        np.abs(robot.rne(q[:100], qd[:100], qdd[:100]) - dyn.inverse_dynamics(q[:100], qd[:100], qdd[:100])).max()
        < 1e-9
    )
    runs["rne"] = lambda: robot.rne(q, qd, qdd)
    return alternate(runs, rounds)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=20.0, help="simulated minutes of the single-arm loop")
    ap.add_argument("--arms", type=int, default=1000, help="arms in lock-step")
    ap.add_argument("--n", type=int, default=1_000_000, help="batch of inverse-dynamics evaluations")
    ap.add_argument("--repeat", type=int, default=MIN_ROUNDS, help="rounds of the inverse-dynamics comparison")
    args = ap.parse_args()
    seconds = round(60 * args.minutes)
    table = Table(title="arm3 dynamics and feedback-error learning, one core, dt = 1 ms")
    for col in ("what", "measured", "target"):
        table.add_column(col)
    wall = learning_loop(seconds, "semi-implicit")
    table.add_row(
        f"learning loop, semi-implicit (default), {args.minutes:g} min",
        f"{wall:.1f} s wall = {seconds / wall:.1f}x real time",
        ">= 20x (20 min in < 60 s)",
    )
    wall = learning_loop(60, "rk4")
    table.add_row("learning loop, rk4, 60 s", f"{60 / wall:.1f}x real time", "")
    wall = lockstep(args.arms, 5)
    table.add_row(f"{args.arms} arms in lock-step, 5 s", f"{args.arms * 5 / wall:,.0f} arm-s per s", ">= 500")
    seconds = inverse_dynamics_seconds(args.n, args.repeat)
    ours = seconds["nrc"]
    table.add_row(
        f"inverse dynamics, batch of {args.n:,}",
        f"{args.n / min(ours) / 1e6:.2f} M evals/s ({min_median(ours)} ms, min / median of {args.repeat})",
        "",
    )
    if "rne" not in seconds:
        table.add_row("Robotics Toolbox rne", "not installed (pip install -e '.\\[bench]')", "")
    else:
        peer = seconds["rne"]
        table.add_row(
            "Robotics Toolbox rne, same batch, alternated",
            f"{args.n / min(peer) / 1e6:.2f} M evals/s ({min_median(peer)} ms); nrc {ratio(peer, ours):.1f}x faster",
            "",
        )
    Console(width=150).print(table)


if __name__ == "__main__":
    main()
