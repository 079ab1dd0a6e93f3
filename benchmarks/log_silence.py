"""The longest silence in every job log of a finished workflow run (issue 30).

A long job logs its progress (``sts_pipeline/progress.py``), so that a silent job is a
stuck one. For each job of the dry run (``workflow_table.dry_run_jobs``) with a log and a
benchmark TSV: the job ends at the log's modification time and starts its benchmark wall
``s`` earlier; the silences are the gaps between the start, the log's timestamped lines
("HH:MM:SS ..."; untimestamped lines such as a solver's own output do not count as
activity) and the end. Prints the jobs by longest silence and exits 1 when one exceeds
``--limit-s`` (default 15 s, the acceptance). Usage (from the checkout, after the run):

    python benchmarks/log_silence.py --configfile config/config.yaml [--limit-s 15]
        [--rules simulate whatif baseline moco predict numba_cache]
"""

from __future__ import annotations

import argparse
import datetime as dt
import re
import sys
from pathlib import Path

from workflow_table import Job, dry_run_jobs, read_benchmark

STAMP = re.compile(r"^(\d\d):(\d\d):(\d\d) ")


def log_times(job: Job) -> list[float]:
    """Start, the timestamped lines and end of the job, as POSIX times [s]."""
    path = Path(job.log)
    end = path.stat().st_mtime
    day = dt.datetime.fromtimestamp(end).replace(hour=0, minute=0, second=0, microsecond=0)
    start = end - job.wall_s
    times = [start]
    for line in path.read_text(errors="replace").splitlines():
        m = STAMP.match(line)
        if m:
            h, mi, s = (int(g) for g in m.groups())
            t = (day + dt.timedelta(hours=h, minutes=mi, seconds=s)).timestamp()
            times.append(t - 86400 if t > end + 1 else t)  # a line from before midnight
    times.append(end)
    return times


def longest_silence(job: Job) -> float:
    """The longest gap between consecutive activity of the job [s] (1 s clock resolution)."""
    times = log_times(job)
    return max(b - a for a, b in zip(times, times[1:], strict=False))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--configfile", default="config/config.yaml")
    parser.add_argument("--limit-s", type=float, default=15.0)
    parser.add_argument("--top", type=int, default=10, help="print this many jobs")
    parser.add_argument("--rules", nargs="*", default=None, help="only these rules' jobs")
    args = parser.parse_args(argv)
    rows = []
    for job in dry_run_jobs(args.configfile):
        read_benchmark(job)
        if args.rules is not None and job.rule not in args.rules:
            continue
        if job.log and job.wall_s > 0 and Path(job.log).is_file():
            rows.append((longest_silence(job), job))
    if not rows:
        print("no job logs with benchmarks: run the workflow first", file=sys.stderr)
        return 2
    rows.sort(key=lambda r: -r[0])
    for silence, job in rows[: args.top]:
        print(f"{silence:7.1f} s silent of {job.wall_s:7.1f} s  {job.rule:20s} {job.log}")
    over = [job for silence, job in rows if silence > args.limit_s]
    print(f"{len(rows)} job logs, {len(over)} silent for more than {args.limit_s:g} s")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
