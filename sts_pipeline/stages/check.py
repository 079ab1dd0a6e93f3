"""List every expected output of the workflow that is missing, unreadable or out of date,
and print the one command that rebuilds them (docs/cli_errors.md, "sts check").

A workflow tool, not a pipeline stage: it asks Snakemake itself what the workflow expects
(`snakemake --summary` for the given config, a dry run that plans nothing), so the list of
outputs and the "older than its inputs" verdict are Snakemake's own. Then it opens every
existing parquet, JSON and CSV output: one that does not parse (a truncated file, a disk
that filled up), or a table without a column of its contract (docs/contracts.md), is
reported too, which Snakemake's timestamps cannot see. It writes
nothing (a group write interrupted by a crash is finished first, as any reader does).

Example, after `truncate -s 3000 results/ci/invdyn/ci/trial02.parquet`:

    sts check --configfile config/ci.yaml
    results/ci/invdyn/ci/trial02.parquet: unreadable (not a parquet table: ...)
    ...
    rebuild with:
    snakemake --cores 2 --configfile config/ci.yaml --forcerun results/ci/invdyn/...

After a run in which a job failed, the report's ``complete.json`` is missing too, and one
line points at the report's "What failed" section, which gives each failed job's reason.

Exit code 0 when every expected output is present, readable and up to date, 3 when
something needs rebuilding (the command is printed), 2 when the workflow cannot be planned
(a bad config: Snakemake's own message, one line).
"""

from __future__ import annotations

import argparse
import json
import logging
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from sts_pipeline.errors import InputError
from sts_pipeline.io.contracts import missing_columns
from sts_pipeline.io.files import settle
from sts_pipeline.io.layout import REPORT_COMPLETE
from sts_pipeline.settings import Range, add_options, option

log = logging.getLogger(__name__)

EXIT_NEEDS_REBUILD = 3


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--configfile",
        default=None,
        help="the workflow config to check (default: the Snakefile's, config/config.yaml)",
    )
    parser.add_argument(
        "--directory",
        default=".",
        help="the workflow folder holding the Snakefile (default: the current folder)",
    )
    add_options(parser, CheckOptions)


@dataclass(frozen=True)
class CheckOptions:
    """The numeric option of ``sts check`` (its one declaration; no config key)."""

    cores: int = option(2, range=Range(1, 1024, "--cores of the printed snakemake command"),
                        help="--cores of the printed command (default 2)")  # fmt: skip


@dataclass(frozen=True)
class Problem:
    path: str  # as Snakemake names it, relative to the workflow folder
    what: str  # "missing", "unreadable (...)", "older than its inputs (...)", "breaks ..."
    rule: str


def unreadable(path: Path) -> str | None:
    """Why ``path`` (a parquet, JSON or CSV output) does not parse, or None when it does."""
    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".json", ".csv") or not path.is_file():
        return None
    settle(path.parent)
    try:
        if suffix == ".parquet":
            import pyarrow.parquet as pq

            pq.read_table(path)
        elif suffix == ".json":
            json.loads(path.read_text())
        else:
            import pandas as pd

            pd.read_csv(path)
    except Exception as exc:  # each format's parser raises its own types
        kind = {".parquet": "a parquet table", ".json": "JSON", ".csv": "CSV"}[suffix]
        return f"not {kind}: {' '.join(str(exc).split())[:120]}"
    return None


def breaks_contract(path: Path) -> str | None:
    """Which required columns of its contract (docs/contracts.md, ``io/contracts.py``) the
    parquet table ``path`` lacks, or None (a readable table without a contract: None)."""
    if path.suffix.lower() != ".parquet" or not path.is_file():
        return None
    import pyarrow.parquet as pq

    contract, missing = missing_columns(path.as_posix(), pq.read_schema(path).names)
    if not missing:
        return None
    more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
    return (
        f"breaks its contract: no column {', '.join(missing[:5])}{more} "
        f"(docs/contracts.md, {contract.section})"
    )


def parse_summary(text: str) -> list[dict[str, str]]:
    """The rows of `snakemake --summary` (tab-separated, one header line)."""
    lines = [line for line in text.splitlines() if "\t" in line]
    if not lines or not lines[0].startswith("output_file"):
        return []
    header = lines[0].split("\t")
    return [dict(zip(header, line.split("\t"), strict=False)) for line in lines[1:]]


def problems(rows: list[dict[str, str]], folder: Path) -> list[Problem]:
    """Every expected output that is missing, out of date by Snakemake's verdict, or does
    not parse; in the summary's order."""
    found = []
    for row in rows:
        path, status, rule = row["output_file"], row.get("status", ""), row.get("rule", "")
        if status == "missing":
            found.append(Problem(path, "missing", rule))
        elif status != "ok":  # "updated input files", "params changed", "incomplete"...
            found.append(Problem(path, f"older than its inputs or changed ({status})", rule))
        elif (why := unreadable(folder / path)) is not None:
            found.append(Problem(path, f"unreadable ({why})", rule))
        elif (why := breaks_contract(folder / path)) is not None:
            found.append(Problem(path, why, rule))
    return found


