"""Compile the numba kernels into numba's cache once, before the jobs that use them.

The workflow's first job (rule ``numba_cache``): every simulate, what-if and predict job
waits for it, so that they load the compiled kernels instead of each compiling them on an
empty cache (tens of seconds per job). It runs the stages' numba paths on a short
synthetic rise (``sts_pipeline.control.warmup``: the analytic fast path, the triple
pendulum, the QP with and without bounds on the numba plant, the contact laws). Run it by
hand after installing, or let any stage compile on first use: the results are the same.

Reads no input file. Writes ``--out`` (JSON): per run its wall time (compilation, or
loading when the cache was already warm) and outcome, the numba version and cache location,
the total wall time.
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import asdict
from pathlib import Path

from sts_pipeline.io.files import write_json

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out", type=Path, required=True, help="JSON: what was compiled (or loaded) and how long"
    )


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.progress import heartbeat

    start = time.perf_counter()
    # the stage's own dependencies, imported when it runs: seconds (tens under load), so
    # the log says so before them and every few seconds while they load
    log.info("importing numba and the stages' numerical modules")
    with heartbeat(log, "importing numba and the stages' numerical modules"):
        import numba

        from sts_pipeline.control.warmup import warm_up
    log.info("imported in %.1f s; compiling or loading the kernels", time.perf_counter() - start)
    runs = warm_up()  # logs each run as it ends, and a line every 5 s while compiling
    wall = time.perf_counter() - start
    cache_dir = numba.config.CACHE_DIR or "__pycache__ beside the sources"
    write_json(
        args.out,
        {
            "runs": [asdict(r) for r in runs],
            "numba_version": numba.__version__,
            "numba_cache_dir": cache_dir,
            "wall_time_s": wall,
        },
    )
    log.info("numba kernels ready in %s (%.1f s): %s", cache_dir, wall, args.out)
