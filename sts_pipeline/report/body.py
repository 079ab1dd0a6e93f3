"""The body in the report (issue 26, items 2-3): which body a subject's model used and why,
the identified values beside the table's, and the route difference judged out of sample.

* Body (per subject, in "Subjects and data"): the model JSON's ``body``, ``body_requested``
  and ``identification`` block (``dynamics/identify.py``): the identified body mass and the
  HAT's mass, s4, p4, J4, inertia about the hip and radius of gyration with their standard
  errors beside the table values, why the table was used where it was (the block's
  ``message``), the subject's pooled route difference (table body, out of sample, in sample)
  and the configured body mass against the plates' (events JSON ``body_mass_check``).
* The headline (inverse dynamics): RMS(bottom-up - top-down) per joint after seat-off judged
  with the body identified without the rise (invdyn JSON ``route_difference_out_of_sample``)
  where there is one, the table body's beside it and the in-sample figure labelled as what it
  is; flagged over the thresholds of the trial's ``route_difference`` (the same rule). A
  trial judged with a table body (not identified) shows its ``route_difference``: the table
  was not fitted to the trial. A figure draws the bars per joint.

Everything is read from the model, events and invdyn JSONs; old JSONs without these keys
give no Body block and the old headline table.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sts_pipeline.dynamics.routes import HEADLINE_JOINTS, ROUTE_GAP_NM
from sts_pipeline.report.collect import SubjectData
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import esc, fmt, table
from sts_pipeline.report.render import Markup, render

IDENTIFIED = "identified"
IN_SAMPLE_NOTE = "in sample: proves little, the body was fitted to it"
#: The identified quantities shown (key of the identification's ``values``, label, unit).
QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("body_mass_kg", "body mass M", "kg"),
    ("hat_mass_kg", "HAT mass m4", "kg"),
    ("hat_com_along_m", "s4: HAT centre of mass along the hip-head line", "m"),
    ("hat_com_across_m", "p4: HAT centre of mass across it (anterior +)", "m"),
    ("hat_inertia_kg_m2", "J4: HAT inertia about its centre of mass", "kg·m²"),
    ("hat_inertia_about_hip_kg_m2", "I4: HAT inertia about the hip", "kg·m²"),
    ("hat_radius_of_gyration_m", "HAT radius of gyration about its centre of mass", "m"),
)


def _num(v: Any) -> float:
    """A JSON number as float (NaN for null, text or a missing value)."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _triple(values: Mapping[str, Any] | None) -> str:
    """'hip / knee / ankle' of a per-joint dict, '–' without one."""
    if not isinstance(values, Mapping):
        return "–"
    return " / ".join(fmt(values.get(j)) for j in HEADLINE_JOINTS)


# --------------------------------------------------------------------- body section
def subject_html(s: SubjectData) -> str:
    """The subject's Body block (``templates/sections/body.html``): the body used and why,
    the identified values with their standard errors beside the table's, the pooled route
    difference, the configured mass against the plates', after the model JSON's warnings
    (values not measured, such as the thesis subject's b_x and b_y; segment lengths out of
    range). Only the warnings for a model JSON without ``body`` or ``identification``."""
    model = s.model or {}
    warnings = [str(w) for w in model.get("warnings") or []]
    ident = model.get("identification")
    if not isinstance(ident, Mapping):
        return render("sections/body.html", name=s.name, warnings=warnings, identification=None)
    body = str(model.get("body") or "–")
    used = bool(ident.get("used"))
    message = str(ident.get("message") or "")
    values = ident.get("values") if isinstance(ident.get("values"), Mapping) else {}
    table_values = ident.get("table_values")
    table_values = table_values if isinstance(table_values, Mapping) else {}
    se = ident.get("standard_errors")
    se = se if isinstance(se, Mapping) else {}
    values_table, fitted = "", ""
    if values and table_values:
        head = "identified ± standard error" if used else "identified (not used) ± standard error"
        rows = []
        for key, label, unit in QUANTITIES:
            v, t, e = _num(values.get(key)), _num(table_values.get(key)), _num(se.get(key))
            cell = fmt(v) + (f" ± {fmt(e)}" if np.isfinite(e) else "")
            rows.append([f"{label} [{unit}]", cell, fmt(t), fmt(v - t)])
        values_table = table(["quantity", head, f"table ({body_table(model)})",
                              "identified − table"], rows)  # fmt: skip
        rms = ident.get("rms_residual") if isinstance(ident.get("rms_residual"), Mapping) else {}
        rises = ident.get("rises") or []
        fitted = (
            f"Fitted on {ident.get('n_frames', '–')} frames of {len(rises)} rise(s) "
            f"({', '.join(map(str, rises))}); residual RMS: horizontal force "
            f"{fmt(rms.get('force_x_N'))} N, vertical force {fmt(rms.get('force_y_N'))} N, "
            f"moment {fmt(rms.get('moment_Nm', rms.get('hip_moment_Nm')))} N·m. No standard "
            "error for J4 and "
            "the radius of gyration: they combine correlated estimates."
        )
    identification = {
        "used": used,
        "identified": IDENTIFIED,
        "message": message,
        "body": body,
        "requested": str(model.get("body_requested") or body),
        # without a foot plate there is nothing to identify from: a note, not a warning
        "kind": "muted" if message.startswith("no foot-plate data") else "warn",
        "estimates": Markup(values_table),
        "fitted": fitted,
        "pooled": _pooled_text(ident),
        "mass": _mass_context(s),
    }
    return render("sections/body.html", name=s.name, warnings=warnings,
                  identification=identification)  # fmt: skip


