"""How good the time estimates are: every config of ``configs/`` run at its quick budget (and,
with ``--full``, at its own), its estimated time (``runner.work_needed``, what ``nrc run`` warns
with past 10 minutes and refuses past 30 days) beside the time the run took in this process.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_estimates.py [--full] [CONFIG ...]

An estimate is meant to be "about": within a few times of the truth, and on the high side (its
figures were measured with a margin). The ratio column is estimated / measured.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from nrc_cli import runner
from nrc_cli.spec import load

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="*", help="config names (default: every one of configs/)")
    parser.add_argument("--full", action="store_true", help="run at the configs' own budgets, not the quick ones")
    args = parser.parse_args()
    paths = [ROOT / "configs" / f"{c}.yaml" for c in args.configs] or sorted((ROOT / "configs").glob("*.yaml"))
    ratios = []
    print(f"{'config':40s} {'estimated':>10s} {'measured':>10s} {'ratio':>7s}  dominant term")
    for path in paths:
        [(_, spec)] = load(path)
        resolved = runner.resolve(spec, quick=not args.full)
        estimate, what = runner.work_needed(resolved)
        t0 = time.perf_counter()
        runner.run(resolved, quick=not args.full)
        measured = time.perf_counter() - t0
        ratio = estimate / max(measured, 1e-3)
        ratios.append(ratio)
        print(f"{path.stem:40s} {estimate:10.2f} {measured:10.2f} {ratio:7.2f}  {what}")
    print(
        f"\nratio estimated / measured over {len(ratios)} configs: median {statistics.median(ratios):.2f}, "
        f"min {min(ratios):.2f}, max {max(ratios):.2f}"
    )


if __name__ == "__main__":
    main()
