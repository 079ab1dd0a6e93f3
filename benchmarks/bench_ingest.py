"""Wall time of ``sts ingest`` on the real recordings (not a test).

Run ``python benchmarks/bench_ingest.py [--runs 5]``. Each run is a fresh process
(``sts ingest FILE --out TMP``), so the figure includes interpreter start-up and
imports, which is what a Snakemake job pays. Prints the median and the range;
the in-process time of read + core is printed beside it.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / ".." / "shared" / "data"
FILES = {
    "vaila c3d": DATA / "vaila-child-pig" / "C3D_to_CSV_01.c3d",
    "opencap trc": DATA / "opencap-sts1" / "STS1_markers.trc",
}


def sts_executable() -> list[str]:
    exe = Path(sys.executable).with_name("sts")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "sts_pipeline.cli"]


def process_times(path: Path, runs: int) -> list[float]:
    times = []
    for _ in range(runs):
        out = Path(tempfile.mkdtemp(prefix="bench_ingest_"))
        try:
            t0 = time.perf_counter()
            subprocess.run(
                [*sts_executable(), "-q", "ingest", str(path), "--out", str(out)],
                check=True,
                capture_output=True,
            )
            times.append(time.perf_counter() - t0)
        finally:
            shutil.rmtree(out, ignore_errors=True)
    return times


def in_process_time(path: Path, runs: int) -> float:
    from sts_pipeline.io.recording import ingest_recording, read_recording

    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        ingest_recording(read_recording(path))
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    for name, path in FILES.items():
        if not path.is_file():
            print(f"{name}: {path} not found, skipped")
            continue
        t = process_times(path.resolve(), args.runs)
        core = in_process_time(path.resolve(), args.runs)
        print(
            f"{name}: process wall time median {statistics.median(t):.3f} s "
            f"(min {min(t):.3f}, max {max(t):.3f}, {len(t)} runs); "
            f"read + core in process {core * 1000:.1f} ms (best of {args.runs})"
        )


if __name__ == "__main__":
    main()
