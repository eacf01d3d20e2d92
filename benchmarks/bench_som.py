"""Speed of the topology-conserving map: som-jacobian trials per second, and its plain Kohonen
part (w updates only) against MiniSom on the same data.

    pip install -e ".[bench]" && python benchmarks/bench_som.py [--trials 30000] [--repeat 3]

Targets: 30,000 trials of a 7 x 12 x 4 lattice in under 5 s on one core; ``--seeds`` maps
trained in lock-step (``fit_lockstep``) against as many single runs, as a ratio. MiniSom has
only 2-D lattices, so the Kohonen comparison uses a 28 x 12 lattice (the same 336 neurons) for
both, the same 4-D retinal inputs, Gaussian neighbourhoods and one update per input; printed as
the ratio MiniSom time / nrc time from one run (> 1: nrc faster).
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

from nrc_cli.methods.reaching.som_jacobian import SOMJacobian, SOMJacobianConfig, fit_lockstep  # noqa: E402
from nrc_cli.nets.som import JacobianLattice, exponential  # noqa: E402
from nrc_cli.plants import Arm3Config  # noqa: E402

WORKSPACE = {"kind": "box", "lo": [0.4, -0.3, 0.3], "hi": [0.75, 0.3, 0.5]}


def som_jacobian_seconds(trials: int, seed: int) -> float:
    cell = Arm3Config(kind="arm3", sensor={"kind": "stereo"}, workspace=WORKSPACE).build()
    method = SOMJacobian(SOMJacobianConfig(kind="som-jacobian", eval_every=10**9))  # no learning curve
    start = time.perf_counter()
    method.fit(cell, np.random.default_rng(seed), trials)
    return time.perf_counter() - start


def lockstep_seconds(trials: int, seeds: int) -> float:
    cfg = Arm3Config(kind="arm3", sensor={"kind": "stereo"}, workspace=WORKSPACE)
    start = time.perf_counter()
    fit_lockstep(
        SOMJacobianConfig(kind="som-jacobian"),
        [cfg.build() for _ in range(seeds)],
        [np.random.default_rng(s) for s in range(seeds)],
        trials,
    )
    return time.perf_counter() - start


def kohonen_nrc(data: np.ndarray, shape: tuple[int, ...], rng: np.random.Generator) -> float:
    n = int(np.prod(shape))
    lat = JacobianLattice(
        shape, rng.uniform(data.min(0), data.max(0), size=(n, 4)), np.zeros((n, 1)), np.zeros((n, 1, 4))
    )
    start = time.perf_counter()
    for t, x in enumerate(data):
        frac = t / len(data)
        k = lat.winner(x)
        lat.learn_input(x, lat.neighbourhood(k, exponential(3.0, 0.1, frac)), exponential(1.0, 0.005, frac))
    return time.perf_counter() - start


def kohonen_minisom(data: np.ndarray, shape: tuple[int, int], seed: int) -> float:
    from minisom import MiniSom

    som = MiniSom(
        shape[0], shape[1], 4, sigma=3.0, learning_rate=1.0, neighborhood_function="gaussian", random_seed=seed
    )
    start = time.perf_counter()
    for t, x in enumerate(data):
        som.update(x, som.winner(x), t, len(data))
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=30_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=10, help="maps trained in lock-step")
    args = parser.parse_args()
    try:
        import minisom  # noqa: F401
    except ImportError:
        raise SystemExit("MiniSom is needed: pip install -e '.[bench]'") from None

    full = statistics.median(som_jacobian_seconds(args.trials, r) for r in range(args.repeat))
    cell = Arm3Config(kind="arm3", sensor={"kind": "stereo"}, workspace=WORKSPACE).build()
    rng = np.random.default_rng(0)
    data = cell.sensor.project(cell.targets(args.trials, rng))
    together = lockstep_seconds(args.trials, args.seeds)
    ours = statistics.median(kohonen_nrc(data, (28, 12), np.random.default_rng(r)) for r in range(args.repeat))
    theirs = statistics.median(kohonen_minisom(data, (28, 12), r) for r in range(args.repeat))

    table = Table(title=f"topology-conserving map, one core, median of {args.repeat}")
    for col in ("what", "measured", "target / peer", "ratio"):
        table.add_column(col, justify="right")
    table.add_row(
        f"som-jacobian 7x12x4, {args.trials:,} trials",
        f"{full:.2f} s ({args.trials / full:,.0f} trials/s)",
        "< 5 s" + ("  ok" if full < 5 else "  MISSED"),
        "",
    )
    table.add_row(
        f"{args.seeds} seeds in lock-step, {args.trials:,} trials each",
        f"{together:.2f} s",
        f"{args.seeds} single runs {args.seeds * full:.2f} s",
        f"{args.seeds * full / together:.2f}",
    )
    table.add_row(
        f"Kohonen w-updates 28x12, {args.trials:,} inputs: nrc",
        f"{ours:.2f} s",
        f"MiniSom {theirs:.2f} s",
        f"{theirs / ours:.2f}",
    )
    Console().print(table)


if __name__ == "__main__":
    main()
