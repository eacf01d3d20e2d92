"""nrc: the classic neural robot controllers, runnable, measured and compared."""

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
_API = ("run", "load", "sweep", "read_run", "Result", "Results", "SweepResult")
_LISTINGS = ("methods", "plants")  # packages that are also their listing (nrc_cli.lazy.Listing)
__all__ = ["__version__", *_API, *_LISTINGS]


def __getattr__(name: str):
    if name in _API:
        from nrc_cli import api

        return getattr(api, name)
    if name in _LISTINGS:
        import importlib

        return importlib.import_module(f"nrc_cli.{name}")
    raise AttributeError(f"module 'nrc_cli' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_API, *_LISTINGS])
