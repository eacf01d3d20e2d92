"""Speed of the rubber-muscle arm's quasi-static reach (section 8.2's closing remark), one core.

    python benchmarks/bench_soft_arm.py [--reaches 5000]

A reach is one command: each joint slides from where it was to the first angle inside its
friction band (the static muscle model, Gauss-Seidel over the joints). Timed for commands drawn
at random over the pressure range (large moves) and for a map's fine moves (small steps after
a gross move), without friction and with a 1- and a 4-degree loop. The reference simulation of
this kind did 35-55 us a reach in plain Python (20,000 map trials in about 5 s).

Then the dynamic mode: simulated seconds of the elbow in motion (1 ms steps) per second of
wall time, and a whole feedback-error learning run (configs/soft-arm-fel.yaml: 300 periods of
2 s at 100 Hz, and the PD loop alone as many).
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

from nrc_cli.plants.arms.soft_arm import SoftArmConfig  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reaches", type=int, default=5000)
    args = ap.parse_args()
    table = Table(title=f"soft-arm: microseconds per reach, {args.reaches:,} reaches, one core")
    for col in ("friction", "loop (deg)", "random commands", "gross + fine (map trial)", "map trials / s"):
        table.add_column(col)
    for mu in (0.0, 0.075, 0.3):
        plant = SoftArmConfig(kind="soft-arm", friction=mu).build()
        rng = np.random.default_rng(0)
        span = plant.command.upper * 0.45
        big = rng.uniform(-span, span, size=(args.reaches, 3))
        t0 = time.perf_counter()
        for dp in big:
            plant.act(dp)
        rand_us = 1e6 * (time.perf_counter() - t0) / args.reaches
        small = big + rng.normal(0, 0.03, size=big.shape)  # a fine move of a few hundredths of a bar
        t0 = time.perf_counter()
        for dp, fine in zip(big, small, strict=True):
            plant.act(dp)
            plant.act(fine)
        trial_us = 1e6 * (time.perf_counter() - t0) / args.reaches
        table.add_row(
            f"{mu:g}", f"{plant.loop_width(2):.2f}", f"{rand_us:.0f}", f"{trial_us:.0f}", f"{1e6 / trial_us:,.0f}"
        )
    Console().print(table)

    from nrc_cli.methods.dynamics.muscle_feedback_error import MuscleFeedbackError, MuscleFeedbackErrorConfig

    dyn = Table(title="soft-arm dynamic mode (the elbow, a 4-degree loop, 50 ms lag), one core")
    for col in ("what", "measured"):
        dyn.add_column(col)
    joint = SoftArmConfig(kind="soft-arm", friction=0.3).build().joint_in_motion()
    t0 = time.perf_counter()
    for i in range(2000):
        joint.act(0.8 * np.sin(2 * np.pi * i / 200), 0.01)
    dyn.add_row("simulated s per wall s (1 ms steps)", f"{20.0 / (time.perf_counter() - t0):,.0f}")
    plant = SoftArmConfig(kind="soft-arm", friction=0.3).build()
    t0 = time.perf_counter()
    fel = MuscleFeedbackError(MuscleFeedbackErrorConfig(kind="muscle-feedback-error")).fit(
        plant, np.random.default_rng(1), 300
    )
    fit_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    fel.evaluate(plant, np.random.default_rng(2), 1)
    dyn.add_row("feedback-error learning, 300 periods (600 s simulated)", f"{fit_s:.2f} s")
    dyn.add_row("the PD loop alone beside it (evaluate)", f"{time.perf_counter() - t0:.2f} s")
    Console().print(dyn)


if __name__ == "__main__":
    main()
