"""Speed of the topology-conserving map: som-jacobian trials per second, and its plain Kohonen
part (w updates only) against MiniSom on the same data.

    pip install -e ".[bench]" && python benchmarks/bench_som.py [--trials 30000] [--repeat 5] [--against DIR]

Targets: 30,000 trials of a 7 x 12 x 4 lattice in under 5 s on one core, and (``--against``
a checkout of an earlier commit, made with ``git worktree add``) against that commit's, each
in a child process, alternated; ``--seeds`` maps trained in lock-step (``fit_lockstep``)
against as many single runs, as a ratio. MiniSom has only 2-D lattices, so the Kohonen
comparison uses a 28 x 12 lattice (the same 336 neurons) for both, the same 4-D retinal
inputs, Gaussian neighbourhoods and one update per input, alternated with nrc's (target: nrc
>= 2x faster). Every comparison: minimum and median of ``--repeat`` rounds, ratio of minima.
"""

from __future__ import annotations

import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy is imported

import argparse  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402
from timing import MIN_ROUNDS, alternate_reported, min_median, ratio  # noqa: E402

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


def in_checkout(checkout: Path, trials: int, seed: int) -> float:
    """som_jacobian_seconds run by another checkout of nrc (its own nrc_cli and benchmarks), in a
    child process: the seconds it reports, not its start-up."""
    code = (
        f"import sys; sys.path[:0] = [{str(checkout)!r}, {str(checkout / 'benchmarks')!r}]\n"
        f"from bench_som import som_jacobian_seconds\nprint(som_jacobian_seconds({trials}, {seed}))"
    )
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=30_000)
    parser.add_argument("--repeat", type=int, default=MIN_ROUNDS)
    parser.add_argument("--seeds", type=int, default=10, help="maps trained in lock-step")
    parser.add_argument(
        "--against", type=Path, default=None, help="a checkout of another commit: its som-jacobian, alternated"
    )
    args = parser.parse_args()
    try:
        import minisom  # noqa: F401
    except ImportError:
        raise SystemExit("MiniSom is needed: pip install -e '.[bench]'") from None

    here = Path(__file__).resolve().parent.parent
    if args.against is not None:  # both in child processes, so that each pays the same
        runs = {
            "this checkout": lambda: in_checkout(here, args.trials, 0),
            str(args.against): lambda: in_checkout(args.against.resolve(), args.trials, 0),
        }
    else:
        runs = {"this checkout": lambda: som_jacobian_seconds(args.trials, 0)}
    full = alternate_reported(runs, args.repeat)
    cell = Arm3Config(kind="arm3", sensor={"kind": "stereo"}, workspace=WORKSPACE).build()
    rng = np.random.default_rng(0)
    data = cell.sensor.project(cell.targets(args.trials, rng))
    single = full["this checkout"]
    together = [lockstep_seconds(args.trials, args.seeds) for _ in range(min(args.repeat, 3))]  # no peer
    kohonen = alternate_reported(
        {
            "nrc": lambda: kohonen_nrc(data, (28, 12), np.random.default_rng(0)),
            "MiniSom": lambda: kohonen_minisom(data, (28, 12), 0),
        },
        args.repeat,
    )

    table = Table(title=f"topology-conserving map, one core: minimum / median of {args.repeat} rounds")
    for col in ("what", "seconds", "peer: seconds", "ratio of minima"):
        table.add_column(col, justify="right")
    table.add_row(
        f"som-jacobian 7x12x4, {args.trials:,} trials",
        min_median(single, 1) + f" ({args.trials / min(single):,.0f} trials/s)",
        "< 5 s" + ("  ok" if min(single) < 5 else "  MISSED"),
        "",
    )
    for name, seconds in full.items():
        if name != "this checkout":
            table.add_row(
                "  the same, alternated with another checkout", min_median(single, 1),
                f"{name}: {min_median(seconds, 1)}", f"{ratio(seconds, single):.2f}x faster",
            )  # fmt: skip
    table.add_row(
        f"{args.seeds} seeds in lock-step, {args.trials:,} trials each",
        min_median(together, 1),
        f"{args.seeds} single runs {args.seeds * min(single):.2f}",
        f"{args.seeds * min(single) / min(together):.2f}x faster",
    )
    table.add_row(
        f"Kohonen w-updates 28x12, {args.trials:,} inputs: nrc",
        min_median(kohonen["nrc"], 1),
        f"MiniSom {min_median(kohonen['MiniSom'], 1)}",
        f"{ratio(kohonen['MiniSom'], kohonen['nrc']):.2f}x faster",
    )
    Console(width=150).print(table)


if __name__ == "__main__":
    main()
