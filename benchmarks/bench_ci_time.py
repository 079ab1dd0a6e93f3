"""CI time of two commits side by side: a make target on a clean clone of each (issue 30).

Clones ``--a`` and ``--b`` (commits or branches of ``--repo``) into a new temporary folder,
each as ``<tmp>/<a|b>/sts`` beside a ``shared`` link to ``--shared`` (the tests look for
``../shared/data``, as CI has it), then runs ``make <target>`` in both at once, with the
given venv (``VENV=...``; ``make -o <venv>/bin/sts``, so the venv is used, not reinstalled),
``PYTHONPATH=<clone>`` and ``STS_REQUIRE_SHARED_DATA=1`` as .ci/run sets it. A clone starts
with an empty numba cache (numba keys its cache on the source paths), as CI does.

Prints, per commit, the wall, the CPU of the make process and its children, the exit code
and pytest's last line; the ratio b / a of the walls; and the load average sampled every
30 s while they ran. Usage:

    python benchmarks/bench_ci_time.py --a main --b testtime30 [--target pytest] \\
        [--repo .] [--shared ../shared] [--venv .venv] [--var NAME=VALUE] [--keep]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path


def clone(repo: Path, ref: str, root: Path, shared: Path) -> Path:
    root.mkdir()
    (root / "shared").symlink_to(shared.resolve())
    done = subprocess.run(["git", "clone", "-q", str(repo), str(root / "sts")],
                          capture_output=True, text=True)  # fmt: skip
    if done.returncode != 0:
        raise SystemExit(f"git clone {repo}: {done.stderr.strip()}")
    done = subprocess.run(["git", "-C", str(root / "sts"), "checkout", "-q", ref],
                          capture_output=True, text=True)  # fmt: skip
    if done.returncode != 0:
        raise SystemExit(f"{repo}: no commit {ref}: {done.stderr.strip()}")
    return root / "sts"


def start(checkout: Path, target: str, venv: Path, variables: list[str]) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(checkout), "STS_REQUIRE_SHARED_DATA": "1"}
    env.pop("STS_SHARED_DATA", None)  # ../shared beside the clone, as CI has it
    log = (checkout.parent / f"{target}.log").open("w")
    argv = ["make", target, f"VENV={venv}", "-o", str(venv / "bin" / "sts"), *variables]
    return subprocess.Popen(argv, cwd=checkout, env=env, stdout=log, stderr=subprocess.STDOUT)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--a", required=True, help="the first commit or branch (e.g. main)")
    parser.add_argument("--b", required=True, help="the second commit or branch")
    parser.add_argument("--target", default="pytest", help="the make target (default pytest)")
    parser.add_argument("--repo", type=Path, default=Path("."))
    parser.add_argument("--shared", type=Path, default=Path("../shared"))
    parser.add_argument("--venv", type=Path, default=Path(".venv"))
    parser.add_argument(
        "--var",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a make variable for both (e.g. PYTEST_ARGS=--durations=10)",
    )
    parser.add_argument("--keep", action="store_true", help="keep the clones and their logs")
    args = parser.parse_args()
    venv = args.venv.resolve()
    if not (venv / "bin" / "python").is_file():
        raise SystemExit(f"{venv}: not a venv (no bin/python)")
    if not (args.shared / "data").is_dir():
        raise SystemExit(f"{args.shared}: no data folder (pass --shared)")
    tmp = Path(tempfile.mkdtemp(prefix="bench_ci_time_"))
    checkouts = {name: clone(args.repo, ref, tmp / name, args.shared)
                 for name, ref in (("a", args.a), ("b", args.b))}  # fmt: skip

    loads: list[str] = []
    running = threading.Event()
    running.set()

    def sample() -> None:
        while running.is_set():
            loads.append(" ".join(Path("/proc/loadavg").read_text().split()[:3]))
            time.sleep(30)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    begin = time.perf_counter()
    procs = {name: start(path, args.target, venv, args.var) for name, path in checkouts.items()}
    results = {}
    while len(results) < len(procs):
        pid, status, usage = os.wait4(-1, 0)
        for name, proc in procs.items():
            if proc.pid == pid:
                proc.returncode = os.waitstatus_to_exitcode(status)
                cpu = usage.ru_utime + usage.ru_stime
                results[name] = (time.perf_counter() - begin, cpu, proc.returncode)
    running.clear()

    walls = {}
    for name, ref in (("a", args.a), ("b", args.b)):
        wall, cpu, code = results[name]
        walls[name] = wall
        lines = (tmp / name / f"{args.target}.log").read_text().strip().splitlines()
        last = next((ln.strip("= ") for ln in reversed(lines) if " in " in ln), "")
        print(f"{name} {ref}: make {args.target} {wall:.0f} s wall ({wall / 60:.1f} min), "
              f"{cpu:.0f} s CPU, exit {code}; {last}")  # fmt: skip
    print(f"b / a wall: {walls['b'] / walls['a']:.2f}")
    print(f"load average (1, 5, 15 min) every 30 s: {'; '.join(loads)}")
    if args.keep:
        print(f"clones and logs: {tmp}")
    else:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
