"""How good is the memory estimate that refuses runs too large for the machine?

For a few experiments at growing sizes, runs each in a fresh process and compares its peak
resident memory (the child's ru_maxrss) with ``runner.memory_needed``. A ratio estimate/peak
of at least 1 means the estimate is safe; far above 1 means it refuses runs that would fit.

    python benchmarks/bench_memory.py
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from nrc_cli import runner
from nrc_cli.spec import load

ROOT = Path(__file__).resolve().parent.parent
CASES = [
    ("analytic-ik-arm3-stereo", ["evaluate.n_targets=1000000"]),
    ("dls-ik-arm3", ["evaluate.n_targets=1000000"]),
    ("ffn-specialised-planar", ["budget.trials=2000", "evaluate.n_targets=100000"]),
    ("ffn-specialised-planar", ["budget.trials=2000", "evaluate.n_targets=1000000"]),
    ("som-jacobian", ["budget.trials=2000", "evaluate.n_targets=100000"]),
    ("som-jacobian", ["budget.trials=2000", "evaluate.n_targets=1000000"]),
    ("eye-in-hand", ["budget.trials=3000", "method.updates=1"]),
    ("feedback-error", ["budget.trials=600", "method.test_s=5"]),
]

CHILD = """
import resource, sys
from pathlib import Path
from nrc_cli import runner
from nrc_cli.spec import load
[(_, spec)] = load(Path(sys.argv[1]), sys.argv[2:])
runner.run(spec)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def peak_of_child(config: Path, sets: list[str]) -> float:
    """Peak resident memory of one run in a fresh process, bytes (Linux reports KiB)."""
    out = subprocess.run([sys.executable, "-c", CHILD, str(config), *sets], check=True, capture_output=True, text=True)
    return float(out.stdout.split()[-1]) * 1024.0


def main() -> None:
    print(f"{'experiment':28s} {'sizes':48s} {'estimate':>10s} {'peak':>10s} {'ratio':>6s}")
    for name, sets in CASES:
        config = ROOT / "configs" / f"{name}.yaml"
        [(_, spec)] = load(config, sets)
        estimate, _ = runner.memory_needed(runner.resolve(spec))
        peak = peak_of_child(config, sets)
        print(f"{name:28s} {' '.join(sets):48s} {estimate / 2**20:8.0f}MB {peak / 2**20:8.0f}MB {estimate / peak:6.2f}")


if __name__ == "__main__":
    main()
