"""How fast the command line starts: the wall time of commands that run no experiment, and
what importing the command line loads.

    python benchmarks/bench_startup.py [--repeat 7]

Each command runs in a fresh process (the median of --repeat runs, after one run that is not
counted); the target is 0.3 s on the reference 2-core machine. The processes may write their
bytecode (``PYTHONDONTWRITEBYTECODE`` is cleared for them), as a pip-installed nrc has it:
without bytecode every start compiles nrc's modules again (about 0.1 s). Validating the whole
suite imports every method, since it names them all; it is shown, without a target. Then
``python -X importtime``'s total for importing the command line and the registries, and whether
numpy, pydantic, scipy or matplotlib were loaded by it.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

ROOT = Path(__file__).resolve().parent.parent
COMMANDS = [
    (["--help"], "0.3"),
    (["list-methods"], "0.3"),
    (["list-plants"], "0.3"),
    (["schema"], "0.3"),
    (["validate", str(ROOT / "configs" / "analytic-ik-planar.yaml")], "0.3"),
    (["validate", str(ROOT / "configs" / "som-jacobian.yaml")], "0.3"),
    (["validate", str(ROOT / "configs" / "alvinn.yaml")], "0.3"),
    (["validate", str(ROOT / "configs" / "soft-arm-fel.yaml")], "0.3"),
    (["validate", str(ROOT / "experiments.yaml")], "-"),
]
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
NRC = [sys.executable, "-c", "from nrc_cli.cli import main; main()"]


def wall(cmd: list[str], repeat: int) -> float:
    subprocess.run(cmd, capture_output=True, check=True, env=ENV)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True, env=ENV)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def imports(module: str) -> tuple[float, list[str]]:
    heavy = "('numpy', 'pydantic', 'scipy', 'matplotlib')"
    code = f"import sys, {module}; print(','.join(m for m in {heavy} if m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", code], capture_output=True, text=True, check=True, env=ENV
    )
    total = max(
        int(line.split("|")[1])
        for line in out.stderr.splitlines()
        if line.startswith("import time:") and line.split("|")[1].strip().isdigit()
    )
    return total / 1e6, [m for m in out.stdout.strip().split(",") if m]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    table = Table(title=f"nrc start-up, median of {args.repeat} fresh processes")
    for col in ("command", "wall (s)", "target"):
        table.add_column(col)
    table.add_row("python -c pass", f"{wall([sys.executable, '-c', 'pass'], args.repeat):.3f}", "")
    for cmd, target in COMMANDS:
        table.add_row(
            "nrc " + " ".join(c if "/" not in c else Path(c).name for c in cmd),
            f"{wall(NRC + cmd, args.repeat):.3f}",
            target,
        )
    Console().print(table)
    loads = Table(title="what an import loads (python -X importtime)")
    for col in ("import", "cumulative (s)", "heavy modules loaded"):
        loads.add_column(col)
    for module in (
        "nrc_cli.cli",
        "nrc_cli.methods, nrc_cli.plants, nrc_cli.spec",
        "nrc_cli.spec, nrc_cli.plants.arm3, nrc_cli.methods.reaching.som_jacobian",
        "nrc_cli.runner",
    ):
        total, heavy = imports(module)
        loads.add_row(module, f"{total:.3f}", ", ".join(heavy) or "none")
    Console().print(loads)


if __name__ == "__main__":
    main()