def failed_run_note(found: list[Problem], folder: Path) -> str | None:
    """The line pointing at the report's "What failed" when the report was built after a
    failed job: its ``complete.json`` missing beside an ``index.html`` (docs/report.md)."""
    for p in found:
        report = Path(p.path).parent / "index.html"
        if (
            Path(p.path).name == REPORT_COMPLETE
            and p.what == "missing"
            and ((folder / report).is_file())
        ):
            return f"a job failed: {report} lists what failed and why ('What failed')"
    return None


def rebuild_command(found: list[Problem], configfile: str | None, cores: int) -> str:
    """The one command that rebuilds ``found``: their jobs forced, and with them (newer
    outputs) everything downstream; Snakemake plans the order."""
    exe = (
        "snakemake" if shutil.which("snakemake") else f"{shlex.quote(sys.executable)} -m snakemake"
    )
    parts = [exe, "--cores", str(cores)]
    if configfile is not None:
        parts += ["--configfile", shlex.quote(configfile)]
    if any("incomplete" in p.what for p in found):
        parts.append("--rerun-incomplete")
    parts += ["--forcerun", *(shlex.quote(p.path) for p in found)]
    return " ".join(parts)


def summary(folder: Path, configfile: str | None) -> str:
    """`snakemake --summary` of the workflow in ``folder`` (a dry run: nothing is written)."""
    if not (folder / "Snakefile").is_file():
        raise InputError(folder, "no Snakefile in this folder (--directory)")
    if configfile is not None and not (folder / configfile).is_file():
        raise InputError(configfile, "config file not found (--configfile)")
    cmd = [sys.executable, "-m", "snakemake", "--summary", "--nolock", "--cores", "1"]
    if configfile is not None:
        cmd += ["--configfile", configfile]
    result = subprocess.run(cmd, cwd=folder, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        why = reason(result.stderr)
        where = None if configfile is None else yaml_problem(folder / configfile)
        if where is not None:  # Snakemake does not say where the YAML breaks
            why += f" (YAML: {where})"
        raise InputError(configfile or folder, f"snakemake cannot plan the workflow: {why}")
    return result.stdout


def yaml_problem(path: Path) -> str | None:
    """Where and why ``path`` is not valid YAML (``line 2, column 6: expected ...``), or None
    when it parses."""
    import yaml

    try:
        yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        at = "" if mark is None else f"line {mark.line + 1}, column {mark.column + 1}: "
        return at + str(exc.problem or exc.context or "not valid")
    except (yaml.YAMLError, UnicodeDecodeError, OSError) as exc:
        return str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return None


#: a line that starts Snakemake's report of an error (``WorkflowError:``,
#: ``MissingInputException in rule x in file ..., line 3:``, ``SyntaxError in ...``)
_ERROR_HEAD = re.compile(r"^\w*(Error|Exception)\b")


def reason(stderr: str, *, max_lines: int = 8, max_chars: int = 500) -> str:
    """Snakemake's error in one line: the last line that starts an error report and the
    lines after it that give the reason (Snakemake prints ``WorkflowError:`` and the reason
    on the next lines), joined; the last line that mentions an error otherwise."""
    lines = [line.strip() for line in stderr.splitlines()]
    heads = [i for i, line in enumerate(lines) if _ERROR_HEAD.match(line)]
    if heads:
        i = heads[-1]
        body = []
        for line in lines[i : i + max_lines]:
            if not line and body:
                break
            if line:
                body.append(line)
        text = " ".join(body)
    else:
        kept = [line for line in lines if line]
        errors = [line for line in kept if "error" in line.lower()] or kept or ["no output"]
        text = errors[-1]
    return text if len(text) <= max_chars else text[: max_chars - 3] + "..."


def run(args: argparse.Namespace) -> int:
    folder = Path(args.directory)
    log.info("asking snakemake what %s expects", args.configfile or "the default config")
    rows = parse_summary(summary(folder, args.configfile))
    if not rows:
        raise InputError(args.configfile or folder, "snakemake listed no outputs")
    found = problems(rows, folder)
    if not found:
        print(f"all {len(rows)} expected outputs are present, readable and up to date")
        return 0
    for p in found:
        print(f"{p.path}: {p.what} (rule {p.rule})")
    if (note := failed_run_note(found, folder)) is not None:
        print(note)
    print(f"{len(found)} of {len(rows)} expected outputs need rebuilding; rebuild with:")
    print(rebuild_command(found, args.configfile, args.cores))
    return EXIT_NEEDS_REBUILD
