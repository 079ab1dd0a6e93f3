"""HTML of the report: the section list, tables, figure placeholders, the page.

The page skeleton, tables, their laid-out cells (``render.Cell``: a macro of
``templates/cells.html`` that ``table.html`` calls) and figure blocks are templates
(``render``, ``templates/``); this module computes the rows and cells. Figures are
collected as jobs while the sections are written (``FigurePlan``), run afterwards, and
their placeholders replaced by ``<figure>`` blocks or by the reason they failed.
"""

from __future__ import annotations

import html
import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline import __version__
from sts_pipeline.metrics import JOINT_ANGLE_NAMES
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.report import verdicts
from sts_pipeline.report.render import Cell, Markup, macro, render
from sts_pipeline.report.summary import thesis_row_for
from sts_pipeline.report.text import cell_text, esc, is_missing

log = logging.getLogger(__name__)


@dataclass
class FigurePlan:
    """Figure jobs collected while the page is built, run afterwards with progress."""

    out_dir: Path
    jobs: list[tuple[str, str, Callable[[Path], None]]] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)

    def add(
        self, filename: str, caption: str, func: Callable[[Path], None], *, alt: str = ""
    ) -> str:
        self.jobs.append((filename, caption, func))
        return f"<!--FIG:{filename}|{html.escape(alt or caption, quote=True)}-->"

    def run(self) -> None:
        n = len(self.jobs)
        (self.out_dir / "figures").mkdir(parents=True, exist_ok=True)
        for k, (filename, _caption, func) in enumerate(self.jobs, start=1):
            log.info("figure %d/%d: %s", k, n, filename)
            try:
                func(self.out_dir / "figures" / filename)
            except Exception as exc:  # a figure must never take the whole report down
                log.warning("figure %s failed: %s: %s", filename, type(exc).__name__, exc)
                self.failed[filename] = f"{type(exc).__name__}: {exc}"

    def substitute(self, page: str) -> str:
        for filename, caption, _ in self.jobs:
            token_start = f"<!--FIG:{filename}|"
            i = page.find(token_start)
            if i < 0:
                continue
            j = page.find("-->", i)
            alt = page[i + len(token_start) : j]
            block = render(
                "figure.html",
                filename=filename,
                alt=Markup(alt),  # escaped when the placeholder was written
                caption=Markup(caption),
                failed=self.failed.get(filename),
            )
            page = page[:i] + block + page[j + 3 :]
        return page


