"""Per-subject four-link model from the sagittal tables of its trials (thesis 3.2.1-3.2.3).

Reads the ``sagittal`` parquet tables given by --sagittal (each with its
``<stem>.events.json`` beside it) and writes --out (``results/model/{subject}.json``,
loadable by ``FourLinkModel.from_json``) and, with --figure, a plot like thesis
fig. 3.4 (shank and thigh lengths over time aligned at seat-off, per trial,
with the trial means, their mean and a +/-1 SD band).

- Shank length l2, thigh length l3 and ankle height a: per trial the mean over
  time of the frame-by-frame L/R means, then the mean of the trial means
  (``lengths_std_m``: SD of the trial means; with one trial, its SD over time).
- l1 = --foot-length-m (measured on the subject, thesis 3.2.1);
  l4 = h - a - l2 - l3.
- Masses, centres of mass and inertias from Winter through the model core
  (``winter_segments``; legs and feet doubled).
- b_x, b_y from the quiet-sitting geometry and the seat COP of the trials
  that have a chair plate (docs/contracts.md): b_y = (x_hip - x_COP,seat) /
  sin(phi3), b_x = (y_hip - h_seat) / (-cos(phi3)), hip from the model at the
  mean seated angles; means over trials. Without a chair plate: --b-x-m,
  --b-y-m (defaults: thesis) and a warning.
- Contact geometry (L, R, x_ref) through ``contact_geometry.calibrate_geometry``
  at quiet sitting (before the selected rise's start) and at seat-off, over
  the chair-plate trials (else over the trials with a kinematic seat-off and
  an observed seated phase, flagged; else none).

Errors (exit 2, one line, nothing written): a table or events file missing or
without the needed columns, no height/mass, lengths that leave no HAT.
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.stages.options import optional_float

log = logging.getLogger(__name__)

THESIS_B_X_M = 0.3156
THESIS_B_Y_M = 0.0403
MIN_SEATED_S = 0.2  # shortest quiet-sitting window used for b_x, b_y and the geometry
SEATED_MARGIN_S = 0.05  # quiet sitting ends this long before the rise's start
NEEDED = ("time_s", "shank_length_m", "thigh_length_m", "ankle_height_m", "hip_x_m", "hip_y_m")
NEEDED += tuple(f"phi{i}_rad" for i in range(1, 5))


class ModelInputError(ValueError):
    """The trials cannot make a subject model."""


@dataclass(frozen=True)
class TrialData:
    """One trial's sagittal table and events (``sagittal`` stage outputs)."""

    name: str
    table: pd.DataFrame
    events: dict


@dataclass(frozen=True)
class TrialStats:
    """Per-trial means over time [m], SDs over time, and the quiet-sitting / seat-off states."""

    name: str
    shank_m: float
    thigh_m: float
    ankle_height_m: float
    shank_sd_m: float
    thigh_sd_m: float
    ankle_height_sd_m: float
    seat_off_s: float
    seat_off_method: str
    q_seated: np.ndarray | None  # (4,) [rad], mean over quiet sitting
    q_seat_off: np.ndarray  # (4,) [rad]
    seat_cop_x_m: float | None  # mean seat COP over quiet sitting (chair trials)
    per_rise: list[dict] = field(default_factory=list)


def _rise_windows(events: dict) -> list[tuple[float, float]]:
    out = []
    for r in events.get("rises", []):
        if r.get("standing_s") is not None:
            out.append((float(r["start_s"]), float(r["standing_s"])))
    return out