def body_table(model: Mapping[str, Any]) -> str:
    """The table body's name ('de_leva' unless the model JSON says otherwise)."""
    body = str(model.get("body") or "")
    return body if body and body != IDENTIFIED else "de_leva"


def _pooled_text(ident: Mapping[str, Any]) -> str:
    """One line: the subject's route difference pooled over its rises, per body."""
    gap = ident.get("route_difference")
    if not isinstance(gap, Mapping):
        return ""
    pooled = gap.get("pooled_rms_Nm_per_side") or {}
    n_rises = len(gap.get("rises") or {})
    out = pooled.get("out_of_sample")
    out_text = (
        f"identified out of sample (each rise with the body identified from the others; "
        f"{gap.get('out_of_sample_rises', 0)} of {n_rises} rise(s) judged) {_triple(out)}"
        if isinstance(out, Mapping)
        else "no out-of-sample judgement (it needs two or more rises that identify a body)"
    )
    return (
        f"RMS(bottom-up − top-down) after seat-off, pooled over the subject's {n_rises} "
        f"rise(s), hip / knee / ankle [N·m per side]: table body {_triple(pooled.get('table'))}"
        f"; {out_text}; {IN_SAMPLE_NOTE}: {_triple(pooled.get('in_sample'))}."
    )


def _mass_context(s: SubjectData) -> dict[str, Any] | None:
    """The configured body mass against the plates' per trial (``body_mass_check``); None
    without a trial."""
    from sts_pipeline.report.checks import mass_check, unchecked_reason

    model = s.model or {}
    configured = model.get("mass_kg_configured", s.settings.get("body_mass_kg"))
    rows = []
    for name, t in s.trials.items():
        check = mass_check(t.events, t.invdyn_summary)
        if check is None:
            rows.append([name, "–", "–", fmt(_num(configured)), "–", unchecked_reason(s.settings)])
            continue
        plates, se = _num(check.get("plates_kg")), _num(check.get("plates_se_kg"))
        source = str(check.get("source") or "").replace("_", " ")
        rows.append(
            [
                name,
                fmt(plates) + (f" ± {fmt(se)}" if np.isfinite(se) else ""),
                (source or "–") if np.isfinite(plates) else "–",
                fmt(_num(check.get("given_kg", configured))),
                fmt(_num(check.get("difference_pct"))),
                ("⚠ over the threshold" if check.get("warning") else "")
                or str(check.get("reason") or ""),
            ]
        )
    if not rows:
        return None
    header = ["trial", "plates [kg] ± SE", "from", "configured [kg]", "difference [%]", "note"]
    return {
        "configured": fmt(_num(configured)),
        "used": fmt(_num(model.get("mass_kg"))),
        "table": Markup(table(header, rows, left=1)),
    }


