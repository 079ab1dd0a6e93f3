"""`sts compile`: the numba kernels compiled once, then only loaded by the stages' processes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from sts_pipeline.control import warmup

# Runs in a fresh process: the stage commands in-process, then every sts_pipeline numba
# dispatcher's cache statistics (a miss is a signature compiled in this process).
COUNT_MISSES = """
import json, sys
from numba.core.registry import CPUDispatcher
from sts_pipeline import cli
for argv in json.loads(sys.argv[1]):
    assert cli.main(["-q", *argv]) == 0, argv
hits, misses = 0, {}
for name, mod in sorted(sys.modules.items()):
    for key, obj in vars(mod).items() if name.startswith("sts_pipeline") else ():
        if isinstance(obj, CPUDispatcher) and obj.__module__ == name:
            hits += sum(obj.stats.cache_hits.values())
            if obj.stats.cache_misses:
                misses[f"{name}.{key}"] = sum(obj.stats.cache_misses.values())
print(json.dumps({"hits": hits, "misses": misses}))
"""


def test_warm_up_runs_every_path():
    runs = warmup.warm_up()
    assert [r.name for r in runs] == [r[0] for r in warmup.RUNS] + ["contact_laws"]
    ok = {r.name: r.success for r in runs}
    assert ok["analytic"] and ok["analytic_triple"] and ok["qp"] and ok["contact_laws"]
    assert all(r.wall_time_s >= 0 for r in runs)


@pytest.mark.slow
def test_stages_after_compile_only_load_the_kernels(ci_inputs, tmp_path):
    """After `sts compile`, a new process running simulate (analytic and bounded QP) compiles
    nothing: every numba signature it needs comes from the cache the first process wrote."""
    out = tmp_path / "numba_cache.json"
    done = subprocess.run([sys.executable, "-m", "sts_pipeline.cli", "compile", "--out",
                           str(out)], capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert json.loads(out.read_text())["runs"][0]["success"] is True
    w = ci_inputs
    base = [
        *("simulate --sagittal", f"{w}/sagittal/trial02.parquet", "--model", f"{w}/model.json"),
        *("--contact", f"{w}/contact/gaussian.json", "--t-end-s", "0.5"),
        # no limits, so the stage runs in this process (with a limit it runs in a supervised
        # child, guards.run_limited) and its dispatchers' cache statistics are here to count
        *("--max-wall-s", "0", "--max-memory-gb", "0"),
    ]
    argvs = [
        [*base, "--controller", "analytic", "--out", str(tmp_path / "a.parquet")],
        [
            *base,
            "--controller",
            "qp",
            "--torque-limit-scale",
            "1",
            "0.15",
            "inf",
            "--out",
            str(tmp_path / "q.parquet"),
        ],  # fmt: skip
        [*base, "--approach", "triple", "--out", str(tmp_path / "t.parquet")],
    ]
    argvs = [" ".join(a).split() for a in argvs]
    done = subprocess.run([sys.executable, "-c", COUNT_MISSES, json.dumps(argvs)],
                          capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    stats = json.loads(done.stdout.strip().splitlines()[-1])
    assert stats["misses"] == {}
    assert stats["hits"] > 5
