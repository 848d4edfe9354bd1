"""One BLAS thread per process for the command line.

The tool's linear algebra is small (a regression of a few thousand samples, a 12 x 12 Jacobian) and its parallelism
is processes, one per core (``infra.pool``). A threaded BLAS on top starts a thread per core in every process; its
idle threads spin, and on two cores busy with two walks they take the CPU from the walks: the tests of the period and
the demonstration ran 2-4x slower in user time so (18-37 s against 8 s, one process beside a busy one). The numbers
are the same (the learned weights are bit-equal with one thread or two). A variable the user set is kept.
"""

from __future__ import annotations

import os

#: the thread-count variables of the BLAS builds numpy and scipy ship with (OpenBLAS) and of OpenMP / MKL
VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_blas() -> None:
    """Ask for one BLAS thread, unless the user chose otherwise; takes effect only before numpy is imported (and in
    every process started after it: the pool's workers, a subprocess)."""
    for name in VARIABLES:
        os.environ.setdefault(name, "1")