# --------------------------------------------------------------------- headline
@dataclass(frozen=True)
class Headline:
    """One trial's headline route difference.

    Attributes
    ----------
    where : "subject / trial"
    judged_with : the body the headline figure is judged with, in words
    rms : per headline joint, the headline RMS(bottom-up - top-down) [N m per side]
    threshold : per headline joint, the threshold [N m per side]
    table : the table body's RMS where the trial was identified (else None)
    in_sample : the in-sample RMS where the body was identified (else None)
    out_of_sample : whether ``rms`` is the out-of-sample figure
    """

    where: str
    judged_with: str
    rms: Mapping[str, float | None]
    threshold: Mapping[str, float]
    table: Mapping[str, float | None] | None
    in_sample: Mapping[str, float | None] | None
    out_of_sample: bool

    def flagged(self, joint: str) -> bool:
        """Whether the headline figure of ``joint`` is over its threshold."""
        return _over(self.rms.get(joint), self.threshold[joint])

    def table_text(self) -> str:
        """'hip / knee / ankle' of the table body, and which of them are over the threshold."""
        over = [j for j in HEADLINE_JOINTS if _over((self.table or {}).get(j), self.threshold[j])]
        return _triple(self.table) + (f"; over at {', '.join(over)}" if over else "")


def _over(value: Any, threshold: float) -> bool:
    v = _num(value)
    return bool(np.isfinite(v) and v > threshold)


def headline(where: str, js: Mapping[str, Any]) -> Headline | None:
    """The trial's headline from its invdyn JSON (None without ``route_difference``)."""
    gap = js.get("route_difference")
    if not isinstance(gap, Mapping):
        return None
    thr_js = gap.get("threshold_Nm_per_side") or {}
    thr = {j: _num(thr_js.get(j, ROUTE_GAP_NM)) for j in HEADLINE_JOINTS}
    rms_in = {j: (gap.get("rms_Nm_per_side") or {}).get(j) for j in HEADLINE_JOINTS}
    oos = js.get("route_difference_out_of_sample")
    body = str(js.get("body") or "")
    if isinstance(oos, Mapping):
        out = oos.get("out_of_sample_rms_Nm_per_side")
        n = len(oos.get("rises") or {})
        table_rms = oos.get("table_rms_Nm_per_side")
        if isinstance(out, Mapping):
            return Headline(where, f"identified body, out of sample ({n} rise(s))",
                            {j: out.get(j) for j in HEADLINE_JOINTS}, thr, table_rms, rms_in,
                            True)  # fmt: skip
        return Headline(where, "identified body: no out-of-sample judgement (no other rise "
                        "identified a body)", dict.fromkeys(HEADLINE_JOINTS), thr, table_rms,
                        rms_in, False)  # fmt: skip
    if body == IDENTIFIED:  # identified, but the invdyn JSON has no out-of-sample block
        return Headline(where, "identified body: no out-of-sample judgement",
                        dict.fromkeys(HEADLINE_JOINTS), thr, None, rms_in, False)  # fmt: skip
    judged = f"{body} table body (not fitted to the trial)" if body else ""
    return Headline(where, judged, rms_in, thr, rms_in if body else None, None, False)


def headlines(ctx: Context) -> Iterator[Headline]:
    """The headline of every trial with a ``route_difference``, subject by subject."""
    for s in ctx.subjects:
        for name, t in s.trials.items():
            h = headline(f"{s.name} / {name}", (t.invdyn_summary or {}) if t else {})
            if h is not None:
                yield h


def headline_cells(h: Headline) -> list:
    """The headline's per-joint cells, 'X (≤ thr)', class 'bad' and 'over' when flagged."""
    cells = []
    for j in HEADLINE_JOINTS:
        text = f"{fmt(h.rms.get(j))} (≤ {fmt(h.threshold[j])})"
        cells.append((esc(f"{text} over"), "bad") if h.flagged(j) else (esc(text), ""))
    return cells


