"""The two verdicts of a run on the page: short in a table cell, in full beside the table.

summary.csv carries ``verdict`` (combined: ``plausible`` only when both hold),
``verdict_possible`` and ``verdict_reproduces`` with their reasons joined by "; "
(``summary.run_verdict``). A table cell shows the combined verdict, then one line per
verdict with a mark (✔ holds, ✘ does not) and its first reason shortened to what it found
("hip extended to -38.2 deg", without its limit), "+n" for further reasons and a footnote
number; the footnote list under the table has every reason with its limit
(docs/report.md, "Verdicts"). A row from a JSON before the two verdicts shows its one
verdict the same way.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from sts_pipeline.report.render import Cell, render
from sts_pipeline.report.text import cell_text

#: (summary.csv column, the value that holds) of the two verdicts, in display order.
PARTS: tuple[tuple[str, str], ...] = (
    ("verdict_possible", "possible"),
    ("verdict_reproduces", "reproduces"),
)


def split_reasons(text: Any) -> list[str]:
    """The reasons of a summary.csv reasons cell (joined by "; ")."""
    return [r for r in cell_text(text).split("; ") if r]


def short_reason(reason: str) -> str:
    """A reason without its parenthesised limit: "hip extended to -38.2 deg"."""
    return reason.split(" (", 1)[0]


def _summary_line(reasons: Sequence[str]) -> str:
    """The first reason shortened, and "+n" for the others."""
    if not reasons:
        return ""
    more = f" +{len(reasons) - 1}" if len(reasons) > 1 else ""
    return short_reason(reasons[0]) + more


def parts(row: Mapping[str, Any]) -> list[tuple[str, bool, list[str]]]:
    """(verdict, holds, reasons) of each of the two verdicts the row has (none for a row
    from before them)."""
    out = []
    for col, good in PARTS:
        value = cell_text(row.get(col))
        if value:
            out.append((value, value == good, split_reasons(row.get(f"{col}_reasons"))))
    return out


def has_reasons(row: Mapping[str, Any]) -> bool:
    return bool(split_reasons(row.get("verdict_reasons")))


def cell(row: Mapping[str, Any], note: int | None = None, prefix: str = "") -> Any:
    """The verdict cell of a comparison-table row: (``Cell`` of the ``verdict`` macro of
    ``templates/cells.html``, css class), "–" for a run without a verdict, "" for a thesis
    row; ``note`` the footnote number of its full reasons (its anchor ``why-<prefix><note>``)."""
    verdict = cell_text(row.get("verdict"))
    if not verdict:
        return "–" if row.get("status") != "reference" else ""
    both = parts(row)
    short, lines = "", []
    if verdict == "failed" or not both:
        short = _summary_line(split_reasons(row.get("verdict_reasons")))
    else:
        lines = [
            (value, holds, f": {_summary_line(reasons)}" if reasons else "")
            for value, holds, reasons in both
        ]
    args = {"verdict": verdict, "short": short, "parts": lines, "note": note, "prefix": prefix}
    return (Cell("verdict", args), f"{verdict} l")


def notes_html(notes: Sequence[tuple[int, Mapping[str, Any]]], prefix: str = "") -> str:
    """The footnote list of the verdict reasons in full: (number, summary row) each."""
    if not notes:
        return ""
    items = []
    for number, row in notes:
        where = " / ".join(
            x for x in (cell_text(row.get("subject")), cell_text(row.get("trial"))) if x
        )
        items.append((number, row.get("variant"), where, full_text(row)))
    return render("verdict_notes.html", prefix=prefix, notes=items)


def full_text(row: Mapping[str, Any]) -> str:
    """Every reason of both verdicts with its limit: "possible · deviates: hip angle error
    up to 99.2 deg (limit 10 deg); ..."; the combined verdict and its reasons for a failed
    run or a row from before the two verdicts."""
    both = parts(row)
    verdict = cell_text(row.get("verdict"))
    if verdict == "failed" or not both:
        reasons = split_reasons(row.get("verdict_reasons"))
        return verdict + (": " + "; ".join(reasons) if reasons else "")
    return " · ".join(
        f"{value}: {'; '.join(reasons)}" if reasons else value for value, _, reasons in both
    )


def glance_text(row: Mapping[str, Any]) -> str:
    """The two verdicts in one line for "At a glance": "possible ✔, deviates ✘ (hip
    angle error up to 99.0 deg +1)"; the combined verdict for a row from before them."""
    both = parts(row)
    if not both:
        verdict = cell_text(row.get("verdict"))
        short = _summary_line(split_reasons(row.get("verdict_reasons")))
        return f"{verdict} ({short})" if short else verdict
    return ", ".join(
        f"{value} {'✔' if holds else '✘'}" + (f" ({_summary_line(reasons)})" if reasons else "")
        for value, holds, reasons in both
    )
