"""`sts check`: the expected outputs that are missing, unreadable or older than their inputs,
and the one command that rebuilds them.

On a toy workflow (two rules, seconds) here; on a finished CI-cohort run (the issue's
acceptance case: a truncated invdyn table) when STS_E2E_CONFIG names its config (make e2e).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from sts_pipeline.cli import main

REPO = Path(__file__).resolve().parents[2]
CONFIG = os.environ.get("STS_E2E_CONFIG")


def _toy(folder: Path) -> None:
    """in.txt -> a (JSON) -> b (parquet + CSV), each step a python script."""
    (folder / "a.py").write_text(
        "import json, sys\n"
        "json.dump({'n': len(open(sys.argv[1]).read())}, open(sys.argv[2], 'w'))\n"
    )
    (folder / "b.py").write_text(
        "import json, sys\nimport pandas as pd\n"
        "t = pd.DataFrame({'x': range(json.load(open(sys.argv[1]))['n'])})\n"
        "t.to_parquet(sys.argv[2])\nt.to_csv(sys.argv[3])\n"
    )
    py = sys.executable
    (folder / "Snakefile").write_text(
        textwrap.dedent(
            f"""
            configfile: "config.yaml"

            rule all:
                input: "out/b.parquet", "out/c.csv"

            rule a:
                input: "in.txt"
                output: "out/a.json"
                shell: "{py} a.py {{input}} {{output}}"

            rule b:
                input: "out/a.json"
                output: "out/b.parquet", "out/c.csv"
                shell: "{py} b.py {{input}} {{output}}"
            """
        )
    )
    (folder / "config.yaml").write_text("x: 1\n")
    (folder / "in.txt").write_text("hello world\n")


def _run(command: str, folder: Path) -> subprocess.CompletedProcess:
    return subprocess.run(command, shell=True, cwd=folder, capture_output=True, text=True)


def _check(folder: Path, capsys, config: str = "config.yaml") -> tuple[int, list[str]]:
    code = main(["-q", "check", "--directory", str(folder), "--configfile", config])
    return code, capsys.readouterr().out.strip().splitlines()


def _hashes(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and ".snakemake" not in p.parts
    }


def test_check_names_a_truncated_and_a_missing_output_and_the_command_restores_them(
    tmp_path, capsys
):
    _toy(tmp_path)
    snakemake = f"{sys.executable} -m snakemake --cores 1 --configfile config.yaml"
    assert _run(snakemake, tmp_path).returncode == 0
    before = _hashes(tmp_path)
    assert _check(tmp_path, capsys) == (
        0,
        ["all 3 expected outputs are present, readable and up to date"],
    )

    os.truncate(tmp_path / "out/b.parquet", 30)
    (tmp_path / "out/c.csv").unlink()
    code, lines = _check(tmp_path, capsys)
    assert code == 3
    assert lines[0].startswith("out/b.parquet: unreadable (not a parquet table")
    assert lines[1] == "out/c.csv: missing (rule b)"
    assert "need rebuilding" in lines[-2]
    assert "--forcerun out/b.parquet out/c.csv" in lines[-1]
    assert "snakemake --cores 2 --configfile config.yaml" in lines[-1]
    assert _run(lines[-1], tmp_path).returncode == 0
    assert _hashes(tmp_path) == before
    assert _check(tmp_path, capsys)[0] == 0


def test_check_names_an_output_older_than_its_input(tmp_path, capsys):
    _toy(tmp_path)
    assert _run(f"{sys.executable} -m snakemake --cores 1", tmp_path).returncode == 0
    later = (tmp_path / "out/b.parquet").stat().st_mtime + 10
    (tmp_path / "in.txt").write_text("changed\n")  # after the run (a touch alone is not:
    os.utime(tmp_path / "in.txt", (later, later))  # Snakemake compares checksums)
    code, lines = _check(tmp_path, capsys)
    assert code == 3
    assert lines[0].startswith("out/a.json: older than its inputs or changed (updated input")


def test_check_bad_config_is_one_line_exit_2(tmp_path, capsys):
    _toy(tmp_path)
    assert main(["check", "--directory", str(tmp_path), "--configfile", "nope.yaml"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["sts check: error: nope.yaml: config file not found (--configfile)"]
    (tmp_path / "bad.yaml").write_text("x: [unclosed\n")
    assert main(["check", "--directory", str(tmp_path), "--configfile", "bad.yaml"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sts check: error: bad.yaml: snakemake cannot plan")


def test_check_names_a_table_without_a_contract_column(tmp_path, capsys):
    """A contract column removed from a parquet output whose mtime was kept: Snakemake sees
    nothing, the table still parses; `sts check` names the file and the column (it said
    all was well), and its command rebuilds it."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from sts_pipeline.io.contracts import CONTRACTS

    columns = next(c for c in CONTRACTS if c.section == "contact").required()
    (tmp_path / "mean.py").write_text(
        "import sys\nimport pandas as pd\n"
        f"pd.DataFrame({{c: [0.0, 1.0] for c in {columns!r}}}).to_parquet(sys.argv[1])\n"
    )
    table = "results/toy/contact/s1/mean_forces.parquet"
    (tmp_path / "Snakefile").write_text(
        f'rule all:\n    input: "{table}"\n\n'
        f'rule mean:\n    output: "{table}"\n    shell: "{sys.executable} mean.py {{output}}"\n'
    )
    (tmp_path / "config.yaml").write_text("x: 1\n")
    assert _run(f"{sys.executable} -m snakemake --cores 1", tmp_path).returncode == 0
    before = _hashes(tmp_path)
    path = tmp_path / table
    stat = path.stat()
    pq.write_table(pq.read_table(path).drop_columns(["Fby_mean_N"]), path)
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert isinstance(pq.read_table(path), pa.Table)  # it parses
    code, lines = _check(tmp_path, capsys)
    assert code == 3, lines
    assert lines[0] == (
        f"{table}: breaks its contract: no column Fby_mean_N (docs/contracts.md, contact) "
        "(rule mean)"
    )
    assert f"--forcerun {table}" in lines[-1]
    assert _run(lines[-1], tmp_path).returncode == 0
    assert _hashes(tmp_path) == before
    assert _check(tmp_path, capsys)[0] == 0


