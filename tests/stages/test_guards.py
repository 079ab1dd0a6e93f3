"""Job limits of the long stages (sts_pipeline/guards.py): a wall-clock or memory limit
stops a real `sts simulate` with one line naming the option, exit 2, nothing written."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sts_pipeline import cli
from sts_pipeline.guards import GUARDED_STAGES

sys.path.insert(0, str(Path(__file__).parent))  # the good input tree of test_cli_errors
from test_cli_errors import argv_moco, argv_simulate, good_tree, tree_digest  # noqa: E402, F401, I001

REPO = Path(__file__).resolve().parents[2]


def _simulate(work: Path, *limits: str) -> tuple[subprocess.CompletedProcess, float]:
    env = {**os.environ, "PYTHONPATH": str(REPO), "STS_WATCH_INTERVAL_S": "0.05"}
    argv = argv_simulate(work, work / "fresh")
    argv[argv.index("--t-end-s") + 1] = "60"  # the whole trial
    start = time.monotonic()
    result = subprocess.run(
        [sys.executable, "-m", "sts_pipeline.cli", "-q", *argv, "--no-fast", *limits],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    return result, time.monotonic() - start


@pytest.mark.parametrize(
    ("limits", "names"),
    [
        (("--max-wall-s", "0.2"), "--max-wall-s: stopped after"),
        (("--max-memory-gb", "0.01"), "--max-memory-gb: stopped at"),
    ],
)
def test_a_limit_stops_the_job_with_one_line(good_tree, tmp_path, limits, names):  # noqa: F811
    import shutil

    work = tmp_path / "w"
    shutil.copytree(good_tree, work)
    before = tree_digest(work)
    result, _ = _simulate(work, *limits)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr[-2000:]
    assert len(lines) == 1 and lines[0].startswith(f"sts simulate: error: {names}"), lines
    assert not (work / "fresh").exists() or not any((work / "fresh").rglob("*.parquet"))
    assert tree_digest(work) == before


def test_without_the_limit_the_same_run_completes(good_tree, tmp_path):  # noqa: F811
    """The control: the limits above, not the run, stopped it."""
    import shutil

    work = tmp_path / "w"
    shutil.copytree(good_tree, work)
    result, _ = _simulate(work, "--max-wall-s", "0", "--max-memory-gb", "0")
    assert result.returncode == 0, result.stderr[-2000:]
    assert any((work / "fresh").rglob("*.parquet"))


@pytest.mark.parametrize("stage", GUARDED_STAGES)
def test_every_long_stage_has_the_limit_options(stage, capsys):
    with pytest.raises(SystemExit):
        cli.main([stage, "--help"])
    text = capsys.readouterr().out
    assert "--max-wall-s" in text and "--max-memory-gb" in text


def _own_children() -> set[int]:
    """This process's live child processes (Linux: /proc/self/task/*/children)."""
    pids: set[int] = set()
    for f in Path("/proc/self/task").glob("*/children"):
        pids.update(int(p) for p in f.read_text().split())
    return pids


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_a_limited_job_leaves_no_child_or_thread(tmp_path, capsys):
    """In one process (a test session, a notebook) a finished limited job leaves no
    supervised child and no guard thread that could interrupt what comes next."""
    import threading

    before = _own_children()
    argv = argv_simulate(tmp_path / "absent", tmp_path / "out")
    assert cli.main(["-q", *argv, "--max-wall-s", "60"]) == 2  # the child found no input
    assert "absent" in capsys.readouterr().err  # the child's one line reached the caller
    assert _own_children() - before == set()
    assert not [t for t in threading.enumerate() if t.name.startswith("sts-") and t.is_alive()]


# --------------------------------------------------------------------------- from outside
# Jobs that no thread of their own process can interrupt (tests/stages/limit_targets.py):
# the limits hold because the stage runs in a child that the `sts` process supervises.
TARGETS = Path(__file__).with_name("limit_targets.py")


def _start_target(target: str, out: Path, *options: str, **env: str) -> subprocess.Popen:
    environment = {**os.environ, "PYTHONPATH": str(REPO), **env}
    return subprocess.Popen(
        [sys.executable, str(TARGETS), target, str(out), *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=environment,
    )


def _children(pid: int) -> list[int]:
    found = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):
            found += [int(c) for c in (task / "children").read_text().split()]
    return found


def _wait_for(condition, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.05)
    return condition()


def _alive(pid: int) -> bool:
    from sts_pipeline.guards import start_time

    return start_time(pid) is not None


def _nothing_left(out: Path) -> None:
    left = sorted(p.name for p in out.parent.iterdir()) if out.parent.exists() else []
    assert left == [], left  # no output, no staged temporary, no journal


needs_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")


