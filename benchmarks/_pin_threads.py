"""Pin BLAS / OpenMP to one thread before numpy loads: import this before numpy.

On this 2-core machine multi-threaded OpenBLAS turns pathological whenever the other core
is busy (another job, or our own subprocess): a 128 x 128 ``numpy.linalg.eigh``, which the
equilibrium verification runs after every load step, was measured at 225 ms instead of 1 ms,
making single solves 40x slower at random. With one thread the small dense matrices of these
studies lose nothing, and the timings stop depending on the neighbours. Set
``SC_BENCH_BLAS_THREADS=default`` to leave the libraries' defaults (or any other value to
use that many threads); explicit ``OPENBLAS_NUM_THREADS`` etc. are respected.
"""

import os

WANT = os.environ.get("SC_BENCH_BLAS_THREADS", "1")
VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
if WANT != "default":
    for _var in VARS:
        os.environ.setdefault(_var, WANT)


def setting():
    return {v: os.environ.get(v) for v in VARS}
