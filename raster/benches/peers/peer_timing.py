"""Shared by the peer scripts beside it: the median wall time of repeated calls."""

import statistics
import time


def timed(f, repeats):
    """Median wall time of `repeats` calls of f, and its last result."""
    times = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out