def trial_stats(trial: TrialData) -> TrialStats:
    """Means over time of one trial, its quiet-sitting and seat-off states (thesis 3.2.1)."""
    tab, ev = trial.table, trial.events
    t = tab["time_s"].to_numpy(float)
    phi = tab[[f"phi{i}_rad" for i in range(1, 5)]].to_numpy(float)
    sel = int(ev.get("selected_rise", 0))
    rise = ev["rises"][sel]
    so = float(ev.get("seat_off_s", rise["seat_off_s"]))
    q_so = np.array([np.interp(so, t, phi[:, i]) for i in range(4)])
    seated = (t <= float(rise["start_s"]) - SEATED_MARGIN_S) & (t >= t[0])
    has_seated = bool(seated.sum() >= MIN_SEATED_S * (len(t) - 1) / max(t[-1] - t[0], 1e-9))
    if not has_seated or "no seated phase before the rise in the clip" in rise.get("notes", []):
        q_sit, cop = None, None
    else:
        q_sit = phi[seated].mean(axis=0)
        cop = None
        if "chair_seat_COPx_m" in tab.columns:
            c = tab["chair_seat_COPx_m"].to_numpy(float)[seated]
            cop = float(np.nanmean(c)) if np.isfinite(c).any() else None
    per_rise = []
    for k, (a, b) in enumerate(_rise_windows(ev)):
        w = (t >= a) & (t <= b)
        if w.any():
            per_rise.append(
                {
                    "rise": k,
                    "shank_m": float(tab["shank_length_m"][w].mean()),
                    "thigh_m": float(tab["thigh_length_m"][w].mean()),
                    "ankle_height_m": float(tab["ankle_height_m"][w].mean()),
                }
            )
    return TrialStats(
        name=trial.name,
        shank_m=float(tab["shank_length_m"].mean()),
        thigh_m=float(tab["thigh_length_m"].mean()),
        ankle_height_m=float(tab["ankle_height_m"].mean()),
        shank_sd_m=float(tab["shank_length_m"].std(ddof=0)),
        thigh_sd_m=float(tab["thigh_length_m"].std(ddof=0)),
        ankle_height_sd_m=float(tab["ankle_height_m"].std(ddof=0)),
        seat_off_s=so,
        seat_off_method=str(ev.get("seat_off_method", "unknown")),
        q_seated=q_sit,
        q_seat_off=q_so,
        seat_cop_x_m=cop,
        per_rise=per_rise,
    )


def seated_offsets(
    model, q_seated: np.ndarray, seat_cop_x_m: float, seat_height_m: float
) -> tuple[float, float]:
    """b_x, b_y [m] from one quiet-sitting state (docs/contracts.md, thesis 3.2.3).

    b_y: the F_by point lies above the seat COP: b_y = (x_hip - x_COP) / sin(phi3).
    b_x: the F_bx point is where the thigh line crosses the seat height:
    b_x = (y_hip - h_seat) / (-cos(phi3)). Hip from the model's kinematics.
    """
    hip = model.joint_positions(q_seated)[3]
    phi3 = float(q_seated[2])
    b_y = (hip[0] - seat_cop_x_m) / np.sin(phi3)
    b_x = (hip[1] - seat_height_m) / (-np.cos(phi3))
    return float(b_x), float(b_y)


@dataclass(frozen=True)
class SubjectModel:
    """Result of ``build_subject_model``.

    Attributes
    ----------
    model : the FourLinkModel (with contact geometry when one could be calibrated)
    document : the model JSON contents (without provenance)
    stats : per-trial statistics
    """

    model: object
    document: dict
    stats: tuple[TrialStats, ...]


def _sd(values: list[float], within: float) -> float:
    return float(np.std(values, ddof=1)) if len(values) > 1 else float(within)