def table_context(
    headers: Sequence[str],
    rows: Sequence[Sequence[Any]],
    *,
    left: int = 1,
    row_classes: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The context of ``templates/table.html`` (``headers``, ``rows``): the first ``left``
    columns left-aligned; a cell is a value (escaped, "–" where missing) or ``(content, css
    class[, colspan])`` with HTML or a ``render.Cell`` (laid out by its macro) as content."""
    heads = [("l" if k < left else "", h) for k, h in enumerate(headers)]
    body = []
    for r, row in enumerate(rows):
        cells = []
        for k, cell in enumerate(row):
            if isinstance(cell, tuple):
                css = f"{cell[1]}{' l' if k < left else ''}"
                content = cell[0] if isinstance(cell[0], Cell) else Markup(cell[0])
                cells.append((css, content, cell[2] if len(cell) > 2 else None))
            else:
                shown = "–" if is_missing(cell) else cell
                cells.append(("l" if k < left else "", shown, None))
        body.append((row_classes[r] if row_classes else "", cells))
    return {"headers": heads, "rows": body}


def table(
    headers: Sequence[str],
    rows: Sequence[Sequence[Any]],
    *,
    left: int = 1,
    row_classes: Sequence[str] | None = None,
) -> str:
    """The HTML of a table (``templates/table.html``, ``table_context``)."""
    return render("table.html", **table_context(headers, rows, left=left, row_classes=row_classes))


def fmt(v: Any, digits: int = 3) -> str:
    """A number for a cell, "–" (en dash) where there is none (None, NaN, pd.NA, inf)."""
    if is_missing(v) or (isinstance(v, float | np.floating) and not np.isfinite(v)):
        return "–"
    if isinstance(v, float | np.floating):
        a = abs(v)
        if a != 0 and a >= 1e5:
            return f"{v:.4g}"
        if a != 0 and a < 1e-3:
            return f"{v:.2g}"
        return f"{v:.{digits}g}" if a < 100 else f"{v:.0f}"
    return str(v)


def skip_html(text: str) -> str:
    """A skip line (the ``skip`` macro of ``templates/macros.html``) for a helper that returns
    a fragment outside any template (``Context.status_line``, the Moco figures)."""
    return macro("macros.html", "skip", text=text)


# Display columns of the comparison table: header, summary columns, scale, thesis comparison.
DISPLAY = (
    (
        "max joint-angle err. ankle / knee / hip [deg]",
        tuple(f"{j}_angle_err_max_rad" for j in JOINT_ANGLE_NAMES),
        180 / math.pi,
    ),
    ("max link-angle err. [deg]", ("angle_err_max_rad",), 180 / math.pi),
    ("RMS link-angle err. [deg]", ("angle_err_rms_rad",), 180 / math.pi),
    ("max rate err. [deg/s]", ("rate_err_max_rad_s",), 180 / math.pi),
    ("max acc. err. [deg/s²]", ("acc_err_max_rad_s2",), 180 / math.pi),
    ("head pos. err. max / RMS [mm]", ("head_pos_err_max_m", "head_pos_err_rms_m"), 1e3),
    ("head x dev. max [mm]", ("head_x_dev_max_m",), 1e3),
    ("orientation err. max [deg]", ("head_phi_err_max_rad",), 180 / math.pi),
    (
        "e2 max hip / knee / ankle [N·m/side]",
        tuple(f"e2_max_{j}_Nm_per_side" for j in JOINT_NAMES[:3]),
        1.0,
    ),
    (
        "e3 max hip / knee / ankle [N·m/side]",
        tuple(f"e3_max_{j}_Nm_per_side" for j in JOINT_NAMES[:3]),
        1.0,
    ),
    (
        "peak τ hip / knee / ankle [N·m/side]",
        tuple(f"peak_tau_{j}_Nm_per_side" for j in JOINT_NAMES[:3]),
        1.0,
    ),
    (
        "peak τ hip / knee / ankle [N·m/kg per side]",
        tuple(f"peak_tau_{j}_Nm_per_kg_per_side" for j in JOINT_NAMES[:3]),
        1.0,
    ),
    ("compute time [s]", ("compute_time_s",), 1.0),
    ("real-time factor [sim. s / compute s]", ("real_time_factor",), 1.0),
)
# A displayed column judged against another thesis column: the thesis's 2 deg is of link
# angles (its "joint angles" are the phi_i from the vertical); our joint angles must meet it.
_JUDGED_AGAINST = {f"{j}_angle_err_max_rad": "angle_err_max_rad" for j in JOINT_ANGLE_NAMES}
#: Order of the verdicts in the table: plausible runs first.
VERDICT_ORDER = {"plausible": 0, "implausible": 1, "failed": 2, "": 3}
_NOT_JUDGED = {
    "peak_tau_hip_Nm_per_side",
    "peak_tau_knee_Nm_per_side",
    "peak_tau_ankle_Nm_per_side",
    *(f"peak_tau_{j}_Nm_per_kg_per_side" for j in JOINT_NAMES[:3]),
    "head_pos_err_rms_m",
    "real_time_factor",
}


def display_cells(row: Mapping[str, Any], *, judge: bool) -> list[Any]:
    """The DISPLAY cells of a summary row; with ``judge``, a cell meeting the thesis's figure
    for the same method is green and one missing it red, except that an implausible or failed
    run is never shown as meeting a thesis figure (its cells stay uncoloured or red)."""
    ref = thesis_row_for(row) if judge else None
    credible = cell_text(row.get("verdict")) in ("plausible", "")
    cells: list[Any] = []
    for _, cols, scale in DISPLAY:
        vals = [row.get(c, math.nan) for c in cols]
        text = " / ".join(
            fmt(scale * float(v)) if v is not None and np.isfinite(float(v)) else "–" for v in vals
        )
        cls = ""
        if ref is not None:
            verdicts = []
            for c, v in zip(cols, vals, strict=True):
                rv = ref.get(_JUDGED_AGAINST.get(c, c))
                if c in _NOT_JUDGED or rv is None or v is None or not np.isfinite(float(v)):
                    continue
                verdicts.append(float(v) <= float(rv) * (1 + 1e-9))
            if verdicts:
                cls = "good" if all(verdicts) and credible else "" if all(verdicts) else "bad"
        cells.append((esc(text), cls) if cls else text)
    return cells


def window_phrase(start_reason: str, chair_force: str) -> str:
    """Why a run's window starts where it does, in words (``supported_window``'s tokens)."""
    if start_reason == "seat_off_no_chair_force":
        return "from seat-off: no chair force"
    if start_reason.endswith("_after_seat_off"):
        return "after seat-off: no chair force"
    if "_chair_model_" in start_reason:
        cap = start_reason.split("_chair_model_")[0].replace("_", " ")
        return f"from the {cap}, chair force modelled ({chair_force or 'contact law'})"
    if start_reason == "no_seat_off_event_unchecked":
        return "no seat-off event: support not checked"
    return "start not explained (older run file)"


def window_cell(row: Mapping[str, Any]) -> Any:
    """The run's window [s] and why it starts there (summary.csv ``WINDOW_COLUMNS``)."""
    start, end = row.get("window_start_s"), row.get("window_end_s")
    if row.get("status") == "reference" or start is None or not np.isfinite(float(start)):
        return "" if row.get("status") == "reference" else "–"
    why = window_phrase(cell_text(row.get("window_start_reason")),
                        cell_text(row.get("window_chair_force")))  # fmt: skip
    return (Cell("window", {"span": f"{fmt(float(start))}–{fmt(float(end))}", "why": why}), "l")


