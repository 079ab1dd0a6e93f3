"""Rewrite (or check) the generated tables of Markdown pages from a results tree.

A docs tool, not a pipeline stage. Every table of measured figures that a run of the
workflow can reproduce sits in a generated block (sts_pipeline/doctables/blocks.py):

    <!-- generated: demo-simulation config=config/config.yaml subject=thesis trial=trial05
         commit=abc1234 date=2026-12-24 -->   (one line in the page)
    | ... the table ... |
    <!-- end generated -->

This command rebuilds the blocks whose ``config=`` is the given --config from the
--results tree of that config's run (summary.csv, predict/validation.json, the truth,
model, contact fits, inverse dynamics and OpenSim runs; for the true link angles and toe
torque also the folders ``sts synth`` wrote under --raw, a block's ``synth=``), then either
rewrites the pages (default) or only compares (--check).

A block is rewritten only when its table no longer agrees with the results (tolerance
below), so running it again on the same results changes nothing, and a rewritten block's
marker gets the commit that made the results (``source_commit`` of the results' report
``complete.json``; else the checkout's) and the date of the results it was made from.

Tolerance: numbers agree within --rel-tol (default 1 %) of the larger magnitude or one unit
of the committed number's last printed digit, whichever is larger; the text around the
numbers must be equal. Why not exact: the Bezier baseline's optimiser is not
bit-reproducible between runs (its cost evaluations differ by tens, its angle errors by
~2e-4 rad), and the QP's interior-point solves differ in the last digits between machines.

Examples:

    sts docs-tables --results results --config config/config.yaml docs/results.md
    sts docs-tables --check --results results/ci --config config/ci.yaml docs/results.md
    sts docs-tables --results ../main/results --raw ../main/raw --config config/config.yaml \
        docs/results.md

Exit code 0 when every block agrees (or was rewritten), 3 when --check found a block that
differs (one line per differing cell), 2 for bad input (a missing results file, a marker
without its end, no block of that config).
"""

from __future__ import annotations

import argparse
import datetime
import json
import logging
import sys
from dataclasses import dataclass
from pathlib import Path

from sts_pipeline.doctables.blocks import (
    DEFAULT_REL_TOL,
    Block,
    BlockError,
    differences,
    find_blocks,
    marker,
    render,
    replace_blocks,
)
from sts_pipeline.doctables.kinds import BUILDERS
from sts_pipeline.doctables.tables import Table
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import atomic_path, git_head
from sts_pipeline.io.layout import REPORT_COMPLETE
from sts_pipeline.settings import Range, add_options, option

log = logging.getLogger(__name__)
CHECK_FAILED = 3


@dataclass(frozen=True)
class DocsTablesOptions:
    """The numeric option of ``sts docs-tables`` (its one declaration; no config key)."""

    rel_tol: float = option(
        DEFAULT_REL_TOL, unit="1", range=Range(0, 1, "a fraction of the number's magnitude"),
        help="relative tolerance of a number (default %(default)s; one unit of the last "
        "printed digit always passes)",
    )  # fmt: skip


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("pages", nargs="+", type=Path, help="Markdown pages to rewrite/check")
    parser.add_argument("--results", required=True, type=Path, help="the run's results tree")
    parser.add_argument(
        "--config", required=True, help="the run's config, as the blocks name it (config=...)"
    )
    parser.add_argument(
        "--raw",
        type=Path,
        default=Path("raw"),
        help="the run's raw_dir (default %(default)s): a block's synth=demo names the folder "
        "<raw>/demo that sts synth wrote the subjects' truth into",
    )
    parser.add_argument(
        "--check", action="store_true", help="only compare; exit 3 when a table differs"
    )
    add_options(parser, DocsTablesOptions)
    parser.add_argument(
        "--force", action="store_true", help="rewrite every block whose text differs at all"
    )
    parser.add_argument(
        "--commit",
        default=None,
        help="commit for rewritten markers (default: the results' report/complete.json "
        "source_commit, else git HEAD)",
    )


def git_commit(where: Path) -> str:
    """The short commit of the checkout holding ``where`` ("unknown" outside git)."""
    return git_head(where if where.is_dir() else where.parent) or "unknown"


def results_commit(results: Path) -> str | None:
    """The commit that made ``results`` (its report's ``complete.json``, ``source_commit``),
    None when the tree does not say (a partial report, an older tree, an installed wheel)."""
    try:
        done = json.loads((results / "report" / REPORT_COMPLETE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    commit = done.get("source_commit") if isinstance(done, dict) else None
    return commit if isinstance(commit, str) and commit else None


def results_date(table: Table) -> str:
    """The date (UTC) of the newest file a table was built from."""
    times = []
    for source in table.sources:
        files = source.rglob("*") if source.is_dir() else [source]
        times += [f.stat().st_mtime for f in files if f.is_file()]
    stamp = max(times) if times else 0.0
    return datetime.datetime.fromtimestamp(stamp, tz=datetime.UTC).date().isoformat()


def build(block: Block, results: Path, page: Path, raw: Path = Path("raw")) -> Table:
    """The fresh table of one block (bad input for an unknown kind); a ``synth=`` option
    is a folder under the run's raw_dir ``raw``."""
    builder = BUILDERS.get(block.kind)
    if builder is None:
        known = ", ".join(sorted(BUILDERS))
        raise InputError(
            page, f"line {block.begin + 1}: unknown table kind '{block.kind}' (known: {known})"
        )
    options = block.builder_options
    if "synth" in options:
        options["synth"] = str(raw / options["synth"])
    return builder(results, options)


def page_blocks(page: Path, config: str) -> tuple[str, list[Block]]:
    """A page's text and its blocks of ``config``."""
    try:
        text = page.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(page, f"cannot read the page ({exc.strerror})") from None
    try:
        blocks = find_blocks(text)
    except BlockError as exc:
        raise InputError(page, str(exc)) from None
    return text, [b for b in blocks if b.options.get("config") == config]


def run(args: argparse.Namespace) -> int:
    pages = {page: page_blocks(page, args.config) for page in args.pages}
    if not any(blocks for _, blocks in pages.values()):
        names = " ".join(str(p) for p in args.pages)
        raise InputError(None, f"no generated block with config={args.config} in {names}")
    commit = args.commit or results_commit(args.results) or git_commit(args.pages[0])
    n_diff = 0
    for page, (text, blocks) in pages.items():
        new: dict[int, tuple[str, list[str]]] = {}
        for block in blocks:
            table = build(block, args.results, page, args.raw)
            lines = render(table)
            diffs = list(differences(block.lines, lines, args.rel_tol))
            if args.check:
                for d in diffs:
                    print(f"{page}:{block.begin + 1}: {block.block_id}: {d}", file=sys.stdout)
                n_diff += bool(diffs)
            elif diffs or (args.force and list(block.lines) != lines):
                options = {**block.options, "commit": commit, "date": results_date(table)}
                new[block.begin] = (marker(block.block_id, options), lines)
        if new:
            with atomic_path(page) as tmp:
                tmp.write_text(replace_blocks(text, new), encoding="utf-8")
            log.info("%s: rewrote %d of %d table(s)", page, len(new), len(blocks))
    if args.check and n_diff:
        print(
            f"{n_diff} generated table(s) differ from {args.results} beyond the tolerance "
            f"(rel {args.rel_tol:g} or one unit of the last digit); regenerate with: sts "
            f"docs-tables --results {args.results} --config {args.config} "
            + " ".join(str(p) for p in args.pages),
            file=sys.stdout,
        )
        return CHECK_FAILED
    return 0
