"""nrc: the classic neural robot controllers, runnable, measured and compared.

The package in layers, highest first; a module imports only from the layers below its own,
and ``.importlinter`` holds the layers as a contract CI checks (docs/architecture.md):

- the faces: ``cli`` (the command line), ``api`` (this package's ``run``, ``sweep``, ...),
  ``envs`` (Gymnasium), ``pages`` (``nrc report``), ``compare``, ``tracking`` (MLflow), ``testing`` (conformance);
- the application: ``pipeline`` (a suite or a sweep from files to judged, saved results),
  ``listing``, ``engines`` (where runs execute), ``sweeps``, ``artifacts`` (the run folder);
- the showing: ``plots``, ``tables``;
- the core: ``runner`` (one run), ``results`` (claims and their judging), ``spec`` (the spec
  and suite models), ``confidence`` (the bounds a claim is judged on);
- the chapter: ``methods/`` (one file per method, by family: reaching, dynamics, mobile,
  driving), ``nets/``, ``planning/``, ``plants/`` (by family: arms, driving, mobile),
  ``sensors/``, ``trajectories``;
- the ground: ``registry``, ``seeding``, ``bounds``, ``arrays``, ``jsonable``, ``bundled``,
  ``files``, ``errors``.
"""

from __future__ import annotations

import os
import sys

__version__ = "0.1.0"

# nrc's matrices are small (batches of a few thousand by a few dozen); a multi-threaded BLAS
# only adds synchronisation to them, and on a shared 2-core machine it can make a small product
# many times slower. Unless the user chose otherwise, use one BLAS thread. This only works
# before numpy is first imported, so it is done here.
if "numpy" not in sys.modules:
    for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")


#: The Python API (``import nrc_cli as nrc``): imported on first use, so that the command line,
#: which imports this package too, starts at once. See :mod:`nrc_cli.api`.
_API = ("run", "load", "sweep", "read_run", "list_methods", "list_plants", "Result", "Results", "SweepResult")
__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        from nrc_cli import api

        return getattr(api, name)
    raise AttributeError(f"module 'nrc_cli' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_API])
