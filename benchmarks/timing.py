"""How every benchmark times nrc beside a peer: in one process, in turn, over several rounds.

On a shared machine a busy moment falls on whichever run is going; timing nrc and then its peer
once each can flip a ratio (MiniSom read 1.89x nrc's time where alternated it is 1.2x). So each
round runs every contender once, after one untimed round for warm-up (imports, caches, BLAS
threads), and a table shows the minimum and the median of each and the ratio of the minima.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

#: The fewest rounds a benchmark's comparison runs.
MIN_ROUNDS = 5


def alternate(runs: dict[str, Callable[[], object]], rounds: int = MIN_ROUNDS) -> dict[str, list[float]]:
    """Seconds of each run, ``rounds`` times, the runs in turn within a round, after one untimed
    round."""
    for fn in runs.values():
        fn()
    seconds: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(max(1, rounds)):
        for name, fn in runs.items():
            t0 = time.perf_counter()
            fn()
            seconds[name].append(time.perf_counter() - t0)
    return seconds


def alternate_reported(runs: dict[str, Callable[[], float]], rounds: int = MIN_ROUNDS) -> dict[str, list[float]]:
    """As :func:`alternate`, for runs that time themselves and return their seconds (a section
    within a run, or a child process's own timing without its start-up)."""
    for fn in runs.values():
        fn()
    seconds: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(max(1, rounds)):
        for name, fn in runs.items():
            seconds[name].append(float(fn()))
    return seconds


def min_median(seconds: list[float], scale: float = 1e3, digits: int = 2) -> str:
    """'minimum / median' of a run's times, in ms by default (``scale`` 1 for seconds)."""
    return f"{scale * min(seconds):.{digits}f} / {scale * statistics.median(seconds):.{digits}f}"


def ratio(a: list[float], b: list[float]) -> float:
    """The ratio of the minima, a over b."""
    return min(a) / min(b)
