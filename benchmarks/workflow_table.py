"""Per-rule cost of a finished workflow run, and the critical path of its DAG (issue 30).

Reads the benchmark TSV of every job (``<results>/benchmarks/<rule>/...tsv``, Snakemake's
``benchmark:`` directive: wall ``s`` and ``cpu_time``) and the core computation's own time
of each job: the ``wall_time_s`` of the JSON the job wrote (simulate, predict, whatif,
baseline, moco, compile; the OpenSim check: its tool and solver times), else the time the
stage logs at the end of its last line (ingest, sagittal, model, contact, invdyn, synth
log "...; 1.20 s" or "(0.06 s)"). The DAG (each job's inputs, outputs, benchmark and log
files) comes from ``snakemake -n --forceall`` on the same config, run in the current
directory (the checkout). Prints per rule: jobs, wall and CPU summed over the jobs, the
core time and the start-up share ``1 - core / wall`` (over the jobs whose core time is
known), then the critical path: the chain of jobs with the largest summed wall, which no
number of cores makes shorter. Usage (from the checkout):

    python benchmarks/workflow_table.py --configfile config/config.yaml [--markdown]
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

#: a stage's own time at the end of its last log line: "...; 1.20 s", "(0.06 s)", "in 0.14 s"
LOG_TIME = re.compile(r"(?:;|\(|in) (\d+(?:\.\d+)?) s(?: wall)?\)?\s*$")


@dataclass
class Job:
    """One job of the dry run, with what it measured once read."""

    rule: str
    inputs: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    benchmark: str | None = None
    log: str | None = None
    wall_s: float = 0.0
    cpu_s: float = 0.0
    core_s: float | None = None


def dry_run_jobs(configfile: str) -> list[Job]:
    """Every job of the workflow (``snakemake -n --forceall``) with its files."""
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--forceall", "--configfile", configfile],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    jobs: list[Job] = []
    for line in done.stdout.splitlines():
        m = re.match(r"^(?:local)?rule (\w+):$", line)
        if m:
            jobs.append(Job(rule=m.group(1)))
            continue
        m = re.match(r"^    (input|output|benchmark|log): (.*)$", line)
        if m and jobs:
            key, files = m.group(1), m.group(2).split(", ")
            if key == "input":
                jobs[-1].inputs = files
            elif key == "output":
                jobs[-1].outputs = files
            else:
                setattr(jobs[-1], key, files[0])
    return jobs


def read_benchmark(job: Job) -> None:
    """Wall and CPU time of the job from its benchmark TSV (0 when it has none)."""
    if job.benchmark is None or not Path(job.benchmark).is_file():
        return
    with open(job.benchmark, newline="") as f:
        row = next(csv.DictReader(f, delimiter="\t"))
    job.wall_s = float(row["s"])
    job.cpu_s = float(row.get("cpu_time") or 0.0)


def json_core_time(path: Path) -> float | None:
    """``wall_time_s`` of a stage JSON (the OpenSim check: its tool plus solver times)."""
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if isinstance(data.get("wall_time_s"), int | float):
        return float(data["wall_time_s"])
    parts = [v.get("wall_time_s") for v in data.values() if isinstance(v, dict)]
    parts = [float(p) for p in parts if isinstance(p, int | float)]
    return sum(parts) if parts else None


def read_core_time(job: Job) -> None:
    """The job's core time: its JSON's, else the time its log's last line ends with."""
    for out in job.outputs:
        if out.endswith(".json") and (t := json_core_time(Path(out))) is not None:
            job.core_s = t
            return
    if job.log and Path(job.log).is_file():
        lines = Path(job.log).read_text(errors="replace").strip().splitlines()
        m = LOG_TIME.search(lines[-1]) if lines else None
        job.core_s = float(m.group(1)) if m else None


def critical_path(jobs: list[Job]) -> list[Job]:
    """The chain of dependent jobs with the largest summed wall (longest path of the DAG)."""
    producer = {out: i for i, job in enumerate(jobs) for out in job.outputs}
    parents = [{producer[f] for f in job.inputs if f in producer} for job in jobs]
    best: dict[int, tuple[float, int | None]] = {}

    def finish(i: int) -> float:
        if i not in best:
            prev = max(parents[i], key=finish, default=None)
            best[i] = (jobs[i].wall_s + (finish(prev) if prev is not None else 0.0), prev)
        return best[i][0]

    end = max(range(len(jobs)), key=finish)
    chain = []
    node: int | None = end
    while node is not None:
        chain.append(jobs[node])
        node = best[node][1]
    return chain[::-1]


def rule_rows(jobs: list[Job]) -> list[tuple]:
    """(rule, jobs, wall, CPU, core, start-up share) per rule, in the order of the DAG."""
    rows = []
    for rule in dict.fromkeys(j.rule for j in jobs if j.benchmark):
        mine = [j for j in jobs if j.rule == rule]
        timed = [j for j in mine if j.core_s is not None]
        wall_timed = sum(j.wall_s for j in timed)
        core = sum(j.core_s for j in timed) if timed else None
        share = 1.0 - core / wall_timed if timed and wall_timed > 0 else None
        wall, cpu = sum(j.wall_s for j in mine), sum(j.cpu_s for j in mine)
        rows.append((rule, len(mine), wall, cpu, core, share))
    return rows


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def print_tables(jobs: list[Job], *, markdown: bool) -> None:
    rows = rule_rows(jobs)
    header = ("rule", "jobs", "wall [s]", "CPU [s]", "core [s]", "start-up share")
    total = ("all jobs", len([j for j in jobs if j.benchmark]), sum(r[2] for r in rows),
             sum(r[3] for r in rows), None, None)  # fmt: skip
    cells = [
        (r[0], str(r[1]), _fmt(r[2], ".1f"), _fmt(r[3], ".1f"), _fmt(r[4], ".2f"),
         _fmt(None if r[5] is None else 100 * r[5], ".0f") + ("" if r[5] is None else " %"))
        for r in [*rows, total]
    ]  # fmt: skip
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for c in cells:
            print("| " + " | ".join(c) + " |")
    else:
        print("  ".join(f"{h:>14}" for h in header))
        for c in cells:
            print("  ".join(f"{v:>14}" for v in c))
    chain = critical_path(jobs)
    steps = " -> ".join(f"{j.rule} {j.wall_s:.1f}" for j in chain if j.benchmark)
    print(f"\ncritical path {sum(j.wall_s for j in chain):.1f} s of wall: {steps}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--configfile", default="config/config.yaml")
    parser.add_argument("--markdown", action="store_true", help="a docs/results.md table")
    args = parser.parse_args(argv)
    jobs = dry_run_jobs(args.configfile)
    for job in jobs:
        read_benchmark(job)
        read_core_time(job)
    if not any(j.wall_s for j in jobs):
        print("no benchmark files: run the workflow first", file=sys.stderr)
        return 2
    print_tables(jobs, markdown=args.markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
