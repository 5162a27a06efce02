"""Run-time settings that every command and worker shares: the thread count of BLAS and OpenMP."""

from __future__ import annotations

import contextlib
import os

#: the environment variables that set the thread count of BLAS / OpenMP libraries when they load
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def default_to_one_thread() -> None:
    """Before numpy or scipy load: one thread unless the user set a count (read once at library load,
    so this must run first; inherited by Dask worker processes)."""
    if not any(os.environ.get(k) for k in THREAD_VARIABLES):
        for k in THREAD_VARIABLES:
            os.environ[k] = "1"


@contextlib.contextmanager
def one_blas_thread():
    """Every command runs with one BLAS/OpenMP thread (threadpoolctl), unless the user set
    ``OMP_NUM_THREADS`` / ``OPENBLAS_NUM_THREADS`` / ``MKL_NUM_THREADS`` themselves: venosus' dense
    problems are small (wall fits, 3x3 junction Newton steps, lumped solves), where one thread is the
    fastest and multi-threaded BLAS collapses beside other busy cores, Dask workers or MPI ranks
    (measured: ``wall fit --model fiber`` 2.2 s on one thread against 2.6-3.0 s by default on an idle
    machine, 17-31 s under load). Parallel work in venosus is by processes (MPI ranks, Dask workers)."""
    if any(os.environ.get(k) not in (None, "", "1") for k in THREAD_VARIABLES):
        yield  # the user's own thread count
        return
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        yield
