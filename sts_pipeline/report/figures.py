"""Figures of the comparison report (matplotlib, Agg backend, one style throughout).

Every function takes tables and arrays in SI units (radians, metres, N.m), converts
for display only (degrees, millimetres, % body weight), writes one PNG (or GIF) to
``path`` and returns nothing. Axis labels carry units; torques are labelled as
generalised forces (Gamma, both sides) or physical joint torques per side, with
the extension-positive sign convention of ``FourLinkModel.joint_torques_extension_positive``
(hip extension, knee extension, ankle plantarflexion, toe positive).

The thesis figures each function mirrors are named in its docstring.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from sts_pipeline.io.torques import e3_reference, reported_torques  # noqa: E402
from sts_pipeline.model.joints import (  # noqa: E402
    EXTENSION_SIGN_BY_JOINT,
    JOINT_NAMES,
)
from sts_pipeline.report.marks import TimeMarks, mark_events  # noqa: E402
from sts_pipeline.report.motion import column  # noqa: E402
from sts_pipeline.report.units import (  # noqa: E402
    CLINICAL_ROWS,
    add_per_kg_axis,
    clinical_angles,
    clinical_reference,
    foot_flat_angle,
)
from sts_pipeline.signal import interp_within  # noqa: E402

JOINT_LABEL = {
    "hip": "hip extension",
    "knee": "knee extension",
    "ankle": "ankle plantarflexion",
    "toe": "virtual toe",
}
LINK_LABEL = {1: "φ1 foot", 2: "φ2 shank", 3: "φ3 thigh", 4: "φ4 HAT"}
LINK_ORDER = (4, 3, 2, 1)  # top to bottom as in the thesis figures (hip ... toe)

REF_STYLE = {"color": "0.35", "linestyle": "--", "linewidth": 1.6}
PALETTE = ("#1b6ac9", "#d1495b", "#2e8b57", "#e69f00", "#7b3fa0", "#00a3a3", "#8c564b")

STYLE = {
    "font.size": 11,
    "axes.titlesize": 11,
    "axes.labelsize": 10.5,
    "legend.fontsize": 9,
    "xtick.labelsize": 9.5,
    "ytick.labelsize": 9.5,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.6,
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "savefig.bbox": "tight",
}


def _deg(x) -> np.ndarray:
    return np.rad2deg(np.asarray(x, dtype=float))


def _save(fig: plt.Figure, path: Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def _new(nrows: int, ncols: int, *, width: float = 11.0, row_height: float = 2.3, **kw):
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(
            nrows, ncols, figsize=(width, row_height * nrows + 0.6), squeeze=False, **kw
        )
    return fig, axes


def _finish_over_time(fig, axes, path: Path) -> None:
    """Time axis labels under the bottom row, one legend, write the file."""
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    _legend_once(fig, axes)
    _save(fig, path)


def _legend_once(fig, axes) -> None:
    """One legend above the panels, from every labelled line (no duplicates)."""
    handles, labels = [], []
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels and not lab.startswith("_"):
                handles.append(h)
                labels.append(lab)
    if not handles:
        fig.tight_layout()
        return
    width_in, height_in = fig.get_size_inches()
    chars = width_in * 100 / 7.5  # legend characters that fit on one line
    ncol = int(max(1, min(len(labels), chars // (max(len(x) for x in labels) + 7))))
    rows = -(-len(labels) // ncol)
    top = 1.0 - (0.28 * rows + 0.12) / height_in
    fig.legend(
        handles, labels, loc="upper center", ncol=ncol, frameon=False, bbox_to_anchor=(0.5, 1.0)
    )
    fig.tight_layout(rect=(0, 0, 1, top))


# --------------------------------------------------------------------- at a glance
def comparison_bars(summary: pd.DataFrame, path: Path) -> None:
    """Max joint-angle error, max head-position error and compute time per method; the bars
    of an implausible run are hatched, a failed run has none."""
    rows = summary[summary["status"] == "ok"]
    several = rows["subject"].nunique() > 1
    labels = [
        f"{r.subject}/{r.trial}: {r.variant}" if several else f"{r.trial}: {r.variant}"
        for r in rows.itertuples()
    ]
    fig, axes = _new(1, 3, row_height=0.32 * max(len(rows), 4) + 0.8, width=12.5, sharey=True)
    y = np.arange(len(rows))
    quantities = (
        ("joint_angle_err_max_rad", "max joint-angle error [deg]", _deg),
        ("head_pos_err_max_m", "max head-position error [mm]", lambda v: 1e3 * v),
        ("compute_time_s", "compute time [s]", lambda v: v),
    )
    for ax, (col, label, conv) in zip(axes[0], quantities, strict=True):
        vals = conv(rows[col].to_numpy(dtype=float)) if col in rows else np.full(len(rows), np.nan)
        bars = ax.barh(
            y, np.nan_to_num(vals), color=[PALETTE[i % len(PALETTE)] for i in range(len(rows))]
        )
        verdicts = rows["verdict"] if "verdict" in rows else pd.Series("", index=rows.index)
        for bar, verdict in zip(bars, verdicts, strict=True):
            if verdict == "implausible":
                bar.set_hatch("///")
                bar.set_alpha(0.6)
        for yi, v in zip(y, vals, strict=True):
            ax.text(0, yi, "  n/a" if not np.isfinite(v) else "", va="center", fontsize=8)
        ax.set_xlabel(label)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
        pos = vals[np.isfinite(vals) & (vals > 0)]
        if pos.size and pos.max() / pos.min() > 100.0:  # log only across decades
            ax.set_xscale("log")
    axes[0][0].set_yticks(y, labels)
    axes[0][0].invert_yaxis()
    fig.tight_layout()
    _save(fig, path)


# --------------------------------------------------------------------- measurement
def segment_lengths(
    trials: Sequence[tuple[str, pd.DataFrame, float]],
    model_lengths_m: Mapping[str, float],
    path: Path,
) -> None:
    """Shank and thigh length over time per trial, aligned at seat-off (thesis fig. 3.4)."""
    fig, axes = _new(2, 1, width=9.0, row_height=2.6, sharex=True)
    for ax, seg in zip(axes[:, 0], ("thigh", "shank"), strict=True):
        for k, (label, table, seat_off) in enumerate(trials):
            y = column(table, f"{seg}_length_m")
            if y is None:
                continue
            t = table["time_s"].to_numpy() - (seat_off if np.isfinite(seat_off) else 0.0)
            ax.plot(t, 1e3 * y, color=PALETTE[k % len(PALETTE)], linewidth=1.0, label=label)
        if seg in model_lengths_m:
            ax.axhline(
                1e3 * model_lengths_m[seg],
                color="k",
                linewidth=1.8,
                label="model length (mean over trials)",
            )
        mark_events(ax, 0.0)  # the clocks are aligned at seat-off
        ax.set_ylabel(f"{seg} length [mm]")
    axes[-1, 0].set_xlabel("time from seat-off [s]")
    _legend_once(fig, axes)
    _save(fig, path)


def measured_angles(trials: Sequence[tuple[str, pd.DataFrame, float]], path: Path) -> None:
    """Measured clinical joint angles of every trial (``units.CLINICAL_ROWS``), aligned at
    seat-off."""
    fig, axes = _new(2, 2, width=11.0, row_height=2.5, sharex=True)
    for k, (label, table, seat_off) in enumerate(trials):
        a = clinical_angles(table, foot_flat_angle(table))
        if a is None:
            continue
        t = table["time_s"].to_numpy() - (seat_off if np.isfinite(seat_off) else 0.0)
        for ax, (key, _) in zip(axes.ravel(), CLINICAL_ROWS, strict=True):
            ax.plot(t, _deg(a[key]), color=PALETTE[k % len(PALETTE)], linewidth=1.1, label=label)
    for ax, (_, name) in zip(axes.ravel(), CLINICAL_ROWS, strict=True):
        mark_events(ax, 0.0)  # the clocks are aligned at seat-off
        ax.set_ylabel(name)
    for ax in axes[-1]:
        ax.set_xlabel("time from seat-off [s]")
    _legend_once(fig, axes)
    _save(fig, path)


# ------------------------------------------------------------------------- contact
def contact_time(
    mean: pd.DataFrame,
    models: Mapping[str, tuple[np.ndarray, np.ndarray]],
    body_weight_n: float,
    path: Path,
) -> None:
    """Mean chair force +- SD with the fitted laws over time, and the ratios (fig. 3.11, 3.14).

    ``models`` maps a label to (F_bx, F_by) [N] evaluated on ``mean``'s rows.
    """
    t = mean["time_from_seat_off_s"].to_numpy()
    fig, axes = _new(3, 2, width=11.5, row_height=2.2, sharex=True)
    for c, (force, ratio, rate, name) in enumerate(
        (("Fby", "lambda_mean", "dlambda_mean_1_s", "λ"), ("Fbx", "eta_mean", "deta_mean_1_s", "η"))
    ):
        ax = axes[0, c]
        m = 100 * mean[f"{force}_mean_N"].to_numpy() / body_weight_n
        s = 100 * mean[f"{force}_std_N"].to_numpy() / body_weight_n
        ax.fill_between(t, m - s, m + s, color="0.85", label="measured ± SD")
        ax.plot(t, m, color="0.3", label="measured mean")
        for k, (label, (fx, fy)) in enumerate(models.items()):
            f = fy if force == "Fby" else fx
            ax.plot(
                t,
                100 * np.asarray(f) / body_weight_n,
                color=PALETTE[k + 1],
                linestyle=("--", "-.", ":")[k % 3],
                label=label,
            )
        ax.set_ylabel(f"F_{force[1:]} [% BW]")
        ax.set_title("vertical contact force" if force == "Fby" else "horizontal contact force")
        axes[1, c].plot(t, mean[ratio], color=PALETTE[0])
        axes[1, c].set_ylabel(f"{name} [-]")
        if rate in mean:
            axes[2, c].plot(t, mean[rate], color=PALETTE[0])
        axes[2, c].set_ylabel(f"d{name}/dt [1/s]")
        axes[2, c].set_xlabel("time from seat-off [s]")
        for r in range(3):
            mark_events(axes[r, c], 0.0)
    _legend_once(fig, axes)
    _save(fig, path)


def contact_ratio(
    mean: pd.DataFrame,
    curves: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
    body_weight_n: float,
    path: Path,
) -> None:
    """Chair force over the stretch / displacement ratio (thesis fig. 3.12, 3.15-3.17).

    ``curves`` maps a label to (lambda grid, F_by, eta grid, F_bx) [-, N, -, N].
    """
    fig, axes = _new(1, 2, width=11.5, row_height=3.6)
    before = mean["time_from_seat_off_s"].to_numpy() <= 0.0
    for ax, force, ratio, name in (
        (axes[0, 0], "Fby", "lambda_mean", "stretch ratio λ [-]"),
        (axes[0, 1], "Fbx", "eta_mean", "displacement ratio η [-]"),
    ):
        x = mean[ratio].to_numpy()[before]
        m = 100 * mean[f"{force}_mean_N"].to_numpy()[before] / body_weight_n
        s = 100 * mean[f"{force}_std_N"].to_numpy()[before] / body_weight_n
        order = np.argsort(x)
        ax.fill_between(
            x[order],
            (m - s)[order],
            (m + s)[order],
            color="0.85",
            label="measured ± SD (until seat-off)",
        )
        ax.plot(x[order], m[order], color="0.3", label="measured mean")
        for k, (label, (lg, fy, eg, fx)) in enumerate(curves.items()):
            xs, f = (lg, fy) if force == "Fby" else (eg, fx)
            ax.plot(
                xs,
                100 * np.asarray(f) / body_weight_n,
                color=PALETTE[k + 1],
                linestyle=("--", "-.", ":")[k % 3],
                label=label,
            )
        ax.set_xlabel(name)
        ax.set_ylabel(f"F_{force[1:]} [% BW]")
        lo, hi = np.nanmin(m - s), np.nanmax(m + s)
        pad = 0.15 * (hi - lo + 1e-9)
        ax.set_ylim(lo - pad, hi + pad)
    _legend_once(fig, axes)
    _save(fig, path)


# ------------------------------------------------------------------ inverse dynamics
def _finite(x: np.ndarray | None) -> bool:
    return x is not None and bool(np.isfinite(x).any())


def chair_forces(
    inv: pd.DataFrame, body_weight_n: float, marks: TimeMarks | float | None, path: Path
) -> None:
    """Chair reaction on the body: measured vs modelled, % body weight."""
    fig, axes = _new(1, 2, width=11.0, row_height=2.8)
    t = inv["time_s"].to_numpy()
    for ax, comp in zip(axes[0], ("Fby", "Fbx"), strict=True):
        meas, mod = column(inv, f"{comp}_measured_N"), column(inv, f"{comp}_model_N")
        if meas is not None:
            ax.plot(t, 100 * meas / body_weight_n, color=PALETTE[3], label="measured")
        if mod is not None:
            ax.plot(t, 100 * mod / body_weight_n, **REF_STYLE, label="modelled")
        mark_events(ax, marks)
        ax.set_ylabel(f"F_{comp[1:]} [% BW]")
        ax.set_xlabel("time [s]")
    _legend_once(fig, axes)
    _save(fig, path)


def invdyn_torques(
    inv: pd.DataFrame, marks: TimeMarks | float | None, path: Path, *, mass_kg: float | None = None
) -> None:
    """Inverse-dynamics joint torques per side: the reported torques (bottom-up wherever
    the feet are on plates, ``io.torques.reported_torques``; an old table has none) and
    beside them top-down with the measured and the modelled chair force, and e1 (the e1
    column and the measured curves only where the table has values); with ``mass_kg`` a
    right-hand axis in N m/kg (``units.add_per_kg_axis``)."""
    has_e1 = any(_finite(column(inv, f"e1_{j}_Nm_per_side")) for j in JOINT_NAMES)
    fig, axes = _new(
        4, 2 if has_e1 else 1, width=11.5 if has_e1 else 7.0, row_height=2.0, sharex=True
    )
    t = inv["time_s"].to_numpy()
    rep = reported_torques(inv)
    rep = None if rep is None or rep.fallback else rep
    for r, j in enumerate(JOINT_NAMES):
        sgn = EXTENSION_SIGN_BY_JOINT[j]
        ax, ax_e = axes[r, 0], axes[r, -1]
        meas = column(inv, f"tau_{j}_measured_Nm_per_side")
        mod = column(inv, f"tau_{j}_model_Nm_per_side")
        if rep is not None and _finite(rep.tau_Nm_per_side[:, r]):
            ax.plot(t, sgn * rep.tau_Nm_per_side[:, r], color=PALETTE[0], linewidth=1.6,
                    label=rep.label)  # fmt: skip
        if _finite(meas):
            ax.plot(t, sgn * meas, color=PALETTE[3], label="top-down, measured chair force")
        if _finite(mod):
            ax.plot(t, sgn * mod, **REF_STYLE, label="top-down, modelled chair force")
        post = column(inv, "tau_toe_post_Nm_per_side") if j == "toe" else None
        if _finite(post):
            ax.plot(t, sgn * post, color="k", linestyle=":", label="toe, post-processed (eq. 5.4)")
        ax.set_ylabel(f"{JOINT_LABEL[j]}\n[N·m per side]")
        add_per_kg_axis(ax, mass_kg)
        mark_events(ax, marks)
        if has_e1:
            e1 = column(inv, f"e1_{j}_Nm_per_side")
            if e1 is not None:
                ax_e.plot(t, sgn * e1, color=PALETTE[5], label="e1 = measured - modelled")
            mark_events(ax_e, marks)
            ax_e.set_ylabel("e1 [N·m per side]")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    _legend_once(fig, axes)
    _save(fig, path)


# -------------------------------------------------------------------- simulations
def posture_comparison(
    ref: pd.DataFrame,
    runs: Mapping[str, pd.DataFrame],
    marks: TimeMarks | float | None,
    path: Path,
) -> None:
    """Clinical joint angles for each posture pseudo-inverse vs the reference (the thesis's
    fig. 5.3, 5.12 in clinical angles, ``units.CLINICAL_ROWS``).

    The grey line is the measured ``ref``; errors are taken against each run's own
    ``phi{i}_ref_rad`` columns when it has them (the reference its metrics use).
    """
    fig, axes = _new(4, 2, width=11.5, row_height=2.0, sharex=True)
    tr = ref["time_s"].to_numpy()
    flat = foot_flat_angle(ref)
    a_ref = clinical_angles(ref, flat) or {}
    styles = (":", "-.", "--", "-")
    for r, (key, name) in enumerate(CLINICAL_ROWS):
        ax, ax_e = axes[r, 0], axes[r, 1]
        if key in a_ref:
            ax.plot(tr, _deg(a_ref[key]), color="0.6", linewidth=3.0, alpha=0.7,
                    label="reference (measured)")  # fmt: skip
        for k, (label, table) in enumerate(runs.items()):
            a = clinical_angles(table, flat)
            if a is None:
                continue
            t = table["time_s"].to_numpy()
            color = PALETTE[k % len(PALETTE)]
            ax.plot(t, _deg(a[key]), color=color, linestyle=styles[k % 4], label=label)
            own = clinical_reference(table, flat)  # the run's own reference, when it wrote one
            if own is not None or key in a_ref:
                yref = own[key] if own is not None else interp_within(t, tr, a_ref[key])
                ax_e.plot(t, _deg(a[key] - yref), color=color, linestyle=styles[k % 4])
        for a_ in (ax, ax_e):
            mark_events(a_, marks)
        ax.set_ylabel(name)
        ax_e.set_ylabel("error [deg]")
    _finish_over_time(fig, axes, path)


def kinematics(
    ref: pd.DataFrame,
    sim: pd.DataFrame,
    marks: TimeMarks | float | None,
    path: Path,
    *,
    errors: bool,
) -> None:
    """Angles, rates and accelerations: reference vs simulation (thesis fig. 5.5, 5.14).

    With ``errors`` the figure shows simulation - reference instead of the values.
    """
    fig, axes = _new(4, 3, width=12.5, row_height=1.9, sharex=True)
    tr, ts = ref["time_s"].to_numpy(), sim["time_s"].to_numpy()
    for r, i in enumerate(LINK_ORDER):
        for c, (prefix, unit) in enumerate(
            (("phi", "deg"), ("dphi", "deg/s"), ("ddphi", "deg/s²"))
        ):
            suffix = {"phi": "_rad", "dphi": "_rad_s", "ddphi": "_rad_s2"}[prefix]
            ax = axes[r, c]
            yr, ys = column(ref, f"{prefix}{i}{suffix}"), column(sim, f"{prefix}{i}{suffix}")
            if errors:
                if yr is not None and ys is not None:
                    ax.plot(
                        ts,
                        _deg(ys - interp_within(ts, tr, yr)),
                        color=PALETTE[1],
                        label="simulation - reference",
                    )
            else:
                if yr is not None:
                    ax.plot(tr, _deg(yr), **REF_STYLE, label="reference (ref.)")
                if ys is not None:
                    ax.plot(ts, _deg(ys), color=PALETTE[0], label="simulation (dir.)")
            mark_events(ax, marks)
            name = {"phi": "", "dphi": "rate ", "ddphi": "acc. "}[prefix]
            ax.set_ylabel(f"{'Δ' if errors else ''}{LINK_LABEL[i].split()[0]} {name}[{unit}]")
            if r == 0:
                ax.set_title(("angle", "angular velocity", "angular acceleration")[c])
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    _legend_once(fig, axes)
    _save(fig, path)


def head_tracking(sim: pd.DataFrame, marks: TimeMarks | float | None, path: Path) -> None:
    """Head x, y and HAT orientation: desired vs simulated, and errors (fig. 5.6-5.7, 5.15-5.16)."""
    fig, axes = _new(3, 2, width=11.5, row_height=2.2, sharex=True)
    t = sim["time_s"].to_numpy()
    rows = (
        ("head_x_m", "head x", 1e3, "mm"),
        ("head_y_m", "head y", 1e3, "mm"),
        ("head_phi_rad", "HAT orientation φ4", np.rad2deg(1.0), "deg"),
    )
    for r, (col, name, scale, unit) in enumerate(rows):
        ax, ax_e = axes[r, 0], axes[r, 1]
        y, yd = column(sim, col), column(sim, f"{col}_des")
        if yd is not None:
            ax.plot(t, scale * yd, **REF_STYLE, label="desired")
        if y is not None:
            ax.plot(t, scale * y, color=PALETTE[0], label="simulated")
        if y is not None and yd is not None:
            ax_e.plot(t, scale * (y - yd), color=PALETTE[1], label="simulated - desired")
        for a in (ax, ax_e):
            mark_events(a, marks)
        ax.set_ylabel(f"{name} [{unit}]")
        ax_e.set_ylabel(f"error [{unit}]")
    _finish_over_time(fig, axes, path)


def ground_reaction(
    sim: pd.DataFrame,
    measured: pd.DataFrame | None,
    support: Sequence[float] | None,
    body_weight_n: float,
    marks: TimeMarks | float | None,
    path: Path,
) -> None:
    """The floor reaction the simulated motion implies: vertical force [% BW] and centre of
    pressure with the foot's extent (heel, toe), beside the foot plate's where measured."""
    fig, axes = _new(1, 2, width=11.0, row_height=2.8, sharex=True)
    t = sim["time_s"].to_numpy()
    ax_f, ax_c = axes[0]
    for table, style, label in ((sim, {"color": PALETTE[0]}, "simulated"),
                                (measured, REF_STYLE, "foot plate")):  # fmt: skip
        fy, cop = column(table, "feet_Fy_N"), column(table, "feet_COPx_m")
        if not _finite(fy):
            continue
        tt = table["time_s"].to_numpy()
        ax_f.plot(tt, 100 * fy / body_weight_n, **style, label=label)
        if _finite(cop):
            ax_c.plot(tt, 1e3 * cop, **style, label=label)
    if support is not None:
        for v, name in zip(support, ("heel", "toes"), strict=True):
            ax_c.axhline(1e3 * v, color=PALETTE[1], linestyle=":", linewidth=1.0)
            ax_c.annotate(name, (t[0], 1e3 * v), fontsize=7, color=PALETTE[1], va="bottom")
    for a in (ax_f, ax_c):
        mark_events(a, marks)
        a.set_xlabel("time [s]")
    ax_f.set_ylabel("floor F_y [% BW]")
    ax_c.set_ylabel("COP x [mm] (toe joint = 0)")
    _legend_once(fig, axes)
    _save(fig, path)


def torques(
    sims: Mapping[str, pd.DataFrame],
    inv: pd.DataFrame | None,
    marks: TimeMarks | float | None,
    path: Path,
    *,
    joints: Sequence[str] = JOINT_NAMES,
    limits: Mapping[str, float] | None = None,
    mass_kg: float | None = None,
) -> None:
    """Physical joint torques per side: simulation(s) vs inverse dynamics, e2 and e3; with
    ``mass_kg`` a right-hand axis in N m/kg on the torque panels.

    Thesis fig. 5.8/5.10 and 5.17/5.18 (e2 against top-down with the modelled chair force,
    e3 against the measured loads: the reported torques, bottom-up wherever the feet are
    on plates; an old invdyn table: top-down with the measured chair force; the legend
    names the route), 6.7 when several methods are given.
    """
    fig, axes = _new(len(joints), 2, width=11.5, row_height=2.0, sharex=True)
    ti = None if inv is None else inv["time_s"].to_numpy()
    e3 = None if inv is None else e3_reference(inv)
    for r, j in enumerate(joints):
        sgn = EXTENSION_SIGN_BY_JOINT[j]
        ax, ax_e = axes[r, 0], axes[r, 1]
        mod = column(inv, f"tau_{j}_model_Nm_per_side")
        meas = None if e3 is None else e3[0][:, JOINT_NAMES.index(j)]
        mod = mod if _finite(mod) else None  # an all-NaN source (no chair plate) is absent
        meas = meas if _finite(meas) else None
        if meas is not None:
            ax.plot(ti, sgn * meas, color=PALETTE[3], linewidth=1.2,
                    label=f"inv. dyn., {e3[1]}")  # fmt: skip
        if mod is not None:
            ax.plot(ti, sgn * mod, **REF_STYLE, label="inv. dyn., top-down, modelled chair force")
        post = column(inv, "tau_toe_post_Nm_per_side") if j == "toe" else None
        if post is not None:
            ax.plot(
                ti,
                sgn * post,
                color="k",
                linestyle=":",
                linewidth=1.2,
                label="toe, post-processed (eq. 5.4)",
            )
        for k, (label, sim) in enumerate(sims.items()):
            y = column(sim, f"tau_{j}_Nm_per_side")
            if y is None:
                continue
            t = sim["time_s"].to_numpy()
            color = (PALETTE[0], PALETTE[4], PALETTE[2], PALETTE[5])[k % 4]
            ax.plot(t, sgn * y, color=color, label=label)
            if mod is not None:
                ax_e.plot(
                    t,
                    sgn * (y - interp_within(t, ti, mod)),
                    color=color,
                    linestyle="-.",
                    label=f"e2 ({label})" if len(sims) > 1 else "e2 = sim. - top-down (model)",
                )
            if meas is not None and len(sims) == 1:
                ax_e.plot(
                    t,
                    sgn * (y - interp_within(t, ti, meas)),
                    color=color,
                    linestyle="--",
                    alpha=0.8,
                    label=f"e3 ({label})"
                    if len(sims) > 1
                    else f"e3 = sim. - {e3[1].split(' (old')[0]}",
                )
        e1 = column(inv, f"e1_{j}_Nm_per_side") if len(sims) == 1 else None
        if _finite(e1):  # thesis fig. 5.10 shows e1 beside e2 and e3
            ax_e.plot(
                ti,
                sgn * e1,
                color=PALETTE[3],
                linewidth=1.1,
                label="e1 = inv. dyn. measured - modelled",
            )
        if limits and j in limits:
            for v in (limits[j], -limits[j]):
                ax.axhline(v, color=PALETTE[1], linewidth=0.9, linestyle=":")
        for a in (ax, ax_e):
            mark_events(a, marks)
        ax.set_ylabel(f"{JOINT_LABEL[j]}\n[N·m per side]")
        add_per_kg_axis(ax, mass_kg)
        ax_e.set_ylabel("error [N·m per side]")
    _finish_over_time(fig, axes, path)


def generalised_forces(
    sims: Mapping[str, pd.DataFrame],
    path: Path,
    marks: TimeMarks | None = None,
    *,
    mass_kg: float | None = None,
) -> None:
    """Generalised forces Gamma_1..4 (both sides), conjugate to the link angles (eq. 4.25);
    with ``mass_kg`` a right-hand axis in N m/kg (both sides / the whole-body mass)."""
    fig, axes = _new(2, 2, width=11.0, row_height=2.4, sharex=True)
    for ax, i in zip(axes.ravel(), LINK_ORDER, strict=True):
        for k, (label, sim) in enumerate(sims.items()):
            y = column(sim, f"Gamma{i}_Nm")
            if y is not None:
                ax.plot(sim["time_s"], y, color=PALETTE[k % len(PALETTE)], label=label)
        mark_events(ax, marks)
        ax.set_ylabel(f"Γ{i} ({LINK_LABEL[i].split()[1]}) [N·m, both sides]")
        add_per_kg_axis(ax, mass_kg, label="[N·m/kg, both sides]")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    _legend_once(fig, axes)
    _save(fig, path)


def stick_sequence(
    times_s: np.ndarray,
    sim_points: np.ndarray,
    ref_points: np.ndarray | None,
    path: Path,
    *,
    spacing_m: float = 0.55,
) -> None:
    """Snapshots of the rise side by side (thesis fig. 5.11, 5.19).

    ``sim_points``, ``ref_points``: (n, 5, 2) toe, ankle, knee, hip, head [m] at ``times_s``.
    """
    n = len(times_s)
    with plt.rc_context(STYLE):
        x_extent = (n - 1) * spacing_m + 1.0
        fig, ax = plt.subplots(figsize=(min(1.4 + 3.0 * x_extent / 2.0, 14.0), 3.8))
    for k in range(n):
        dx = k * spacing_m
        if ref_points is not None:
            p = ref_points[k]
            ax.plot(
                p[:, 0] + dx,
                p[:, 1],
                color="0.55",
                linewidth=6,
                alpha=0.45,
                solid_capstyle="round",
                label="reference (measured)" if k == 0 else None,
            )
        p = sim_points[k]
        ax.plot(
            p[:, 0] + dx,
            p[:, 1],
            "-o",
            color=PALETTE[0],
            linewidth=2.0,
            markersize=3,
            label="simulation" if k == 0 else None,
        )
        ax.text(dx, -0.12, f"{times_s[k]:.2f} s", ha="center", fontsize=8.5)
    ax.axhline(0.0, color="k", linewidth=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x [m] (snapshots shifted by {spacing_m:.2f} m)")
    ax.set_ylabel("y [m]")
    ax.set_ylim(-0.2, 1.8)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)
    fig.tight_layout()
    _save(fig, path)


def rise_animation(
    times_s: np.ndarray,
    sim_points: np.ndarray,
    ref_points: np.ndarray | None,
    path: Path,
    *,
    fps: int = 10,
    seat_height_m: float | None = None,
) -> None:
    """Animated GIF of the rise (PillowWriter), simulation over the reference."""
    with plt.rc_context({**STYLE, "axes.grid": False, "figure.dpi": 80}):
        fig, ax = plt.subplots(figsize=(5.0, 4.4))
    allp = sim_points if ref_points is None else np.concatenate([sim_points, ref_points])
    y0, y1 = -0.05, max(1.7, float(np.nanmax(allp[..., 1])) + 0.05)
    xc = 0.5 * (np.nanmin(allp[..., 0]) + np.nanmax(allp[..., 0]))
    half = 0.5 * max(np.nanmax(allp[..., 0]) - np.nanmin(allp[..., 0]) + 0.3, 1.05 * (y1 - y0))
    x0, x1 = xc - half, xc + half
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.axhline(0.0, color="k", linewidth=0.8)
    if seat_height_m is not None:
        ax.plot([x0, 0.0 + np.nanmin(allp[0, :, 0])], [seat_height_m] * 2, color="0.5", linewidth=3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    (ref_line,) = ax.plot(
        [],
        [],
        color="0.55",
        linewidth=6,
        alpha=0.45,
        solid_capstyle="round",
        label="reference (measured)",
    )
    (sim_line,) = ax.plot(
        [], [], "-o", color=PALETTE[0], linewidth=2, markersize=3, label="simulation"
    )
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=10)
    ax.legend(loc="upper right", fontsize=9, frameon=False)
    fig.tight_layout()

    def frame(k):
        sim_line.set_data(sim_points[k, :, 0], sim_points[k, :, 1])
        if ref_points is not None:
            ref_line.set_data(ref_points[k, :, 0], ref_points[k, :, 1])
        label.set_text(f"t = {times_s[k]:.2f} s")
        return sim_line, ref_line, label

    anim = FuncAnimation(fig, frame, frames=len(times_s), blit=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)


def baseline_curves(
    ref_curves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    opt_curves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    init_curves: Mapping[str, tuple[np.ndarray, np.ndarray]] | None,
    path: Path,
    marks: TimeMarks | None = None,
) -> None:
    """Control paths of the Bezier baseline: HAT angle, hip Y and hip X (thesis fig. 6.5).

    Each mapping: name in ("hat", "hip_y", "hip_x") -> (time [s], value [rad or m]).
    """
    fig, axes = _new(3, 1, width=9.5, row_height=2.2, sharex=True)
    spec = (
        ("hat", "HAT inclination φ4 [deg]", _deg),
        ("hip_y", "hip Y above ankle [m]", np.asarray),
        ("hip_x", "hip X from ankle [m]", np.asarray),
    )
    for ax, (key, label, conv) in zip(axes[:, 0], spec, strict=True):
        if key in ref_curves:
            t, v = ref_curves[key]
            ax.plot(t, conv(v), **REF_STYLE, label="reference (measured)")
        if init_curves and key in init_curves:
            t, v = init_curves[key]
            ax.plot(t, conv(v), color=PALETTE[2], linestyle="-.", label="initial curve")
        if key in opt_curves:
            t, v = opt_curves[key]
            ax.plot(t, conv(v), color=PALETTE[0], label="optimised (Bezier baseline)")
        mark_events(ax, marks)
        ax.set_ylabel(label)
    axes[-1, 0].set_xlabel("time [s]")
    _legend_once(fig, axes)
    _save(fig, path)


def cost_history(
    history: Sequence[float], path: Path, *, thesis: Sequence[float] = (), units: str = ""
) -> None:
    """Cost after each degree-elevation iteration of the Bezier baseline (thesis 6.2).

    The thesis's initial and final costs are printed as a note, not drawn: its
    weights and units are not those of this run.
    """
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(6.5, 3.2))
    ax.plot(np.arange(len(history)), history, "-o", color=PALETTE[0], label="this run")
    if len(thesis) == 2:
        ax.text(
            0.98,
            0.95,
            f"thesis: {thesis[0]:.5g} → {thesis[1]:.5g} over 32 iterations",
            transform=ax.transAxes,
            ha="right",
            va="top",
            fontsize=9,
            color="0.35",
        )
    ax.set_xlabel("degree-elevation iteration [-]")
    ax.set_ylabel(f"cost [{units or '-'}]")
    ax.set_xticks(np.arange(len(history)))
    fig.tight_layout()
    _save(fig, path)