# Clock readings in the run JSONs and the whatif table's wall_time_s column (docs/cli_errors.md,
# "sts check"): they differ whenever a
# run is rebuilt, so they and what shows them (the report's timing columns, its page and the
# at-a-glance figure with the compute-time bars) are the only parts not compared.
CLOCK_KEYS = {
    "wall_time_s",
    "wall_time_total_s",
    "cpu_time_s",
    "solver_time_s",
    "solve_time_s",
    "first_step_time_s",
    "solve_time_per_step_s",
    "step_time_per_step_s",
}
NOT_COMPARED = {"report/index.html", "report/figures/glance_comparison.png"}


def _without_clocks(data, results: Path):
    if isinstance(data, dict):
        out = {k: _without_clocks(v, results) for k, v in data.items() if k not in CLOCK_KEYS}
        if isinstance(out.get("provenance"), dict):  # a JSON input is compared on its own
            inputs = out["provenance"].get("inputs", {})
            out["provenance"]["inputs"] = {
                k: (v if not k.endswith(".json") else "compared on its own")
                for k, v in inputs.items()
            }
        return out
    if isinstance(data, list):
        return [_without_clocks(v, results) for v in data]
    return data


def stable_outputs(results: Path) -> dict[str, str]:
    """Every output under ``results`` as compared bytes (logs and the benchmark TSVs, which
    are timings, excepted)."""
    import json

    import pandas as pd
    import pyarrow.parquet as pq

    out = {}
    for p in sorted(results.rglob("*")):
        key = str(p.relative_to(results))
        if not p.is_file() or {"logs", "benchmarks"} & set(p.parts) or key in NOT_COMPARED:
            continue
        if p.suffix == ".json":
            data = _without_clocks(json.loads(p.read_text()), results)
            out[key] = json.dumps(data, sort_keys=True)
        elif p.suffix == ".parquet" and CLOCK_KEYS & set(pq.read_schema(p).names):
            table = pd.read_parquet(p).drop(columns=sorted(CLOCK_KEYS), errors="ignore")
            out[key] = str(pd.util.hash_pandas_object(table, index=True).sum())  # whatif
        elif p.name == "summary.csv":
            table = pd.read_csv(p).drop(columns=["compute_time_s", "real_time_factor"])
            out[key] = table.to_csv(index=False)
        else:
            out[key] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.mark.skipif(not CONFIG, reason="needs a completed CI run (make e2e sets STS_E2E_CONFIG)")
def test_truncated_intermediate_of_a_ci_run_is_named_and_restored_byte_identical(capsys):
    """The issue's acceptance case: `truncate -s 3000` of one invdyn table of a finished run;
    `sts check` names it and its command restores every output as it was."""
    config = yaml.safe_load((REPO / CONFIG).read_text())
    results = REPO / config["results_dir"]
    subject = next(iter(config["subjects"]))
    trial = config["subjects"][subject]["simulate_trials"][0]
    victim = results / "invdyn" / subject / f"{trial}.parquet"
    before = stable_outputs(results)
    victim_bytes = victim.read_bytes()
    os.truncate(victim, 3000)
    code, lines = _check(REPO, capsys, CONFIG)
    assert code == 3
    assert lines[0].startswith(f"{victim.relative_to(REPO)}: unreadable (not a parquet table")
    restore = subprocess.run(lines[-1], shell=True, cwd=REPO, capture_output=True, text=True)
    assert restore.returncode == 0, restore.stderr[-2000:]
    assert victim.read_bytes() == victim_bytes
    after = stable_outputs(results)
    assert after.keys() == before.keys()
    assert [k for k in before if before[k] != after[k]] == []
    assert _check(REPO, capsys, CONFIG)[0] == 0
