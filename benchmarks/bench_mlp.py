"""nrc's MLP against scikit-learn's MLPRegressor on the same general-learning data.

    pip install -e ".[bench]" && python benchmarks/bench_mlp.py [--samples 50000] [--epochs 30]

Data: postures theta drawn in the joint box that covers the elbow-up inverse of the quarter-ring
region of the 2-link planar arm, x = fk(theta); the networks learn x -> theta. Both get the same
standardised inputs and outputs, the same architecture (two hidden layers of 64 tanh units,
linear outputs), Adam at the same learning rate, batch size and no weight penalty, and the same
epochs. Printed: training throughput (samples/s, median epoch) and the time each needs to bring
the held-out RMS joint error below a few levels, with the ratios sklearn / nrc (target: nrc at
least as fast per epoch and to each level, i.e. every ratio >= 1). The epochs alternate, nrc's
then scikit-learn's, so the two share the machine's busy moments.
"""

from __future__ import annotations

import os

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one core, before numpy is imported

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402
from timing import min_median, ratio  # noqa: E402

from nrc_cli.nets import MLP, Adam  # noqa: E402
from nrc_cli.plants import PlanarArm  # noqa: E402

LEVELS = (0.1, 0.03, 0.01)  # held-out RMS joint error, in standardised units of theta


def data(n: int, rng: np.random.Generator):
    arm = PlanarArm()
    theta = rng.uniform([0.45, -2.53], [2.84, -0.90], size=(n, 2))
    x = arm.fk(theta)
    return x, theta


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=50_000)
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--lr", type=float, default=1e-3)
    args = parser.parse_args()
    try:
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.neural_network import MLPRegressor
    except ImportError:
        raise SystemExit("scikit-learn is needed: pip install -e '.[bench]'") from None

    rng = np.random.default_rng(0)
    x, t = data(args.samples, rng)
    xv, tv = data(5_000, rng)
    mx, sx, mt, st = x.mean(0), x.std(0), t.mean(0), t.std(0)
    x, xv, t, tv = (x - mx) / sx, (xv - mx) / sx, (t - mt) / st, (tv - mt) / st

    def rmse(pred: np.ndarray) -> float:
        return float(np.sqrt(np.mean((pred - tv) ** 2)))

    net = MLP([2, 64, 64, 2], np.random.default_rng(1), hidden="tanh", output="linear")
    opt = Adam(net.params)
    order_rng = np.random.default_rng(2)
    sk = MLPRegressor(  # one partial_fit an epoch, the same settings
        hidden_layer_sizes=(64, 64),
        activation="tanh",
        solver="adam",
        alpha=0.0,
        batch_size=args.batch,
        learning_rate_init=args.lr,
        shuffle=True,
        random_state=1,
    )

    def nrc_epoch() -> None:
        order = order_rng.permutation(len(x))
        for i in range(0, len(x), args.batch):
            idx = order[i : i + args.batch]
            y, trace = net.forward(x[idx])
            grads, _ = net.backward(trace, (y - t[idx]) / len(idx))
            opt.step(grads, args.lr)

    # the epochs in turn, nrc's then scikit-learn's, so that a busy moment falls on both alike
    epochs: dict[str, list[float]] = {"nrc": [], "sklearn": []}
    curves: dict[str, list[tuple[float, float]]] = {"nrc": [], "sklearn": []}
    runs = {"nrc": (nrc_epoch, lambda: net(xv)), "sklearn": (lambda: sk.partial_fit(x, t), lambda: sk.predict(xv))}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for _ in range(args.epochs):
            for name, (epoch, predict) in runs.items():
                start = time.perf_counter()
                epoch()
                epochs[name].append(time.perf_counter() - start)
                curves[name].append((sum(epochs[name]), rmse(predict())))
    nrc_epochs, sk_epochs, nrc_curve, sk_curve = epochs["nrc"], epochs["sklearn"], curves["nrc"], curves["sklearn"]

    def reach(curve, level):
        return next((c for c, e in curve if e <= level), None)

    table = Table(
        title=f"MLP 2-64-64-2 tanh, Adam lr {args.lr}, batch {args.batch}, {args.samples:,} samples, "
        f"{args.epochs} epochs, one core"
    )
    for col in ("what", "nrc", "scikit-learn", "sklearn / nrc"):
        table.add_column(col, justify="right")
    table.add_row(
        "seconds an epoch (minimum / median)",
        min_median(nrc_epochs, 1, 3),
        min_median(sk_epochs, 1, 3),
        f"{ratio(sk_epochs, nrc_epochs):.2f} (minima)",
    )
    nrc_rate = args.samples / statistics.median(nrc_epochs)
    sk_rate = args.samples / statistics.median(sk_epochs)
    table.add_row("samples/s (median epoch)", f"{nrc_rate:,.0f}", f"{sk_rate:,.0f}", f"{nrc_rate / sk_rate:.2f}")
    table.add_row("final held-out RMS error", f"{nrc_curve[-1][1]:.4f}", f"{sk_curve[-1][1]:.4f}", "")
    for level in LEVELS:
        a, b = reach(nrc_curve, level), reach(sk_curve, level)
        faster = f"{b / a:.2f}" if a and b else "-"
        table.add_row(
            f"seconds to error <= {level}",
            f"{a:.2f}" if a else "not reached",
            f"{b:.2f}" if b else "not reached",
            faster,
        )
    Console().print(table)


if __name__ == "__main__":
    main()
