"""Generated blocks of a Markdown page: find them, render a table into one, compare.

A block is::

    <!-- generated: demo-simulation config=config/config.yaml subject=thesis ... -->
    | the | table |
    |---|---|
    <!-- end generated -->

The id is ``<name>-<kind>``: the name says which results it belongs to (``demo``, ``ci``,
``cohort``), the kind which table it is (``sts_pipeline.doctables.kinds.BUILDERS``).
``config``, ``commit`` and ``date`` are the block's provenance (the config of the run, the
checkout's commit and the results' date when the table was last written); every other
option goes to the table's builder.

Two tables agree when their text outside the numbers is the same and every number is
within the tolerance of the committed one: ``rel_tol`` of the larger magnitude, or one unit
of the committed number's last printed digit, whichever is larger (:func:`numbers_agree`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

from sts_pipeline.doctables.tables import Table

BEGIN = re.compile(r"^<!-- generated: (?P<id>[\w.]+-[\w.-]+)(?P<opts>(?: [\w.]+=\S+)*) -->$")
END = "<!-- end generated -->"
PROVENANCE_KEYS = ("config", "commit", "date")
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
DEFAULT_REL_TOL = 0.01


@dataclass(frozen=True)
class Block:
    """One generated block: its marker, its options and where its table lines are."""

    block_id: str
    options: Mapping[str, str]
    begin: int  # index of the marker line
    end: int  # index of the end line
    lines: tuple[str, ...]  # the table between them

    @property
    def kind(self) -> str:
        return self.block_id.split("-", 1)[1]

    @property
    def builder_options(self) -> dict[str, str]:
        return {k: v for k, v in self.options.items() if k not in PROVENANCE_KEYS}


class BlockError(ValueError):
    """A marker without its end, or an end without a marker (line number in the message)."""


def find_blocks(text: str) -> list[Block]:
    """Every generated block of a page, in order."""
    lines = text.split("\n")
    blocks, open_at, opened = [], None, None
    for i, line in enumerate(lines):
        m = BEGIN.match(line.strip())
        if m and open_at is not None:
            raise BlockError(f"line {i + 1}: a generated block opens inside another one")
        if m:
            opts = dict(kv.split("=", 1) for kv in m["opts"].split())
            open_at, opened = i, (m["id"], opts)
        elif line.strip() == END:
            if open_at is None or opened is None:
                raise BlockError(f"line {i + 1}: '{END}' without its marker")
            blocks.append(Block(opened[0], opened[1], open_at, i, tuple(lines[open_at + 1 : i])))
            open_at, opened = None, None
    if open_at is not None:
        raise BlockError(f"line {open_at + 1}: generated block without '{END}'")
    return blocks


def _escape(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def render(table: Table) -> list[str]:
    """The Markdown lines of a table."""
    out = ["| " + " | ".join(_escape(h) for h in table.header) + " |"]
    out.append("|" + "---|" * len(table.header))
    out += ["| " + " | ".join(_escape(c) for c in row) + " |" for row in table.rows]
    return out


def marker(block_id: str, options: Mapping[str, str]) -> str:
    """The begin line of a block (options in the order given)."""
    opts = "".join(f" {k}={v}" for k, v in options.items())
    return f"<!-- generated: {block_id}{opts} -->"


def cells(lines: Sequence[str]) -> list[list[str]]:
    """The cells of a Markdown table's rows (the separator row left out)."""
    rows = []
    for line in lines:
        line = line.strip()
        if not line.startswith("|") or set(line) <= set("|-: "):
            continue
        parts = re.split(r"(?<!\\)\|", line.strip("|"))
        rows.append([p.strip() for p in parts])
    return rows


def last_digit_unit(token: str) -> float:
    """One unit of a printed number's last digit ("5.36" -> 0.01, "2.6e-05" -> 1e-06)."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (int(exponent or 0) - decimals)


def numbers_agree(committed: str, fresh: str, rel_tol: float) -> bool:
    """Two printed numbers within ``rel_tol`` or one unit of the committed last digit."""
    a, b = float(committed), float(fresh)
    if not (math.isfinite(a) and math.isfinite(b)):
        return committed == fresh
    tol = max(rel_tol * max(abs(a), abs(b)), last_digit_unit(committed) * (1 + 1e-9))
    return abs(a - b) <= tol


def cells_agree(committed: str, fresh: str, rel_tol: float) -> bool:
    """Same text outside the numbers, and every number within the tolerance."""
    if NUMBER.sub("#", committed) != NUMBER.sub("#", fresh):
        return False
    pairs = zip(NUMBER.findall(committed), NUMBER.findall(fresh), strict=True)
    return all(numbers_agree(a, b, rel_tol) for a, b in pairs)


def differences(
    committed: Sequence[str], fresh: Sequence[str], rel_tol: float = DEFAULT_REL_TOL
) -> Iterator[str]:
    """What differs between a committed table and a fresh one, one line each."""
    old, new = cells(committed), cells(fresh)
    if len(old) != len(new):
        yield f"{len(old) - 1} rows in the docs, {len(new) - 1} in the results"
        return
    header = new[0] if new else []
    for i, (row_old, row_new) in enumerate(zip(old, new, strict=True)):
        if len(row_old) != len(row_new):
            yield f"row {i}: {len(row_old)} cells in the docs, {len(row_new)} in the results"
            continue
        for j, (a, b) in enumerate(zip(row_old, row_new, strict=True)):
            if not cells_agree(a, b, rel_tol):
                where = "header" if i == 0 else f"row {i} '{row_new[0]}'"
                yield f"{where}, column '{header[j]}': docs '{a}', results '{b}'"


def replace_blocks(text: str, new: Mapping[int, tuple[str, list[str]]]) -> str:
    """The page with the blocks that begin at the given line indices replaced by
    (marker line, table lines)."""
    lines = text.split("\n")
    out, skip_to = [], -1
    ends = {b.begin: b.end for b in find_blocks(text)}
    for i, line in enumerate(lines):
        if i <= skip_to:
            continue
        if i in new:
            head, body = new[i]
            out += [head, *body, END]
            skip_to = ends[i]
        else:
            out.append(line)
    return "\n".join(out)