def verdict_cell(row: Mapping[str, Any], note: int | None = None, prefix: str = "") -> Any:
    """The verdicts, short, with footnote ``note`` (``sts_pipeline.report.verdicts.cell``)."""
    return verdicts.cell(row, note, prefix)


def sort_by_verdict(summary: pd.DataFrame) -> pd.DataFrame:
    """Rows grouped by subject and trial (first appearance), plausible runs first, then
    implausible, failed and runs without a result; the thesis rows last (stable)."""
    if summary.empty:
        return summary
    where = summary["subject"].astype(str) + "/" + summary["trial"].astype(str)
    first = {w: k for k, w in reversed(list(enumerate(where)))}
    key = pd.DataFrame(
        {
            "thesis": (summary["status"] == "reference").astype(int),
            "where": where.map(first),
            "verdict": summary.get("verdict", pd.Series("", index=summary.index)).map(
                lambda v: VERDICT_ORDER.get(v if isinstance(v, str) else "", 3)
            ),
        },
        index=summary.index,
    )
    order = key.sort_values(["thesis", "where", "verdict"], kind="stable").index
    return summary.loc[order]


def comparison_table_html(summary: pd.DataFrame, *, compact: bool = False) -> str:
    """The comparison table; ``compact`` folds the runs without result into one row per trial.
    Verdict cells are short; their reasons in full are a footnote list under the table."""
    headers = ["method / variant", "subject / trial", "window [s]", "verdict",
               *(d[0] for d in DISPLAY)]  # fmt: skip
    rows, classes, notes = [], [], []
    prefix = "g" if compact else "c"
    n_metrics = len(DISPLAY) + 2
    folded: dict[str, list[str]] = {}
    for row in sort_by_verdict(summary).to_dict("records"):
        subject, trial = cell_text(row["subject"]), cell_text(row["trial"])
        where = f"{subject} / {trial}" if subject else "thesis"
        if row["status"] in ("ok", "reference"):
            cells = display_cells(row, judge=row["status"] == "ok")
            note = len(notes) + 1 if verdicts.has_reasons(row) else None
            if note:
                notes.append((note, row))
            rows.append(
                [row["variant"], where, window_cell(row), verdict_cell(row, note, prefix), *cells]
            )
            verdict = cell_text(row.get("verdict"))
            classes.append("ref" if row["status"] == "reference" else verdict)
        elif compact:
            folded.setdefault(where, []).append(f"{row['variant']} ({row['status']})")
        else:
            msg = f"{row['status']}: {cell_text(row['reason']) or 'no reason recorded'}"
            rows.append([row["variant"], where, (Cell("muted", {"text": msg}), "l", n_metrics)])
            classes.append("na")
    for where, names in folded.items():
        line = f"no result for {len(names)} run(s): " + "; ".join(names)
        rows.append(["(runs without result)", where, (esc(line), "l", n_metrics)])
        classes.append("na")
    return table(headers, rows, left=2, row_classes=classes) + verdicts.notes_html(notes, prefix)


def page(title: str, sections: Sequence[tuple[str, str, str]], subjects: Sequence[str]) -> str:
    """The whole page: header, navigation and the sections, each (id, title, its HTML)."""
    return (
        render(
            "page.html",
            title=title,
            who=", ".join(subjects),
            version=__version__,
            sections=[(sid, name, Markup(body)) for sid, name, body in sections],
        )
        + "\n"
    )