def route_bars(rows: Sequence[Headline], path: Path) -> None:
    """Bars per joint: the table body's and the identified body's (out of sample) RMS
    difference, the threshold as a black tick; one panel per trial."""
    from sts_pipeline.report import figures as rf

    n = len(rows)
    ncols = min(n, 4)
    nrows = math.ceil(n / ncols)
    fig, axes = rf._new(nrows, ncols, width=3.2 * ncols + 1.6, row_height=2.4)
    x = np.arange(len(HEADLINE_JOINTS))
    w = 0.38
    for k, ax in enumerate(np.ravel(axes)):
        if k >= n:
            ax.set_visible(False)
            continue
        h = rows[k]
        tab = [_num((h.table or {}).get(j)) for j in HEADLINE_JOINTS]
        out = [_num(h.rms.get(j)) for j in HEADLINE_JOINTS]
        thr = [h.threshold[j] for j in HEADLINE_JOINTS]
        ax.bar(x - w / 2, np.nan_to_num(tab), w, color="0.65", label="table body")
        over = np.array([h.flagged(j) for j in HEADLINE_JOINTS])
        for sel, color, label in (
            (~over, rf.PALETTE[0], "identified body, out of sample"),
            (over, rf.PALETTE[1], "over the threshold"),
        ):
            if sel.any():
                ax.bar(x[sel] + w / 2, np.nan_to_num(out)[sel], w, color=color, label=label)
        ax.hlines(thr, x - 0.45, x + 0.45, colors="k", linewidth=1.4, label="threshold")
        ax.set_xticks(x, HEADLINE_JOINTS)
        ax.set_title(h.where, fontsize=9)
        if k % ncols == 0:
            ax.set_ylabel("RMS(bottom-up − top-down)\n[N·m]")
    rf._legend_once(fig, axes)
    rf._save(fig, path)


def route_gap_table(ctx: Context) -> str:
    """The headline table: RMS(bottom-up - top-down) per joint after seat-off against its
    threshold, flagged when over: judged out of sample where the body was identified (invdyn
    JSON ``route_difference_out_of_sample``, ``report/body.py``), with the table body's and
    the in-sample figure beside it; else the trial's ``route_difference``."""
    from sts_pipeline.dynamics.routes import HEADLINE_JOINTS

    rows = list(headlines(ctx))
    thresholds = set()
    for s in ctx.subjects:
        for t in s.trials.values():
            gap = (t.invdyn_summary or {}).get("route_difference")
            if isinstance(gap, Mapping):
                thresholds.add(str(gap.get("threshold_rule", "")))
    # the new table where any trial names its body (invdyn JSONs since issue 26)
    identified = any(h.judged_with for h in rows)
    context = {
        "thresholds": "; ".join(sorted(thresholds)) or "none",
        "identified": any(h.table is not None or h.in_sample is not None for h in rows),
        "in_sample": IN_SAMPLE_NOTE,
        "table": "",
        "figure": "",
    }
    if not rows:
        return render("sections/route_gaps.html", **context)
    if not identified:
        context["table"] = Markup(table(
            ["trial", *(f"{j}: RMS [N·m] (threshold)" for j in HEADLINE_JOINTS)],
            [[h.where, *headline_cells(h)] for h in rows],
            left=1,
        ))  # fmt: skip
        return render("sections/route_gaps.html", **context)
    joints = " / ".join(HEADLINE_JOINTS)
    context["table"] = Markup(table(
        [
            "trial",
            "judged with",
            *(f"{j}: RMS [N·m] (threshold)" for j in HEADLINE_JOINTS),
            f"table body: {joints} [N·m]",
            f"{IN_SAMPLE_NOTE}: {joints} [N·m]",
        ],
        [
            [
                h.where,
                h.judged_with,
                *headline_cells(h),
                (esc(h.table_text()), "muted"),
                (esc(_triple(h.in_sample)), "muted"),
            ]
            for h in rows
        ],
        left=2,
    ))  # fmt: skip
    bars = [h for h in rows if h.out_of_sample and h.table is not None]
    if bars:
        context["figure"] = Markup(ctx.fig(
            "route_difference_out_of_sample.png",
            "RMS(bottom-up − top-down) after seat-off per joint and trial, N·m per side: the "
            "table body (grey) and the identified body judged out of sample (each rise with "
            "the body identified from the subject's other rises; red where over the "
            "threshold), the threshold as a black line.",
            lambda p, r=tuple(bars): route_bars(r, p),
        ))  # fmt: skip
    return render("sections/route_gaps.html", **context)
