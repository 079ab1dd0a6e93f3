"""Calibration data of the synthetic cohort: the real rises' statistics (issue 31, item 3).

From the real cohort's results (``config/real_cohort.yaml`` run by the workflow: its sagittal
tables, events and model JSONs, read by :func:`sts_pipeline.predict.rises.read_cohort_rises`
as the template reads them, every complete rise with an observed onset, one seat-off
definition), per condition: the mean and SD of the phase durations (rise start -> seat-off,
seat-off -> standing, rise), of the peak trunk flexion (pi minus the smallest HAT angle phi4
between rise start and standing), and the mean and SD of the four link angles over
normalised time registered at seat-off (``s`` in [0, 1] from rise start to seat-off, in
[1, 2] from seat-off to standing; ``SAMPLES_PER_PHASE`` samples per phase). The synthetic
cohort's motion is fitted to the normal condition (:mod:`sts_pipeline.synth.design`,
``--target real``; docs/synth.md, "Motion design").

The same :func:`rise_features` measures the synthetic cohort's rises from its own sagittal
tables (``--measure``), so the two are compared with the same events and definitions.

    python -m sts_pipeline.synth.real_rises [--results-dir results/real_cohort]
        [--config config/real_cohort.yaml] [--out sts_pipeline/synth/real_rises.json] [--check]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from sts_pipeline.io.files import dumps_json, git_head, sha256_file
from sts_pipeline.predict.rises import MeasuredRise, read_cohort_rises

#: Samples of each phase's normalised time (both ends included; seat-off is shared).
SAMPLES_PER_PHASE = 25
#: The committed calibration data.
DEFAULT_OUT = Path(__file__).with_name("real_rises.json")
REPO = Path(__file__).resolve().parents[2]
#: Decimals kept in the JSON (byte-stable; 1e-6 rad, 1e-6 s).
DECIMALS = 6


def normalised_time(samples: int = SAMPLES_PER_PHASE) -> np.ndarray:
    """``s`` of the curves: 0 rise start, 1 seat-off, 2 standing, shape (2 samples - 1,)."""
    u = np.linspace(0.0, 1.0, samples)
    return np.concatenate([u, 1.0 + u[1:]])


def phase_times(start_s: float, seat_off_s: float, standing_s: float, s: np.ndarray) -> np.ndarray:
    """Trial-clock times of normalised times ``s`` (piecewise linear, seat-off at s = 1) [s]."""
    s = np.asarray(s, dtype=float)
    return np.where(
        s <= 1.0,
        start_s + s * (seat_off_s - start_s),
        seat_off_s + (s - 1.0) * (standing_s - seat_off_s),
    )


def rise_features(rise: MeasuredRise, samples: int = SAMPLES_PER_PHASE) -> dict:
    """Phase durations [s], peak trunk flexion [rad] and link angles over normalised time
    (shape (2 samples - 1, 4) [rad]) of one measured rise."""
    p1, p2 = rise.durations_s
    inside = (rise.t >= rise.start_s) & (rise.t <= rise.standing_s)
    t = phase_times(rise.start_s, rise.seat_off_s, rise.standing_s, normalised_time(samples))
    q = np.column_stack([np.interp(t, rise.t, rise.q[:, i]) for i in range(4)])
    return {
        "start_to_seat_off_s": float(p1),
        "seat_off_to_standing_s": float(p2),
        "rise_s": float(p1 + p2),
        "peak_trunk_flexion_rad": float(np.pi - rise.q[inside, 3].min()),
        "q_rad": q,
    }


SCALARS = ("start_to_seat_off_s", "seat_off_to_standing_s", "rise_s", "peak_trunk_flexion_rad")


def statistics(features: list[dict]) -> dict:
    """Mean and SD (ddof 1; 0 for one rise) of each scalar and of the curves."""

    def sd(x: np.ndarray) -> np.ndarray:
        return np.std(x, axis=0, ddof=1) if len(x) > 1 else np.zeros_like(x[0])

    out = {"n": len(features)}
    for key in SCALARS:
        x = np.array([f[key] for f in features])
        out[key] = {"mean": float(x.mean()), "sd": float(sd(x))}
    q = np.stack([f["q_rad"] for f in features])
    out["q_mean_rad"] = q.mean(axis=0)
    out["q_sd_rad"] = sd(q)
    return out


def _rounded(x):
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_rounded(v) for v in x]
    if isinstance(x, np.ndarray):
        return _rounded(x.tolist())
    if isinstance(x, float):
        return round(x, DECIMALS)
    return x


def cohort_rises(
    results_dir: Path, config: dict, *, all_rises: bool = True
) -> tuple[list[MeasuredRise], list[Path]]:
    """The rises of every configured trial, read as the template reads them (``read_rises``):
    every complete rise with an observed onset (``all_rises``; else the selected one), one
    seat-off definition; and the files read."""
    rise, condition = [], []
    for subject, cfg in config["subjects"].items():
        for trial, entry in cfg["trials"].items():
            rise.append([subject, trial])
            cond = entry.get("condition", "normal") if isinstance(entry, dict) else "normal"
            condition.append([subject, trial, cond])
    return read_cohort_rises(
        Path(results_dir), rise, condition=condition, all_rises=all_rises, seat_off="auto",
        lowpass_hz=float((config.get("kinematics") or {}).get("lowpass_hz", 3.5)),
    )  # fmt: skip


def kinematic_rises(rises: list[MeasuredRise]) -> list[MeasuredRise]:
    """The rises registered at their kinematic seat-off (the real rises' definition: the
    events' ``seat_off_threshold.kinematic_seat_off``, which chair- and foot-plate trials
    record beside their force seat-off), so that rises recorded with and without plates are
    compared on one definition.

    Raises
    ------
    ValueError : a rise without a kinematic seat-off, or with one outside its rise
    """
    out = []
    for r in rises:
        so = r.kinematic_seat_off_s
        where = f"{r.subject}/{r.trial} rise {r.rise_index}"
        if so is None:
            raise ValueError(f"{where}: its events record no kinematic seat-off")
        if not r.start_s < so < r.standing_s:
            raise ValueError(f"{where}: its kinematic seat-off {so:.3f} s is outside its rise")
        out.append(replace(r, seat_off_s=float(so), seat_off_rule="kinematic"))
    return out


def _raw_files(config: dict, raw_dir: Path) -> list[Path]:
    out = []
    for cfg in config["subjects"].values():
        static = cfg.get("static")
        entries = [static] if static else []
        entries += list(cfg["trials"].values())
        for e in entries:
            values = e.values() if isinstance(e, dict) else [e]
            out += [raw_dir / v for v in values if isinstance(v, str) and "." in Path(v).name]
    return out


def calibration(
    results_dir: Path,
    config_path: Path,
    *,
    raw_dir: Path | None = None,
    samples: int = SAMPLES_PER_PHASE,
) -> dict:
    """The calibration document of the real cohort run into ``results_dir`` (see the module)."""
    config = yaml.safe_load(Path(config_path).read_text())
    rises, read = cohort_rises(results_dir, config)
    by_condition: dict[str, list] = {}
    for r in rises:
        by_condition.setdefault(r.condition, []).append(r)
    conditions = {
        c: {
            **statistics([rise_features(r, samples) for r in rs]),
            "subjects": sorted({r.subject for r in rs}),
        }
        for c, rs in sorted(by_condition.items())
    }
    if raw_dir is None:
        raw_dir = (REPO / config.get("raw_dir", "raw")).resolve()
    raw = [p for p in _raw_files(config, Path(raw_dir)) if p.is_file()]
    results = Path(results_dir)
    doc = {
        "description": (
            "Real rises' phase durations, peak trunk flexion (pi - min phi4 between rise "
            "start and standing) and link angles phi1..phi4 over normalised time s (0 rise "
            "start, 1 seat-off, 2 standing), mean and SD (ddof 1) per condition; "
            "python -m sts_pipeline.synth.real_rises (docs/synth.md)"
        ),
        "samples_per_phase": samples,
        "s": normalised_time(samples),
        "conditions": conditions,
        "rises": [
            {
                "subject": r.subject,
                "trial": r.trial,
                "rise_index": r.rise_index,
                "condition": r.condition,
                "seat_off_rule": r.seat_off_rule,
                "start_s": r.start_s,
                "seat_off_s": r.seat_off_s,
                "standing_s": r.standing_s,
            }
            for r in rises
        ],
        "provenance": {
            "config": Path(config_path).name,
            "commit": git_head(REPO),
            "raw_sha256": {p.relative_to(raw_dir).as_posix(): sha256_file(p) for p in raw},
            "results_sha256": {
                Path(p).resolve().relative_to(results.resolve()).as_posix(): sha256_file(p)
                for p in dict.fromkeys(read)
            },
        },
    }
    return _rounded(doc)


def load(path: Path = DEFAULT_OUT) -> dict:
    """The committed calibration data (:data:`DEFAULT_OUT`)."""
    import json

    return json.loads(Path(path).read_text())


def compare(a: dict, b: dict, *, tol: float = 1e-4) -> list[str]:
    """Where two calibration documents' statistics differ by more than ``tol``."""
    out = []
    for c in sorted(set(a["conditions"]) | set(b["conditions"])):
        ca, cb = a["conditions"].get(c), b["conditions"].get(c)
        if ca is None or cb is None:
            out.append(f"condition {c}: in one document only")
            continue
        if ca["n"] != cb["n"]:
            out.append(f"{c}: {ca['n']} rises against {cb['n']}")
            continue
        for key in SCALARS:
            for m in ("mean", "sd"):
                if abs(ca[key][m] - cb[key][m]) > tol:
                    out.append(f"{c} {key} {m}: {ca[key][m]} against {cb[key][m]}")
        for key in ("q_mean_rad", "q_sd_rad"):
            d = np.max(np.abs(np.asarray(ca[key]) - np.asarray(cb[key])))
            if d > tol:
                out.append(f"{c} {key}: differs by up to {d:.3g} rad")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m sts_pipeline.synth.real_rises",
        description="Write the real rises' statistics that the synthetic cohort is fitted to "
        "(docs/synth.md, 'Motion design').",
    )
    parser.add_argument(
        "--results-dir",
        type=Path,
        default=REPO / "results" / "real_cohort",
        help="the real cohort's results (default: results/real_cohort)",
    )
    parser.add_argument(
        "--config",
        type=Path,
        default=REPO / "config" / "real_cohort.yaml",
        help="its config (subjects, trials, conditions, raw_dir)",
    )
    parser.add_argument(
        "--raw-dir",
        type=Path,
        default=None,
        help="the recordings, for their sha256 (default: the config's raw_dir)",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON written")
    parser.add_argument(
        "--check",
        action="store_true",
        help="compare with --out instead of writing; exit 1 where they differ",
    )
    args = parser.parse_args(argv)
    for path in (args.results_dir, args.config):
        if not path.exists():
            print(f"{path}: not found", file=sys.stderr)
            return 2
    try:
        doc = calibration(args.results_dir, args.config, raw_dir=args.raw_dir)
    except Exception as exc:  # InputError, a missing table: one line, non-zero exit
        print(f"{args.results_dir}: {exc}", file=sys.stderr)
        return 2
    if args.check:
        diff = compare(load(args.out), doc)
        print("\n".join(diff) if diff else f"{args.out}: statistics agree")
        return 1 if diff else 0
    args.out.write_text(dumps_json(doc))
    normal = doc["conditions"].get("normal")
    if normal:
        f = {k: normal[k] for k in SCALARS}
        print(
            f"{args.out}: normal, {normal['n']} rises: "
            + ", ".join(f"{k} {v['mean']:.3f} +- {v['sd']:.3f}" for k, v in f.items())
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
