"""Speed of the rubber-muscle arm's quasi-static reach (section 8.2's closing remark), one core.

    python benchmarks/bench_soft_arm.py [--reaches 5000]

A reach is one command: each joint slides from where it was to the first angle inside its
friction band (the static muscle model, Gauss-Seidel over the joints). Timed for commands drawn
at random over the pressure range (large moves) and for a map's fine moves (small steps after
a gross move), without friction and with a 1- and a 4-degree loop. The reference simulation of
this kind did 35-55 us a reach in plain Python (20,000 map trials in about 5 s).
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

from nrc_cli.plants.soft_arm import SoftArmConfig  # noqa: E402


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
            plant.move(dp)
        rand_us = 1e6 * (time.perf_counter() - t0) / args.reaches
        small = big + rng.normal(0, 0.03, size=big.shape)  # a fine move of a few hundredths of a bar
        t0 = time.perf_counter()
        for dp, fine in zip(big, small, strict=True):
            plant.move(dp)
            plant.move(fine)
        trial_us = 1e6 * (time.perf_counter() - t0) / args.reaches
        table.add_row(f"{mu:g}", f"{plant.loop_width(2):.2f}", f"{rand_us:.0f}", f"{trial_us:.0f}", f"{1e6 / trial_us:,.0f}")
    Console().print(table)


if __name__ == "__main__":
    main()
