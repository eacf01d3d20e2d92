"""Kinematics throughput on one core: batch fk, jacobian and all-solution ik for arm3, and
dls-ik per solve with its success rate on 10,000 random reachable targets.

    python benchmarks/bench_kinematics.py [--n 1000000] [--repeat 7]

Targets (issue 2): fk >= 10 million poses/s, all-solution ik >= 2 million targets/s,
dls-ik >= 99.9% success on reachable targets. Medians of ``--repeat`` runs are quoted.
"""

from __future__ import annotations

import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy is imported

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from nrc_cli.methods.reaching.dls_ik import DLSIK, DLSIKConfig  # noqa: E402
from nrc_cli.plants import Arm3  # noqa: E402


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000, help="batch size for fk/jacobian/ik")
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--dls-targets", type=int, default=10_000)
    args = parser.parse_args()

    arm = Arm3()
    rng = np.random.default_rng(0)
    q = arm.sample_joints(args.n, rng)
    x = arm.fk(q)
    rows = []
    for name, fn, target in (
        ("fk", lambda: arm.fk(q), 10e6),
        ("jacobian", lambda: arm.jacobian(q), None),
        ("ik (all 4 solutions)", lambda: arm.ik(x), 2e6),
    ):
        rate = args.n / median_time(fn, args.repeat)
        rows.append(
            (
                name,
                f"{rate / 1e6:.1f} M/s",
                f">= {target / 1e6:.0f} M/s" if target else "-",
                "" if target is None else ("ok" if rate >= target else "MISSED"),
            )
        )

    targets = arm.sample_workspace(args.dls_targets, np.random.default_rng(1))
    solver = DLSIK(DLSIKConfig(kind="dls-ik"))
    solver.model_ = arm.copy()
    times, success = [], []
    for r in range(args.repeat):
        start = time.perf_counter()
        qs, converged, _, _ = solver.solve(targets, np.random.default_rng(r))
        times.append(time.perf_counter() - start)
        err = np.linalg.norm(arm.fk(qs[converged]) - targets[converged], axis=1)
        success.append(np.mean(converged) if np.all(err < 1e-6) else 0.0)
    us = 1e6 * statistics.median(times) / args.dls_targets
    rate = min(success)
    rows.append(("dls-ik", f"{us:.2f} us/solve", "-", ""))
    rows.append(("dls-ik success (worst run)", f"{100 * rate:.3f} %", ">= 99.9 %", "ok" if rate >= 0.999 else "MISSED"))

    table = Table(title=f"arm3 kinematics, one core, batch {args.n:,}, median of {args.repeat}")
    for col in ("what", "measured", "target", ""):
        table.add_column(col)
    for row in rows:
        table.add_row(*row)
    Console().print(table)


if __name__ == "__main__":
    main()
