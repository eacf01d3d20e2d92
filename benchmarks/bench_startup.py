"""How fast the command line starts, as ratios to floors measured in the same run: the wall
time of commands that run no experiment against a bare Python importing what they must.

    python benchmarks/bench_startup.py [--repeat 9]

Each command and each floor runs in a fresh process, all of them in turn in every round
(alternated, so that a busy moment of the shared machine falls on all alike), after one round
that is not counted; the table shows the minimum and the median of each, and each command's
ratio of minima to its floor against its target:

- ``nrc --help`` <= 1.5 x ``python -c "import typer"``;
- ``nrc validate`` of one spec <= 1.5 x ``python -c "import numpy, pydantic, typer, yaml"``;
- ``nrc list-methods`` <= 2 x that floor.

A third floor says what typer itself costs a command: a bare typer application whose one
command has ``nrc validate``'s parameters and does nothing, invoked on the same file. Typer
(0.29) coerces a command's parameters through pydantic ``TypeAdapter``s, so invoking any
command with parameters loads pydantic's model machinery and builds an adapter per parameter,
which ``import numpy, pydantic, typer, yaml`` (pydantic's lazy top level) does not. The table
gives each ``validate`` row's ratio to that floor too: what nrc adds to typer's own cost.

The processes may write their bytecode (``PYTHONDONTWRITEBYTECODE`` is cleared for them), as a
pip-installed nrc has it. Then ``python -X importtime``'s total for importing the command line
and the registries, and whether numpy, pydantic, scipy or matplotlib were loaded by it.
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
PY = [sys.executable, "-c"]
NRC = [sys.executable, "-c", "from nrc_cli.cli import main; main()"]
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
#: A typer application with nrc validate's parameters whose command does nothing.
BARE_TYPER_COMMAND = """
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated
import numpy, pydantic, typer, yaml

class Format(str, Enum):
    table = "table"
    json = "json"

app = typer.Typer(rich_markup_mode=None)

@app.command()
def validate(
    paths: Annotated[list[Path], typer.Argument()],
    only: Annotated[list[str] | None, typer.Option("--only")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set")] = None,
    seed: Annotated[int | None, typer.Option("--seed", min=0)] = None,
    fmt: Annotated[Format, typer.Option("--format", "-f")] = Format.table,
    debug: Annotated[bool, typer.Option("--debug")] = False,
) -> None:
    pass

@app.command()
def other() -> None:
    pass

app(sys.argv[1:])
"""
BARE = "a bare typer command"
FLOORS = {
    "import typer": [*PY, "import typer"],
    "import numpy, pydantic, typer, yaml": [*PY, "import numpy, pydantic, typer, yaml"],
    BARE: [*PY, BARE_TYPER_COMMAND, "validate", str(ROOT / "configs" / "analytic-ik-planar.yaml")],
}
#: (command, its floor, the target ratio of minima)
COMMANDS = [
    (["--help"], "import typer", 1.5),
    (["validate", str(ROOT / "configs" / "analytic-ik-planar.yaml")], "import numpy, pydantic, typer, yaml", 1.5),
    (["validate", str(ROOT / "configs" / "alvinn.yaml")], "import numpy, pydantic, typer, yaml", 1.5),
    (["list-methods"], "import numpy, pydantic, typer, yaml", 2.0),
    (["list-plants"], "import numpy, pydantic, typer, yaml", 2.0),
    (["schema"], "import numpy, pydantic, typer, yaml", 2.0),
]


def once(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, capture_output=True, check=True, env=ENV)
    return time.perf_counter() - t0


def rounds(runs: dict[str, list[str]], repeat: int) -> dict[str, list[float]]:
    """Every command once a round, in turn, after a round not counted."""
    for cmd in runs.values():
        once(cmd)
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, cmd in runs.items():
            times[name].append(once(cmd))
    return times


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
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()
    runs = {"python -c pass": [*PY, "pass"]} | FLOORS
    label = {tuple(c): "nrc " + " ".join(a if "/" not in a else Path(a).name for a in c) for c, _, _ in COMMANDS}
    runs |= {label[tuple(c)]: NRC + c for c, _, _ in COMMANDS}
    times = rounds(runs, args.repeat)
    table = Table(title=f"nrc start-up: {args.repeat} rounds of fresh processes, alternated")
    columns = ("process", "min (s)", "median (s)", "floor", "ratio of minima", "target", f"ratio to {BARE}")
    for col in columns:
        table.add_column(col, justify="left" if col in ("process", "floor") else "right")
    for name, t in times.items():
        floor = next((f for c, f, _ in COMMANDS if label[tuple(c)] == name), None)
        target = next((r for c, _, r in COMMANDS if label[tuple(c)] == name), None)
        ratio = min(t) / min(times[floor]) if floor else None
        table.add_row(
            name,
            f"{min(t):.3f}",
            f"{statistics.median(t):.3f}",
            floor or "",
            f"{ratio:.2f}" if ratio else "",
            f"<= {target}" + (" ok" if ratio <= target else " MISSED") if ratio else "",
            f"{min(t) / min(times[BARE]):.2f}" if "validate" in name else "",
        )
    Console(width=150).print(table)
    loads = Table(title="what an import loads (python -X importtime)")
    for col in ("import", "cumulative (s)", "heavy modules loaded"):
        loads.add_column(col)
    for module in ("nrc_cli.cli", "nrc_cli.methods, nrc_cli.plants, nrc_cli.spec", "nrc_cli.runner"):
        total, heavy = imports(module)
        loads.add_row(module, f"{total:.3f}", ", ".join(heavy) or "none")
    Console(width=150).print(loads)


if __name__ == "__main__":
    main()
