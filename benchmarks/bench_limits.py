"""Cost of the job limits' supervision (sts_pipeline/guards.py ``run_limited``): a stage
under a limit runs in a forked child that ``sts`` watches; how much later does it end?

Usage::

    .venv/bin/python benchmarks/bench_limits.py [--repeats 20] [--job-s 0.2]

With the stage's libraries loaded (numpy, pandas, numba: what a stage's parent holds when it
forks), times ``run_limited`` against calling the job in-process, for an empty job and one
that computes for ``--job-s``. Prints the median extra wall time per job [ms] and the
ratio supervised / in-process.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba  # noqa: F401  (a stage's parent has these loaded when it forks)
import numpy as np
import pandas as pd  # noqa: F401

from sts_pipeline.guards import run_limited


def _job(seconds: float) -> int:
    end = time.monotonic() + seconds
    x = np.ones(1000)
    while time.monotonic() < end:
        x = np.sin(x)
    return 0


def _median_s(call, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--job-s", type=float, default=0.2)
    args = parser.parse_args()
    for seconds in (0.0, args.job_s):
        plain = _median_s(lambda s=seconds: _job(s), args.repeats)
        limited = _median_s(
            lambda s=seconds: run_limited("bench", lambda: _job(s), wall_s=7200, memory_gb=8),
            args.repeats,
        )
        print(
            f"job {seconds:.1f} s: in-process {plain * 1e3:.1f} ms, supervised "
            f"{limited * 1e3:.1f} ms: +{(limited - plain) * 1e3:.1f} ms, ratio "
            f"{limited / max(plain, 1e-9):.2f}"
        )


if __name__ == "__main__":
    main()
