"""The demo cohort's thesis subject against its synthetic truth: sagittal, model, invdyn.

Not a speed benchmark: the figures of docs/sagittal.md ("Demo cohort": the table, the rates
and accelerations of the unsmoothed quintic spline, seat-off and the synthetic truth) and
docs/contact.md ("Results on the demo cohort": the invdyn bullet and the low-pass table).
The thesis subject as the demo makes it (sts synth -> ingest -> sagittal -> model (the
Winter estimate) -> contact); the sagittal tables, events and model against the truth
files; ``sts sagittal --chair-plate none`` for the kinematic seat-off; and ``sts invdyn``
with the defaults (chair point ``cop``) at each ``--lowpass-hz``: per cut-off the largest
RMS per side over
the whole trial (worst trial, per joint) of the torques with the measured chair force and
with the modelled one against the true torques, the e1 and eq. 5.4 toe ranges, the
whole-body residual range, and the filter's own bias: invdyn on the TRUE kinematics and
plate forces with the true body (toe torque RMS against the truth, worst trial).

    python benchmarks/lowpass_choice.py [--seed 20240 --trials 5 --cutoffs 3 3.5 4 6]
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from chair_point import JOINTS, _rms, chain, sagittal_argv

from sts_pipeline import cli

LINKS = ("phi1", "phi2", "phi3", "phi4")
POINTS = ("ankle", "knee", "hip", "head")
SEGMENTS = ("foot", "shank", "thigh", "hat")


def _crossing(t: np.ndarray, f: np.ndarray, level: float, after: float) -> float:
    """The first instant after ``after`` at which ``f`` falls below ``level`` (linear)."""
    k = int(np.flatnonzero((t > after) & (f < level))[0])
    return float(t[k - 1] + (level - f[k - 1]) * (t[k] - t[k - 1]) / (f[k] - f[k - 1]))


def _model_vs_truth(model: dict, true: dict, truth_events: dict) -> None:
    seg, tseg = ({s["name"]: s for s in m["segments"]} for m in (model, true))
    d_len = {n: 1e3 * (seg[n]["length_m"] - tseg[n]["length_m"]) for n in SEGMENTS}
    d_mass = {n: 100 * (seg[n]["mass_kg"] / tseg[n]["mass_kg"] - 1) for n in SEGMENTS}
    d_j = {n: 100 * (seg[n]["inertia_kg_m2"] / tseg[n]["inertia_kg_m2"] - 1) for n in SEGMENTS}
    ankle = 1e3 * (model["ankle_height_m"] - truth_events["ankle_height_m"])
    print("model - truth: lengths " + " ".join(f"{n} {v:+.2f}" for n, v in d_len.items())
          + f" mm (ankle height {ankle:+.2f} mm); masses "
          + " ".join(f"{n} {v:+.3f}" for n, v in d_mass.items()) + " %; inertias "
          + " ".join(f"{n} {v:+.2f}" for n, v in d_j.items()) + " %")  # fmt: skip
    b, sd = model["b_std_m"], 1e3 * max(model["b_std_m"].values())
    print(f"  b_x {model['b_x_m']:.4f} ({1e3 * (model['b_x_m'] - true['b_x_m']):+.1f} mm), "
          f"b_y {model['b_y_m']:.5f} ({1e3 * (model['b_y_m'] - true['b_y_m']):+.1f} mm); SD "
          f"over trials {1e3 * b['b_x']:.1f} / {1e3 * b['b_y']:.1f} mm (max {sd:.1f})")  # fmt: skip
    g, tg = model["contact_geometry"], true["contact_geometry"]
    print(f"  contact geometry L {g['L_m']:.4f} m, R {g['R_m']:.4f} m (truth L "
          f"{tg['L_m']:.4f}, R {tg['R_m']:.4f})")  # fmt: skip


def _contact_summary(folder: Path) -> None:
    g = json.loads((folder / "gaussian.json").read_text())
    kv = json.loads((folder / "kelvin_voigt.json").read_text())
    for name, law in (("gauss5", g), ("Kelvin-Voigt", kv)):
        cells = []
        for part in ("vertical", "horizontal"):
            fit, ref = law[part], law["reference_thesis"][part]
            params = (f"mu1 {fit['mu1_N']:.1f} N, mu2 {fit['mu2_N']:.1f} N, c "
                      f"{fit['c_N_s_m']:.0f} N s/m, " if "mu1_N" in fit else "")  # fmt: skip
            cells.append(f"{part} {params}RMSE {fit['rmse_N']:.2f} N ({fit['rmse_pct_bw']:.2f} "
                         f"% BW, R^2 {fit['r2']:.4f}), thesis parameters "
                         f"{ref['rmse_pct_bw']:.1f} % BW")  # fmt: skip
        print(f"contact {name}: " + "; ".join(cells))
    shift = g["cop_shift"]
    print(f"  COP shift seated {shift['seated_median_abs_m']:.4f} m, max before seat-off "
          f"{shift['max_abs_before_seat_off_m']:.3f} m mean, "
          f"{shift['max_abs_before_seat_off_max_m']:.3f} m max")  # fmt: skip


def _sagittal_vs_truth(root: Path, syn: Path, sag: dict[str, Path]) -> None:
    rows = {k: [] for k in ("angles", "points", "Fy", "Fx", "cop", "seat_off", "one_N",
                            "kin", "below_1N", "below_10mN")}  # fmt: skip
    for tr, path in sag.items():
        table = pd.read_parquet(path)
        true = pd.read_parquet(syn / f"{tr}.truth.parquet")
        truth_events = json.loads((syn / f"{tr}.truth.json").read_text())
        events = json.loads(path.with_name(f"{tr}.events.json").read_text())
        rows["angles"].append([np.degrees(_rms(table[f"{p}_rad"] - true[f"{p}_rad"]))
                               for p in LINKS])  # fmt: skip
        rows["points"].append([1e3 * _rms(np.hypot(table[f"{p}_x_m"] - true[f"{p}_x_m"],
                                                   table[f"{p}_y_m"] - true[f"{p}_y_m"]))
                               for p in POINTS])  # fmt: skip
        rows["Fy"].append(_rms(table["chair_Fy_N"] - true["chair_Fy_N"]))
        rows["Fx"].append(_rms(table["chair_Fx_N"] - true["chair_Fx_N"]))
        loaded = true["chair_Fy_N"].to_numpy() > 50.0
        cop = table["chair_seat_COPx_m"] - true["chair_seat_COPx_m"]
        rows["cop"].append(1e3 * _rms(cop.to_numpy()[loaded]))
        lam1 = truth_events["seat_off_s"]  # lambda = 1
        t, fy = true["time_s"].to_numpy(), true["chair_Fy_N"].to_numpy()
        onset = truth_events["rise_onset_s"]
        rows["seat_off"].append(1e3 * (events["seat_off_s"] - lam1))
        rows["one_N"].append(1e3 * (events["seat_off_s"] - _crossing(t, fy, 1.0, onset)))
        rows["below_1N"].append(1e3 * (lam1 - _crossing(t, fy, 1.0, onset)))
        rows["below_10mN"].append(1e3 * (lam1 - _crossing(t, fy, 0.01, onset)))
        kin = root / "kinematic" / path.name
        assert cli.main(sagittal_argv("thesis", root / "ingest" / tr, kin, "none")) == 0
        kin_events = json.loads(kin.with_name(f"{tr}.events.json").read_text())
        rows["kin"].append(1e3 * (kin_events["seat_off_s"] - lam1))
    ang, pts = np.array(rows["angles"]), np.array(rows["points"])
    print("sagittal - truth, per trial: link angles RMS "
          + ", ".join(f"{p} {_span(ang[:, k])}" for k, p in enumerate(LINKS)) + " deg; "
          + "points RMS " + ", ".join(f"{p} {_span(pts[:, k])}" for k, p in enumerate(POINTS))
          + f" mm; chair Fy / Fx RMS {_span(rows['Fy'])} / {_span(rows['Fx'])} N; seat COP "
          f"{_span(rows['cop'])} mm (true load > 50 N)")  # fmt: skip
    print(f"  seat-off - lambda = 1: {_span(rows['seat_off'])} ms; - the true chair force's "
          f"1 N instant: {_span(rows['one_N'])} ms; kinematic (--chair-plate none) - lambda "
          f"= 1: {_span(rows['kin'])} ms; the true force falls below 1 N "
          f"{_span(rows['below_1N'])} ms and below 0.01 N {_span(rows['below_10mN'])} ms "
          "before lambda = 1")  # fmt: skip


def _span(values) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.2f}-{hi:.2f}" if lo >= 0 else f"{lo:+.2f} to {hi:+.2f}"


def _true_kinematics(sagittal: Path, truth: pd.DataFrame, out: Path) -> Path:
    """The sagittal table with the true angles, rates, points and plate forces."""
    table = pd.read_parquet(sagittal)
    assert np.allclose(table["time_s"], truth["time_s"])
    for c in table.columns:
        if c in truth.columns and c != "time_s":
            table[c] = truth[c].to_numpy()
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_parquet(out)
    events = sagittal.with_name(sagittal.stem + ".events.json")
    shutil.copy(events, out.with_name(out.stem + ".events.json"))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=20240)
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--cutoffs", type=float, nargs="+", default=[3.0, 3.5, 4.0, 6.0])
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="lowpass_choice_"))
    syn, sag, winter = chain("thesis", seed=args.seed, trials=args.trials, root=root)
    gauss = root / "contact" / "gaussian.json"
    assert cli.main(["-q", "contact", "--sagittal", *map(str, sag.values()),
                     "--model", str(winter), "--out-dir", str(gauss.parent)]) == 0  # fmt: skip
    truth = {tr: pd.read_parquet(syn / f"{tr}.truth.parquet") for tr in sag}
    _contact_summary(gauss.parent)
    first = json.loads((syn / "trial01.truth.json").read_text())
    _model_vs_truth(json.loads(winter.read_text()),
                    json.loads((syn / "true_model.json").read_text()), first)  # fmt: skip
    _sagittal_vs_truth(root, syn, sag)

    print(f"thesis seed {args.seed}, {args.trials} trials; sagittal, unsmoothed quintic spline, "
          "RMS error against the truth per trial")  # fmt: skip
    for tr, path in sag.items():
        table, true = pd.read_parquet(path), truth[tr]
        rates = " ".join(f"{_rms(table[f'd{p}_rad_s'] - true[f'd{p}_rad_s']):.2f}" for p in LINKS)
        accels = " ".join(
            f"{_rms(table[f'dd{p}_rad_s2'] - true[f'dd{p}_rad_s2']):.0f}" for p in LINKS
        )
        true_acc = " ".join(f"{_rms(true[f'dd{p}_rad_s2']):.2f}" for p in LINKS)
        print(f"  {tr}: dphi1-4 {rates} rad/s; ddphi1-4 {accels} rad/s^2 (true ddphi RMS "
              f"{true_acc})")  # fmt: skip

    true_sag = {tr: _true_kinematics(p, truth[tr], root / "true_kin" / p.name)
                for tr, p in sag.items()}  # fmt: skip
    print("invdyn, RMS per side over the whole trial against the true torques [N m]; worst "
          "trial per joint")  # fmt: skip
    for hz in args.cutoffs:
        worst = {src: dict.fromkeys(JOINTS, 0.0) for src in ("measured", "model")}
        e1 = {j: [] for j in JOINTS}
        post, residual, residual_pct, bias, law = [], [], [], [], []
        for tr in sag:
            out = root / "invdyn" / f"{hz:g}" / f"{tr}.parquet"
            assert cli.main(["-q", "invdyn", "--sagittal", str(sag[tr]), "--model", str(winter),
                             "--contact", str(gauss), "--out", str(out),
                             "--lowpass-hz", f"{hz:g}"]) == 0  # fmt: skip
            inv, summary = pd.read_parquet(out), json.loads(out.with_suffix(".json").read_text())
            t = inv["time_s"].to_numpy()
            for j in JOINTS:
                ref = np.interp(t, truth[tr]["time_s"], truth[tr][f"tau_{j}_Nm_per_side"])
                for src in worst:
                    err = _rms(inv[f"tau_{j}_{src}_Nm_per_side"].to_numpy() - ref)
                    worst[src][j] = max(worst[src][j], err)
                e1[j].append(summary["e1_rms_Nm_per_side"][j])
            seated = t < json.loads((syn / f"{tr}.truth.json").read_text())["seat_off_s"]
            law.append([100 * _rms((inv[f"Fb{a}_model_N"] - truth[tr][f"chair_F{a}_N"])[seated])
                        / summary["body_weight_N"] for a in ("y", "x")])  # fmt: skip
            ref_toe = np.interp(t, truth[tr]["time_s"], truth[tr]["tau_toe_Nm_per_side"])
            post.append(_rms(inv["tau_toe_post_Nm_per_side"].to_numpy()))
            residual.append(summary["residual_rms_N"])
            residual_pct.append(summary["residual_rms_pct_bw"])
            out_true = root / "invdyn_true" / f"{hz:g}" / f"{tr}.parquet"
            assert cli.main(["-q", "invdyn", "--sagittal", str(true_sag[tr]),
                             "--model", str(syn / "true_model.json"), "--out", str(out_true),
                             "--lowpass-hz", f"{hz:g}"]) == 0  # fmt: skip
            inv_true = pd.read_parquet(out_true)
            bias.append(_rms(inv_true["tau_toe_measured_Nm_per_side"].to_numpy() - ref_toe))
        cells = {src: " ".join(f"{j} {v:.2f}" for j, v in w.items()) for src, w in worst.items()}
        print(f"  {hz:g} Hz: measured chair force: {cells['measured']} | modelled: "
              f"{cells['model']} | filter bias on true kinematics (toe) {max(bias):.2f} | "
              f"residual {_span(residual)} N ({_span(residual_pct)} % BW) | e1 "
              + " ".join(f"{j} {_span(v)}" for j, v in e1.items())
              + f" | eq. 5.4 toe RMS {_span(post)} | law - true chair force, seated, F_by / "
              f"F_bx {_span([v[0] for v in law])} / {_span([v[1] for v in law])} % BW")  # fmt: skip


if __name__ == "__main__":
    main()
