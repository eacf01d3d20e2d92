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
