"""How fast the command line starts: the wall time of commands that run no experiment, and
what importing the command line loads.

    python benchmarks/bench_startup.py [--repeat 5]

Each command runs in a fresh process (the median of --repeat runs); the target is 0.3 s on the
reference 2-core machine. Then ``python -X importtime -c "import nrc_cli.cli"``'s total and
whether numpy, pydantic, scipy or matplotlib were loaded by it, and the same for importing the
registries (what ``list-methods`` and ``validate`` need).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

ROOT = Path(__file__).resolve().parent.parent
COMMANDS = [
    ["--help"],
    ["list-methods"],
    ["list-plants"],
    ["validate", str(ROOT / "configs" / "soft-arm-fel.yaml")],
    ["schema"],
]
NRC = [sys.executable, "-c", "from nrc_cli.cli import main; main()"]


def wall(cmd: list[str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def imports(module: str) -> tuple[float, list[str]]:
    code = f"import sys, {module}; print(','.join(m for m in ('numpy', 'pydantic', 'scipy', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", code], capture_output=True, text=True, check=True)
    total = max(
        int(line.split("|")[1])
        for line in out.stderr.splitlines()
        if line.startswith("import time:") and line.split("|")[1].strip().isdigit()
    )
    return total / 1e6, [m for m in out.stdout.strip().split(",") if m]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    table = Table(title=f"nrc start-up, median of {args.repeat} fresh processes")
    for col in ("command", "wall (s)", "target"):
        table.add_column(col)
    table.add_row("python -c pass", f"{wall([sys.executable, '-c', 'pass'], args.repeat):.3f}", "")
    for cmd in COMMANDS:
        table.add_row(
            "nrc " + " ".join(c if "/" not in c else Path(c).name for c in cmd),
            f"{wall(NRC + cmd, args.repeat):.3f}",
            "0.3",
        )
    Console().print(table)
    loads = Table(title="what an import loads (python -X importtime)")
    for col in ("import", "cumulative (s)", "heavy modules loaded"):
        loads.add_column(col)
    for module in ("nrc_cli.cli", "nrc_cli.methods, nrc_cli.spec", "nrc_cli.runner"):
        total, heavy = imports(module)
        loads.add_row(module, f"{total:.3f}", ", ".join(heavy) or "none")
    Console().print(loads)


if __name__ == "__main__":
    main()
