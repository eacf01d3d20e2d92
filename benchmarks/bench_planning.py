"""The global planners' speed against the best available, in one run, as ratios.

    python benchmarks/bench_planning.py [--repeat 5] [--largest 1024]

On random grids of 32², 256², 512² and 1024² cells at 0, 20 and 40% obstacles (one goal a
grid, in its largest free region):

- the distance transform's field (``distance_transform.distance_field``) against
  ``scipy.sparse.csgraph.dijkstra`` from the goal over the same 8-connected graph without
  corner cutting, the graph built with numpy inside the timing (target: within 2x at every
  size), and each one's growth exponent in the number of cells (a least-squares fit of log
  time on log cells; target: nrc's no larger than scipy's);
- A* against the whole distance-transform plan (field and descent) on the same problems, on
  256² grids at 0-30% obstacles and on the suite's rooms, timed on problems that have a path
  (target: A* at most the distance transform's time), and A*'s time on 1024² grids.

nrc and its peer run alternately, ``--repeat`` times each on every problem; the table shows the
minimum and the median of each and the ratio of the minima. One core (BLAS held to one thread).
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
from scipy import ndimage  # noqa: E402
from scipy.sparse.csgraph import dijkstra  # noqa: E402
from timing import alternate, min_median, ratio  # noqa: E402

from nrc_cli.planning import a_star, distance_transform  # noqa: E402
from nrc_cli.planning.grid import graph  # noqa: E402
from nrc_cli.plants.mobile.rooms import RoomsConfig  # noqa: E402


def largest_region(free: np.ndarray) -> np.ndarray:
    """The cells of the largest 8-connected free region, (K, 2)."""
    labels, n = ndimage.label(free, structure=np.ones((3, 3)))
    if n == 0:
        return np.zeros((0, 2), int)
    sizes = np.bincount(labels.ravel())[1:]
    return np.argwhere(labels == 1 + int(np.argmax(sizes)))


def scipy_field(free: np.ndarray, goal) -> np.ndarray:
    """The peer: scipy's Dijkstra from the goal over the grid graph, the graph built here."""
    return dijkstra(graph(free), indices=goal[0] * free.shape[1] + goal[1]).reshape(free.shape)


def exponent(cells: list[int], seconds: list[float]) -> float:
    return float(np.polyfit(np.log(cells), np.log(seconds), 1)[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--largest", type=int, default=1024)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    sizes = [n for n in (32, 256, 512, 1024) if n <= args.largest]
    field = Table(title=f"distance field against scipy's Dijkstra (graph built), {args.repeat} alternated repeats")
    for col in ("grid", "obstacles", "nrc min / median (ms)", "scipy min / median (ms)", "ratio of minima"):
        field.add_column(col, justify="right")
    growth: dict[float, tuple[list, list, list]] = {}
    for p in (0.0, 0.2, 0.4):
        for n in sizes:
            free = rng.random((n, n)) >= p
            goal = tuple(largest_region(free)[0])
            assert np.array_equal(distance_transform.distance_field(free, goal)[0], scipy_field(free, goal))
            t = alternate(
                {
                    "nrc": lambda free=free, goal=goal: distance_transform.distance_field(free, goal),
                    "scipy": lambda free=free, goal=goal: scipy_field(free, goal),
                },
                args.repeat,
            )
            ta, tb = t["nrc"], t["scipy"]
            field.add_row(f"{n}²", f"{p:.0%}", min_median(ta), min_median(tb), f"{ratio(ta, tb):.2f}")
            cells, nrc_s, peer_s = growth.setdefault(p, ([], [], []))
            cells.append(n * n)
            nrc_s.append(min(ta))
            peer_s.append(min(tb))
    console = Console(width=150)
    console.print(field)
    fit = Table(title="growth exponent in the number of cells (fit over the sizes above)")
    for col in ("obstacles", "nrc", "scipy"):
        fit.add_column(col, justify="right")
    for p, (cells, nrc_s, peer_s) in growth.items():
        if len(cells) > 1:
            fit.add_row(f"{p:.0%}", f"{exponent(cells, nrc_s):.2f}", f"{exponent(cells, peer_s):.2f}")
    console.print(fit)

    search = Table(title="A* against the distance transform's whole plan, problems with a path")
    for col in ("problems", "A* min / median (ms)", "distance transform min / median (ms)", "ratio of minima"):
        search.add_column(col, justify="right")

    def problems(grids: list[np.ndarray], each: int):
        out = []
        for free in grids:
            region = largest_region(free)
            for _ in range(each):
                s, g = region[rng.choice(len(region), 2, replace=False)]
                out.append((free, tuple(s), tuple(g)))
        return out

    def both(cases):
        t = alternate(
            {
                "a*": lambda: [a_star.plan(f, s, g) for f, s, g in cases],
                "dt": lambda: [distance_transform.plan(f, s, g) for f, s, g in cases],
            },
            args.repeat,
        )
        return [v / len(cases) for v in t["a*"]], [v / len(cases) for v in t["dt"]]

    rooms = RoomsConfig(kind="rooms").build(rng=np.random.default_rng(1))
    entry = rooms.layout.entry
    room_cases = []
    for k in range(len(rooms.rooms)):
        free = ~rooms.rooms[k]
        region = [tuple(c) for c in largest_region(free) if tuple(c) != entry]
        for i in rng.choice(len(region), 6, replace=False):
            room_cases.append((free, entry, region[i]))
    sets = [(f"the rooms ({rooms.rooms.shape[1]}x{rooms.rooms.shape[2]}), {len(room_cases)}", room_cases)]
    for p in (0.0, 0.1, 0.2, 0.3):
        sets.append((f"256², {p:.0%} obstacles, 8", problems([rng.random((256, 256)) >= p for _ in range(2)], 4)))
    for label, cases in sets:
        ta, tb = both(cases)
        search.add_row(label, min_median(ta), min_median(tb), f"{ratio(ta, tb):.2f}")
    console.print(search)
    if args.largest >= 1024:
        big = problems([rng.random((1024, 1024)) >= p for p in (0.0, 0.2)], 2)
        t = []
        for f, s, g in big:
            t0 = time.perf_counter()
            a_star.plan(f, s, g)
            t.append(time.perf_counter() - t0)
        console.print(f"A* on 1024² grids (0 and 20% obstacles, 4 problems): min {1e3 * min(t):.1f} ms, "
                      f"median {1e3 * statistics.median(t):.1f} ms")  # fmt: skip


if __name__ == "__main__":
    main()