def build_subject_model(
    *,
    trials: list[TrialData],
    subject: str,
    height_m: float,
    mass_kg: float,
    foot_length_m: float,
    chair_height_m: float,
    b_x_m: float = THESIS_B_X_M,
    b_y_m: float = THESIS_B_Y_M,
    eta_seated: float = 0.5,
    hat_convention: str = "thesis",
) -> SubjectModel:
    """Segment lengths, Winter parameters, b_x, b_y and contact geometry of one subject.

    Parameters
    ----------
    trials : the subject's sagittal tables and events
    height_m, mass_kg : body height h [m] and mass [kg]
    foot_length_m : l1 [m]; chair_height_m : seat surface above the floor [m]
    b_x_m, b_y_m : used when no trial has a chair plate [m]
    eta_seated : displacement ratio of quiet sitting (contact geometry)
    hat_convention : passed to ``winter_segments``

    Raises
    ------
    ModelInputError if the HAT length is not positive.
    """
    from sts_pipeline.model import FourLinkModel, winter_segments
    from sts_pipeline.model.contact_geometry import calibrate_geometry

    if not trials:
        raise ModelInputError("no trials")
    stats = tuple(trial_stats(tr) for tr in trials)
    warnings: list[str] = []
    l2 = float(np.mean([s.shank_m for s in stats]))
    l3 = float(np.mean([s.thigh_m for s in stats]))
    a = float(np.mean([s.ankle_height_m for s in stats]))
    l4 = height_m - a - l2 - l3  # thesis 3.2.1
    if not l4 > 0:
        raise ModelInputError(
            f"HAT length h - a - l2 - l3 = {l4:.4f} m is not positive (h = {height_m} m)"
        )
    lengths = np.array([foot_length_m, l2, l3, l4])
    table = winter_segments(
        height_m=height_m, mass_kg=mass_kg, lengths_m=lengths, hat_convention=hat_convention
    )
    base = FourLinkModel.from_segments(table, b_x_m=b_x_m, b_y_m=b_y_m)

    chair = [
        s
        for s in stats
        if s.seat_off_method == "chair_force"
        and s.q_seated is not None
        and s.seat_cop_x_m is not None
    ]
    if chair:
        b = np.array(
            [seated_offsets(base, s.q_seated, s.seat_cop_x_m, chair_height_m) for s in chair]
        )
        b_x, b_y = float(b[:, 0].mean()), float(b[:, 1].mean())
        b_sd = b.std(axis=0, ddof=1) if len(b) > 1 else np.zeros(2)
        b_source = f"quiet sitting of {len(chair)} chair-plate trial(s)"
        b_per_trial = {
            s.name: {"b_x_m": float(v[0]), "b_y_m": float(v[1])}
            for s, v in zip(chair, b, strict=True)
        }
    else:
        b_x, b_y, b_sd, b_per_trial = b_x_m, b_y_m, None, {}
        b_source = "configured (no trial with a chair plate and quiet sitting)"
        warnings.append(f"b_x, b_y not measured: using the configured {b_x_m}, {b_y_m} m")
    if b_x >= l3 or b_y >= l3:
        warnings.append(
            f"b_x {b_x:.4f} m or b_y {b_y:.4f} m is not shorter than the thigh {l3:.4f} m "
            "(configured values for another body size? scale them by l3 / 0.3771)"
        )
    model = FourLinkModel.from_segments(table, b_x_m=b_x, b_y_m=b_y)

    geo_trials, geo_source = chair, "chair-force seat-off"
    if not geo_trials:
        geo_trials = [s for s in stats if s.q_seated is not None]
        geo_source = "kinematic seat-off (no chair plate)"
        if geo_trials:
            warnings.append("contact geometry from kinematic seat-off: no chair plate")
    geometry = None
    if geo_trials:
        geometry = calibrate_geometry(
            model,
            np.array([s.q_seated for s in geo_trials]),
            np.array([s.q_seat_off for s in geo_trials]),
            seat_height_m=chair_height_m,
            eta_seated=eta_seated,
        )
        model = model.with_contact_geometry(geometry)
    else:
        geo_source = None
        warnings.append("no contact geometry: no trial has quiet sitting before the rise")

    doc = {"subject": subject}
    doc.update(model.to_json_dict())
    doc.update(
        {
            "height_m": height_m,
            "mass_kg": mass_kg,
            "ankle_height_m": a,
            "lengths_std_m": {
                "shank": _sd([s.shank_m for s in stats], stats[0].shank_sd_m),
                "thigh": _sd([s.thigh_m for s in stats], stats[0].thigh_sd_m),
                "ankle_height": _sd([s.ankle_height_m for s in stats], stats[0].ankle_height_sd_m),
            },
            "lengths_within_trial_std_m": {
                "shank": float(np.mean([s.shank_sd_m for s in stats])),
                "thigh": float(np.mean([s.thigh_sd_m for s in stats])),
                "ankle_height": float(np.mean([s.ankle_height_sd_m for s in stats])),
            },
            "foot_length_m": foot_length_m,
            "chair_height_m": chair_height_m,
            "hat_convention": hat_convention,
            "b_source": b_source,
            "b_std_m": None if b_sd is None else {"b_x": float(b_sd[0]), "b_y": float(b_sd[1])},
            "b_per_trial": b_per_trial,
            "contact_geometry_source": geo_source,
            "eta_seated": eta_seated,
            "trials_used": [s.name for s in stats],
            "per_trial": [
                {
                    "trial": s.name,
                    "shank_m": s.shank_m,
                    "thigh_m": s.thigh_m,
                    "ankle_height_m": s.ankle_height_m,
                    "seat_off_s": s.seat_off_s,
                    "seat_off_method": s.seat_off_method,
                    "per_rise": s.per_rise,
                }
                for s in stats
            ],
            "warnings": warnings,
        }
    )
    return SubjectModel(model=model, document=doc, stats=stats)


