"""Speed of the room-map recall and of the planners (section 8.3.1), in one run, as ratios.

    python benchmarks/bench_hopfield.py [--rooms 5] [--scans 30]

Targets (one core): a synchronous recall of a 1,024-unit network in <= 1 ms per scan and an
asynchronous one in <= 5 ms, printed with the ratio to the book's 2.5 hours on an IBM AT; the
synchronous recall within 1.5x of its floor, a plain loop of the same number of products
``sign(W s + b)`` per scan (alternated with it over ``--repeat`` rounds: minimum and median of
each, the ratio of the minima); the dense network and the nearest-map matcher beside them; and
each planner's time per problem on the true rooms (the distance transform, A*, the potential
field, a 5,000-trial annealing).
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
from timing import alternate  # noqa: E402

from nrc_cli.methods.mobile.base import BOOK_RECALL_S  # noqa: E402
from nrc_cli.nets.hopfield import DenseHopfield, Hopfield  # noqa: E402
from nrc_cli.planning import PLANNERS  # noqa: E402
from nrc_cli.planning.grid import grid_optimum  # noqa: E402
from nrc_cli.plants.mobile.rooms import RoomsConfig  # noqa: E402


def median_ms(fn, args_list) -> float:
    times = []
    for args in args_list:
        t0 = time.perf_counter()
        fn(*args)
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rooms", type=int, default=5)
    ap.add_argument("--scans", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    plant = RoomsConfig(kind="rooms", count=args.rooms).build(rng=np.random.default_rng(1))
    rng = np.random.default_rng(2)
    maps = np.stack([plant.stored_map(k, rng) for k in range(args.rooms)])
    scans = [plant.scan(int(rng.integers(args.rooms)), plant.layout.entry_pose, rng) for _ in range(args.scans)]
    cues = [(x, x != 0) for x in scans]
    t0 = time.perf_counter()
    net = Hopfield(maps, "pseudo-inverse")
    build_ms = 1e3 * (time.perf_counter() - t0)
    dense = DenseHopfield(maps, 0.1)
    for x, obs in cues[:3]:  # warm up BLAS
        net.recall_sync(net.start(x, obs), obs)
    sync = median_ms(lambda x, o: net.recall_sync(net.start(x, o), o), cues)
    iterations = [net.recall_sync(net.start(x, o), o).iterations for x, o in cues]

    def recall_all() -> None:
        for x, o in cues:
            net.recall_sync(net.start(x, o), o)

    def floor_all() -> None:  # the same number of products a scan, and nothing else
        for (x, o), k in zip(cues, iterations, strict=True):
            s = net.start(x, o)
            for _ in range(k):
                s = np.sign(net.W @ s + net.b)

    t = alternate({"recall": recall_all, "floor": floor_all}, args.repeat)
    t_recall, t_floor = ([1e3 * v / len(cues) for v in t[name]] for name in ("recall", "floor"))
    asyn = median_ms(lambda x, o: net.recall_async(net.start(x, o), o, np.random.default_rng(0)), cues)
    den = median_ms(lambda x, o: dense.recall(x.astype(np.float32), o), cues)
    mi = maps.astype(np.int32)
    near = median_ms(lambda x, o: np.where(o, x, mi[int(np.argmax(mi @ x.astype(np.int32)))]), cues)

    problems = []
    for _ in range(20):
        room = int(rng.integers(args.rooms))
        goal = tuple(int(v) for v in plant.goals(room, 1, rng)[0])
        problems.append((~plant.rooms[room], plant.layout.entry, goal))
    plans = {}
    for name in ("distance-transform", "a-star", "potential-field"):
        plans[name] = median_ms(lambda f, s, g, name=name: PLANNERS[name](f, s, g, rng=rng), problems)
    plans["annealing (5,000 trials)"] = median_ms(
        lambda f, s, g: PLANNERS["annealing"](f, s, g, rng=rng, reference=grid_optimum(f, s, g)), problems[:8]
    )

    table = Table(title=f"room-map recall ({net.n} units, {args.rooms} rooms) and planning, median ms on one core")
    for col in ("what", "ms", "target", "note"):
        table.add_column(col)
    table.add_row("pseudo-inverse weights, build", f"{build_ms:.2f}", "", f"{net.weight_bytes:,} bytes (float32)")
    table.add_row("recall, synchronous", f"{sync:.3f}", "<= 1", f"{BOOK_RECALL_S / (sync / 1e3):.2g}x the book's 2.5 h")
    table.add_row(
        "recall, synchronous, alternated",
        f"{min(t_recall):.3f} (median {statistics.median(t_recall):.3f})",
        "<= 1.5x its floor",
        f"floor {min(t_floor):.3f} (median {statistics.median(t_floor):.3f}): "
        f"{min(t_recall) / min(t_floor):.2f}x, {np.mean(iterations):.2f} products a scan",
    )
    table.add_row("recall, asynchronous", f"{asyn:.3f}", "<= 5", f"{asyn / sync:.1f}x synchronous")
    table.add_row(
        "dense network", f"{den:.3f}", "", f"{sync / den:.1f}x faster than synchronous; {dense.weight_bytes:,} B"
    )
    table.add_row(
        "nearest-map matcher", f"{near:.3f}", "", f"{sync / near:.1f}x faster than synchronous; {maps.nbytes:,} B"
    )
    for name, ms in plans.items():
        table.add_row(f"plan: {name}", f"{ms:.2f}", "", f"{ms / plans['a-star']:.1f}x A*")
    Console(width=150).print(table)


if __name__ == "__main__":
    main()
