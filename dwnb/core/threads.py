"""How many threads dwnb's work uses in this process: the C++ core's TBB workers (the
solver's assembly and CCD, proximity queries, the renderer) and torch's intra-op pool.

Worker processes that share a machine each take their share (the batch runner's and the
dataset generator's local processes and Ray tasks call ``limit_threads`` first): without
it every process starts a thread per core, and two processes on two cores spent 38% more
CPU-seconds per photo than one (docs/benchmarks.md, "Folders of photos"). The solver's
BLAS threads are its own setting (``SolverSettings.blas_threads``, 1 by default)."""
from __future__ import annotations

import os


def threads_per_worker(workers: int) -> int:
    """This machine's cores shared among ``workers`` processes, at least 1 each."""
    return max(1, (os.cpu_count() or 1) // max(1, int(workers)))


def limit_threads(n: int) -> int:
    """Use at most ``n`` threads here (``n`` >= 1); returns the core's active limit."""
    n = int(n)
    if n < 1:
        raise ValueError(f"limit_threads needs at least 1 thread, got {n}")
    import torch

    from dwnb import _core

    torch.set_num_threads(n)
    return int(_core.set_max_threads(n))


def core_max_threads() -> int:
    """The most TBB workers the core may use now."""
    from dwnb import _core

    return int(_core.max_threads())
