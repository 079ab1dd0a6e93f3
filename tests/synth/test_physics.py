"""Every generated trial is physically possible, frame by frame, in the truth and read back.

The trials are those of ``config/cohort.yaml`` (the whole cohort; the demo config's
subjects are a subset with the same seeds, checked here too): feet COP between heel and
toe joint, |Fx| <= 0.6 Fy at the feet, chair Fy >= 0 with its COP on the seat (between
the seat's back and its front edge, which lies behind the seated knee) and, where the chair
carries more than ingest's COP threshold (20 N), on the chair plate, against the truth
tables and against the forces ``sts ingest`` reads back from each c3d.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from sts_pipeline import cli
from sts_pipeline.io.recording import DEFAULT_COP_MARGIN_M
from sts_pipeline.synth.cohort import FITTED

ROOT = Path(__file__).resolve().parents[2]
MU = 0.6
#: ingest's --cop-min-force-n default: above it the chair plate's COP must be read back [N].
CHAIR_COP_LOAD_N = 20.0
#: The popliteal fossa lies about this far behind the knee joint centre [m]: a seat's front
#: edge is behind it (docs/synth.md, "The seat and the chair plate").
POPLITEAL_BEHIND_KNEE_M = 0.05


def _synth_entries(name: str) -> list[dict]:
    return yaml.safe_load((ROOT / "config" / name).read_text())["synth"]


def test_demo_cohort_is_part_of_the_whole_cohort():
    """The same subjects and seeds; the demo keeps the designed motion (docs/synth.md,
    "With the fitted motion": one fitted subject, measured on the whole cohort only)."""
    whole = {e["subject"]: e for e in _synth_entries("cohort.yaml")}
    for entry in _synth_entries("config.yaml"):
        assert entry.get("motion", "designed") == "designed"
        assert {k: v for k, v in whole[entry["subject"]].items() if k != "motion"} == entry


@pytest.fixture(scope="module")
def cohort(tmp_path_factory) -> list[tuple[dict, Path]]:
    """Every trial of config/cohort.yaml written by ``sts synth``; c3d trials ingested."""
    root = tmp_path_factory.mktemp("cohort")
    trials = []
    for entry in _synth_entries("cohort.yaml"):
        out = root / entry["subject"]
        args = ["-q", "synth", "--subject", entry["cohort"], "--trials", str(entry["trials"])]
        args += ["--seed", str(entry["seed"]), "--out", str(out)]
        args += ["--layout", entry.get("layout", "plug-in-gait")]
        args += ["--motion", entry.get("motion", "designed")]
        args += ["--sit-back"] if entry.get("sit_back") else []
        variants = ",".join(f"{t}={v}" for t, v in (entry.get("variants") or {}).items())
        args += ["--variants", variants] if variants else []
        assert cli.main(args) == 0
        for k in range(1, entry["trials"] + 1):
            name = f"trial{k:02d}"
            c3d = out / f"{name}.c3d"
            if c3d.exists():
                ing = root / "ingest" / entry["subject"] / name
                assert cli.main(["-q", "ingest", str(c3d), "--out", str(ing)]) == 0
            trials.append((entry, out / name))
    return trials


def _support(meta: dict) -> dict:
    return meta["support"]


def test_truth_is_physically_possible_frame_by_frame(cohort):
    worst = {"feet_cop_m": -np.inf, "mu": 0.0}
    for entry, stem in cohort:
        table = pd.read_parquet(f"{stem}.truth.parquet")
        meta = json.loads(Path(f"{stem}.truth.json").read_text())
        sp, where = _support(meta), f"{entry['subject']}/{stem.name}"
        fy, fx, cop = (table[c].to_numpy() for c in ("feet_Fy_N", "feet_Fx_N", "feet_COPx_m"))
        assert np.all(fy > 0), where
        assert np.all(np.isfinite(cop)), where
        assert np.all(cop >= sp["heel_x_m"]) and np.all(cop <= sp["toe_x_m"]), where
        assert np.all(np.abs(fx) <= MU * fy), where
        chair_fy = table["chair_Fy_N"].to_numpy()
        assert np.all(chair_fy >= 0.0), where
        loaded = chair_fy > 1.0
        seat = table["chair_seat_COPx_m"].to_numpy()[loaded]
        assert np.all(seat >= sp["seat_back_x_m"]) and np.all(seat <= sp["seat_front_x_m"]), where
        # a real seat: its front edge behind the popliteal fossa of the seated knee
        assert sp["seat_front_x_m"] <= table["knee_x_m"].iloc[0] - POPLITEAL_BEHIND_KNEE_M, where
        assert sp["seat_back_x_m"] < table["hip_x_m"].iloc[0] < sp["seat_front_x_m"], where
        # the chair's plate: where the load's line of action meets its surface, on it
        lo, hi = _plate_extent_x(meta, "chair")
        on_plate = table["chair_COPx_m"].to_numpy()[chair_fy > CHAIR_COP_LOAD_N]
        assert np.all(on_plate >= lo) and np.all(on_plate <= hi), where
        excess = np.maximum(sp["heel_x_m"] - cop, cop - sp["toe_x_m"])  # < 0: inside
        worst["feet_cop_m"] = max(worst["feet_cop_m"], float(np.max(excess)))
        worst["mu"] = max(worst["mu"], float(np.max(np.abs(fx) / fy)))
    # the margins the design keeps (docs/synth.md): inside by >= 5 mm, friction <= 0.55
    assert worst["feet_cop_m"] < -0.005, worst
    assert worst["mu"] < 0.55, worst


def _plate_extent_x(meta: dict, role: str) -> tuple[float, float]:
    """K0 x extent of the plate with ``role`` (from its corners in the truth) [m]."""
    plate = next(p for p in meta["plates"] if p["role"] == role)
    x = _to_k0(np.asarray(plate["corners_m"]), meta["lab_frame"])[:, 0]
    return float(x.min()), float(x.max())


def _to_k0(xyz: np.ndarray, lab: dict) -> np.ndarray:
    rel = xyz - np.asarray(lab["origin_m"])
    return np.stack([rel @ np.asarray(lab["forward_axis"]), rel @ lab["vertical_axis"]], -1)


def _chair_unloads_to_noise(t: np.ndarray, cfy: np.ndarray, meta: dict, stem) -> None:
    """The chair plate's vertical load read back, where the truth's chair force is zero:
    the plates' noise model (``cohort.NoiseLevels``: white, ``plate_force_noise_N`` SD per channel
    at the analog rate, an offset of at most ``plate_force_offset_N``) and nothing else.

    A single sample is not bounded: over the cohort's ~60 000 unloaded samples the white
    noise's extreme reaches ~5 SD (m178 trial02: -8.8 N, offset -1.8 N and a 4.7 SD sample,
    its neighbours within 2 SD). A load the plate cannot follow (an undershoot of a fast
    unloading, a chair-law overshoot, the plate's filtering) lasts longer than 10 ms: the
    10 ms mean (the noise floor of ``chair_seat_off``) is bounded at the offset plus 6 of its
    SDs, and the residual is white with the model's SD.
    """
    noise = meta["noise"]
    sd, off = float(noise["plate_force_noise_N"]), float(noise["plate_force_offset_N"])
    truth = pd.read_parquet(f"{stem}.truth.parquet")
    unloaded = np.interp(t, truth["time_s"], truth["chair_Fy_N"]) == 0.0
    assert unloaded.sum() > 500, stem
    r = cfy[unloaded] - cfy[unloaded].mean()
    assert abs(cfy[unloaded].mean()) <= off + 4 * sd / np.sqrt(unloaded.sum()), stem
    assert r.std() == pytest.approx(sd, rel=0.1), stem
    assert abs(np.corrcoef(r[:-1], r[1:])[0, 1]) < 0.1, stem  # white: no filtering, no lag
    k = int(round(0.01 * float(meta["analog_rate_hz"])))
    assert np.all(np.convolve(cfy, np.ones(k) / k, "valid") >= -(off + 6 * sd / np.sqrt(k))), stem


def test_ingested_plates_are_physically_possible(cohort):
    """What `sts ingest` reads back: the same constraints up to the plates' noise."""
    n_checked = 0
    for entry, stem in cohort:
        ing = stem.parent.parent / "ingest" / entry["subject"] / stem.name
        if not ing.exists():
            continue
        meta = json.loads(Path(f"{stem}.truth.json").read_text())
        lab, sp, bw = meta["lab_frame"], _support(meta), meta["body_mass_kg"] * 9.81
        fwd, up = np.asarray(lab["forward_axis"]), np.asarray(lab["vertical_axis"])
        f = pd.read_parquet(ing / "forces.parquet")
        roles = {p["role"]: p["index"] for p in meta["plates"]}
        feet = [p["index"] for p in meta["plates"] if p["role"].startswith("feet")]
        F = sum(f[[f"fp{p}_F{c}_N" for c in "xyz"]].to_numpy() for p in feet)
        fx, fy = F @ fwd, F @ up
        assert np.all(np.abs(fx) <= MU * fy + 8.0), stem  # noise 1.5 N, offsets <= 2 N
        for p in feet:  # each foot plate's COP on the foot where it carries load
            Fp = f[[f"fp{p}_F{c}_N" for c in "xyz"]].to_numpy() @ up
            cop = _to_k0(f[[f"fp{p}_COP{c}_m" for c in "xyz"]].to_numpy(), lab)[:, 0]
            ok = (Fp > 0.1 * bw / len(feet)) & np.isfinite(cop)
            assert ok.sum() > 100
            assert np.all(cop[ok] >= sp["heel_x_m"] - 0.01), stem
            assert np.all(cop[ok] <= sp["toe_x_m"] + 0.01), stem
        c = roles["chair"]
        Fc = f[[f"fp{c}_F{k}_N" for k in "xyz"]].to_numpy()
        cfx, cfy = Fc @ fwd, Fc @ up
        _chair_unloads_to_noise(f["time_s"].to_numpy(), cfy, meta, stem)
        cop_k0 = _to_k0(f[[f"fp{c}_COP{k}_m" for k in "xyz"]].to_numpy(), lab)
        cop = cop_k0[:, 0]
        # every frame with more than the threshold load has its COP read back: on the
        # plate within ingest's default margin (the plates' noise moves a 30 N COP ~3 cm)
        read = cfy > CHAIR_COP_LOAD_N + 8.0
        assert np.all(np.isfinite(cop[read])), stem
        lo, hi = _plate_extent_x(meta, "chair")
        margin = DEFAULT_COP_MARGIN_M
        assert np.all(cop[read] >= lo - margin) and np.all(cop[read] <= hi + margin), stem
        ok = (cfy > 100.0) & np.isfinite(cop)
        lift = sp["seat_height_m"] - cop_k0[ok, 1]  # seat above the plate surface
        seat = cop[ok] + lift * cfx[ok] / cfy[ok]
        assert np.all(seat >= sp["seat_back_x_m"] - 0.01), stem
        assert np.all(seat <= sp["seat_front_x_m"] + 0.01), stem
        n_checked += 1
    assert n_checked >= 15


@pytest.mark.parametrize("name", sorted(FITTED))
def test_fitted_rises_keep_the_feet_cop_on_the_foot_over_the_whole_draw(name):
    """A fitted rise (``cohort.FITTED``) sits on its physics constraints, so the extreme
    trials are not enough: every corner of the trials' draw (``design.corner_trials``: rise
    duration x flexion x the standing posture's final angles) keeps the feet COP 5 mm inside
    heel..toe and |Fx| <= 0.55 Fy with the stored (rounded) entry (docs/synth.md)."""
    from sts_pipeline.synth import build_subject
    from sts_pipeline.synth.cohort import subject_specs
    from sts_pipeline.synth.design import corner_trials, extreme_trials, violations

    spec = subject_specs("real")[name]
    subject = build_subject(spec)
    flexion = 0.5 * sum(spec.trunk_flexion_rad)
    trials = [*extreme_trials(spec, flexion), *corner_trials(spec)]
    assert len(trials) == 13
    for p in trials:
        _, excess, mu, _ = violations(subject, spec.leg_path, p, margin_m=0.005)
        assert excess < 0.0 and mu < 0.55, (name, p, excess, mu)