def segment_length_figure(trials: list[TrialData], stats: tuple[TrialStats, ...], path) -> None:
    """Thesis fig. 3.4: thigh and shank lengths vs time from seat-off, per trial, trial
    means (dashed), their mean (black) and +/-1 SD of the trial means (grey band)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, col, attr, title in (
        (axes[0], "thigh_length_m", "thigh_m", "thigh $l_3$"),
        (axes[1], "shank_length_m", "shank_m", "shank $l_2$"),
    ):
        means = [getattr(s, attr) for s in stats]
        lo = min(
            tr.table["time_s"].iloc[0] - s.seat_off_s for tr, s in zip(trials, stats, strict=True)
        )
        hi = max(
            tr.table["time_s"].iloc[-1] - s.seat_off_s for tr, s in zip(trials, stats, strict=True)
        )
        m, sd = float(np.mean(means)), float(np.std(means, ddof=1)) if len(means) > 1 else 0.0
        ax.axhspan(1e3 * (m - sd), 1e3 * (m + sd), color="0.85", label="mean $\\pm$ 1 SD")
        for k, (tr, s) in enumerate(zip(trials, stats, strict=True)):
            tt = tr.table["time_s"].to_numpy() - s.seat_off_s
            line = ax.plot(tt, 1e3 * tr.table[col].to_numpy(), lw=1, label=f"{tr.name}")[0]
            ax.hlines(
                1e3 * means[k], tt[0], tt[-1], colors=line.get_color(), linestyles="--", lw=0.8
            )
        ax.hlines(1e3 * m, lo, hi, colors="k", lw=2, label="mean of trial means")
        ax.axvline(0.0, color="k", ls=":", lw=0.8)
        ax.set_ylabel(f"{title} [mm]")
    axes[0].legend(fontsize=7, ncol=2)
    axes[1].set_xlabel("time from seat-off [s]")
    fig.suptitle("Segment lengths (L/R mean), aligned at seat-off")
    fig.tight_layout()
    fig.savefig(path, dpi=120, format="png")
    plt.close(fig)


# --------------------------------------------------------------------------- the edge


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sagittal",
        nargs="+",
        required=True,
        type=Path,
        help="sagittal tables of the subject's trials (events JSON found beside each)",
    )
    parser.add_argument("--out", required=True, type=Path, help="model JSON")
    parser.add_argument("--figure", type=Path, default=None, help="segment-length figure (PNG)")
    parser.add_argument(
        "--height-m", type=optional_float, default=None, help="body height h [m] (default: events)"
    )
    parser.add_argument(
        "--mass-kg", type=optional_float, default=None, help="body mass [kg] (default: events)"
    )
    parser.add_argument("--foot-length-m", type=float, required=True, help="l1 [m], measured")
    parser.add_argument(
        "--chair-height-m", type=float, default=0.45, help="seat above the floor [m] (0.45)"
    )
    parser.add_argument(
        "--b-x-m",
        type=float,
        default=THESIS_B_X_M,
        help="F_bx offset from the hip [m], used only without a chair plate (0.3156)",
    )
    parser.add_argument(
        "--b-y-m",
        type=float,
        default=THESIS_B_Y_M,
        help="F_by offset from the hip [m], used only without a chair plate (0.0403)",
    )
    parser.add_argument(
        "--eta-seated", type=float, default=0.5, help="displacement ratio of quiet sitting (0.5)"
    )
    parser.add_argument("--subject", default=None, help="subject name (default: from events)")
    parser.add_argument(
        "--hat-convention",
        choices=("thesis", "winter_gh"),
        default="thesis",
        help="Winter HAT row (model core; default thesis, reproduces Table 3.1)",
    )


def _events_path(p: Path) -> Path:
    return p.with_name(p.stem + ".events.json")


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    for flag in ("height_m", "mass_kg", "foot_length_m", "chair_height_m"):
        value = getattr(args, flag)
        if value is not None and not value > 0:
            raise InputError(None, f"--{flag.replace('_', '-')} must be positive, got {value}")
    trials = []
    inputs = []
    for p in args.sagittal:
        ev_path = _events_path(p)
        table = read_parquet(p, columns=NEEDED)
        events = read_json(ev_path)
        if not events.get("rises"):
            raise InputError(ev_path, "no rises in the events file")
        sel = events.get("selected_rise", 0)
        if not isinstance(sel, int) or not 0 <= sel < len(events["rises"]):
            raise InputError(ev_path, f"selected_rise {sel!r} is not one of the rises")
        rise = events["rises"][sel]
        if not (
            isinstance(rise, dict)
            and isinstance(rise.get("start_s"), int | float)
            and "seat_off_s" in rise
        ):
            raise InputError(
                ev_path, f"the selected rise lacks start_s or seat_off_s: {rise!r:.60}"
            )
        t = table["time_s"].to_numpy(float)
        so = events.get("seat_off_s", events["rises"][sel].get("seat_off_s"))
        if not isinstance(so, int | float):
            raise InputError(ev_path, f"seat_off_s {so!r} is not a number")
        if not t[0] <= so <= t[-1]:
            span = f"{t[0]:g}..{t[-1]:g} s"
            raise InputError(ev_path, f"seat_off_s {so:.4g} s is outside {p}'s time span {span}")
        empty = [c for c in NEEDED if not np.isfinite(table[c].to_numpy(float)).any()]
        if empty:
            raise InputError(p, f"no finite value in column(s) {', '.join(empty)}")
        trials.append(TrialData(name=p.stem, table=table, events=events))
        inputs += [p, ev_path]
    ev0 = trials[0].events
    height = args.height_m if args.height_m is not None else ev0.get("height_m")
    mass = args.mass_kg if args.mass_kg is not None else ev0.get("body_mass_kg")
    if height is None or mass is None:
        raise InputError(args.sagittal[0], "height or mass unknown: pass --height-m and --mass-kg")
    subject = args.subject or ev0.get("subject") or args.out.stem
    try:
        result = build_subject_model(
            trials=trials,
            subject=subject,
            height_m=float(height),
            mass_kg=float(mass),
            foot_length_m=args.foot_length_m,
            chair_height_m=args.chair_height_m,
            b_x_m=args.b_x_m,
            b_y_m=args.b_y_m,
            eta_seated=args.eta_seated,
            hat_convention=args.hat_convention,
        )
    except (ModelInputError, ValueError) as exc:
        raise InputError(args.sagittal[0], str(exc)) from None
    doc = dict(result.document)
    doc["provenance"] = provenance(inputs)
    with AtomicGroup() as group:
        group.path(args.out).write_text(dumps_json(doc))
        if args.figure is not None:
            segment_length_figure(trials, result.stats, group.path(args.figure))
    for w in doc["warnings"]:
        log.warning(w)
    lengths = [s["length_m"] for s in doc["segments"]]
    log.info(
        "%s: %d trial(s); lengths %s m; b_x %.4f b_y %.4f m; %.2f s",
        subject,
        len(trials),
        np.round(lengths, 4).tolist(),
        doc["b_x_m"],
        doc["b_y_m"],
        time.perf_counter() - t0,
    )