@needs_proc
@pytest.mark.parametrize(
    ("target", "limit", "names"),
    [
        ("gil", ("--max-wall-s", "2"), "--max-wall-s: stopped after"),
        ("numba", ("--max-wall-s", "2"), "--max-wall-s: stopped after"),
        ("memory", ("--max-memory-gb", "0.5"), "--max-memory-gb: stopped at"),
    ],
)
def test_a_limit_holds_inside_compiled_code(tmp_path, target, limit, names):
    """A job holding the GIL in C (as Ipopt in `sts moco`) or spinning in numba (`sts
    whatif`) for 30 s stops at its limit: one line, exit 2, no output, no traceback. Before,
    the limit thread could not run: the job ran its 30 s, exited 0 and wrote its output (a
    traceback and exit 1 when the interruption landed in numba code)."""
    out = tmp_path / "out" / "knee.parquet"
    job = _start_target(target, out, *limit, STS_WATCH_INTERVAL_S="0.1")
    start = time.monotonic()
    stdout, stderr = job.communicate(timeout=120)
    ended = time.monotonic()
    lines = stderr.strip().splitlines()
    assert job.returncode == 2, stderr[-2000:]
    assert len(lines) == 1 and lines[0].startswith(f"sts whatif: error: {names}"), lines
    if target != "memory":
        stopped_after = float(lines[0].split("stopped after ")[1].split(" s")[0])
        assert 2.0 <= stopped_after < 3.0
        assert ended - start < 25  # the imports (seconds on a busy machine) + 2 s, not 30 s
    _nothing_left(out)


@needs_proc
def test_the_workflow_watch_stops_the_supervised_child(tmp_path):
    """A workflow killed while its job's stage holds the GIL in a child: the job and its
    child stop within seconds, with the watch's one line and exit 130, nothing written."""
    from sts_pipeline.guards import WORKFLOW_ENV, process_space, start_time

    workflow = subprocess.Popen(["sleep", "600"])
    token = f"{workflow.pid}:{start_time(workflow.pid)}:{process_space()}"
    out = tmp_path / "out" / "knee.parquet"
    job = _start_target("gil", out, **{WORKFLOW_ENV: token, "STS_WATCH_INTERVAL_S": "0.1"})
    try:
        assert _wait_for(lambda: _children(job.pid) and (out.parent.exists()), 60)
        child = _children(job.pid)[0]
        workflow.kill()
        workflow.wait()
        _, stderr = job.communicate(timeout=30)
        assert job.returncode == 130, stderr[-2000:]
        assert stderr.strip().splitlines() == [
            f"sts whatif: stopped: the workflow that started this job (pid {workflow.pid}) is gone"
        ]
        assert _wait_for(lambda: not _alive(child), 5)
        _nothing_left(out)
    finally:
        for process in (workflow, job):
            if process.poll() is None:
                process.kill()
                process.wait()


@needs_proc
@pytest.mark.parametrize(
    ("whom", "sig", "code", "line"),
    [
        ("child", signal.SIGKILL, 137, "stopped: the stage's process was killed by SIGKILL"),
        ("job", signal.SIGTERM, 143, "terminated"),
    ],
)
def test_a_killed_job_leaves_nothing(tmp_path, whom, sig, code, line):
    """`kill -9` of the stage's process (the kernel's out-of-memory killer does the same),
    or SIGTERM to the job: one line, the shell's exit code for the signal, no output and no
    staged temporary; the child does not outlive the job."""
    out = tmp_path / "out" / "knee.parquet"
    job = _start_target("gil", out, "--max-wall-s", "600", STS_WATCH_INTERVAL_S="0.1")
    try:
        assert _wait_for(lambda: _children(job.pid) and out.parent.exists(), 60)
        child = _children(job.pid)[0]
        assert _wait_for(lambda: any(out.parent.iterdir()), 10)  # it has staged its table
        os.kill(child if whom == "child" else job.pid, sig)
        _, stderr = job.communicate(timeout=30)
        assert job.returncode == code, stderr[-2000:]
        assert stderr.strip().splitlines() == [f"sts whatif: {line}" + (
            "; nothing was written" if whom == "child" else "")]  # fmt: skip
        assert _wait_for(lambda: not _alive(child), 5)
        _nothing_left(out)
    finally:
        if job.poll() is None:
            job.kill()
            job.wait()


@needs_proc
def test_a_limit_holds_inside_ipopt(good_tree, tmp_path):  # noqa: F811
    """The campaign's case: a real `sts moco` with a fine mesh (Ipopt holds the GIL for
    the whole solve; 5 ms intervals and Ipopt tolerance 1e-8, so that it outlasts the
    limit on a quiet machine too: 289 s unlimited there, against 12.6 s at the default
    tolerance, which finished inside the limit) under --max-wall-s 20: stopped at 20 s,
    one line, exit 2,
    nothing written; Ipopt's own lines reached stdout as it printed them (it starts about
    9 s after the fork here). Before: it ran the whole solve (78.6 s) and exited after
    it."""
    pytest.importorskip("opensim")
    argv = argv_moco(good_tree, tmp_path / "fresh")
    env = {**os.environ, "PYTHONPATH": str(REPO), "STS_WATCH_INTERVAL_S": "0.1"}
    command = [sys.executable, "-m", "sts_pipeline.cli", "-q", *argv]
    result = subprocess.run(
        [*command, "--mesh-interval-s", "0.005", "--tolerance", "1e-8", "--max-wall-s", "20"],
        capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr[-2000:]
    assert len(lines) == 1 and lines[0].startswith("sts moco: error: --max-wall-s: stopped after")
    assert 20.0 <= float(lines[0].split("stopped after ")[1].split(" s")[0]) < 21.0
    assert "List of user-set options" in result.stdout  # Ipopt ran, its output flowed
    assert not (tmp_path / "fresh").exists() or not any((tmp_path / "fresh").rglob("*.*"))
