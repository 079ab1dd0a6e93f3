"""Generate a synthetic sit-to-stand cohort: Plug-in Gait c3d files plus their ground truth.

Reads nothing. For the subject ``--subject`` (``thesis``: the thesis's subject
and protocol, five trials; ``ci``: the same subject, two short trials facing
lab +X) it writes into ``--out``:

* ``trialNN.c3d`` (NN = 01, 02, ...): Plug-in Gait markers and virtual joint
  centres (LHJC ... HEDO) at 100 Hz in mm, lab Z up; two TYPE 2 force plates
  at 1000 Hz (plate 1 under the chair, zeroed with the chair on it; plate 2
  under the feet), PROCESSING Bodymass/Height, a ``SeatOff`` event
  (context ``General``; for tests only, the pipeline detects seat-off itself);
* ``trialNN.truth.json``: true segment lengths, Winter parameters, b_x, b_y,
  contact geometry and law, seat-off time, lab axes and facing, plate layout,
  noise levels, the trial's timing/amplitude draw, summary figures;
* ``trialNN.truth.parquet``: marker-rate ``time_s``, true phi/dphi/ddphi,
  joint centres and head point in K0, chair and feet reactions, COPs, Gamma,
  per-side joint torques, lambda, eta;
* ``cohort.json``: the subject's parameters and the list of trials;
* ``true_model.json``: the true body as a model JSON (the shape of ``results/model/S.json``),
  so ``sts invdyn --model true_model.json`` runs the inverse dynamics of the true body.

With ``--layout opensim`` the recordings are instead written in a generic OpenSim
lab layout (``sts_pipeline.synth.opensim``, docs/real_data.md): ``trialNN.trc``
(metres, Y up, medial/lateral markers, no head marker, no joint centres),
``trialNN.mot`` (one ``ground_force<k>_*`` set per foot; no chair plate) and one
``static.trc`` (standing, with ASIS markers), beside the same truth files. With
``--sit-back`` every trial is followed by its time reversal: rise, stand, sit
back down (``sts_pipeline.synth.variants``).

The motion is the project's parametric momentum-transfer rise
(``sts_pipeline.synth.motion``); seat-off happens where the rising hip brings
the stretch ratio to 1. Chair forces come from the true gauss5 law through
``sts_pipeline.model.contact_laws``; the foot plate carries the rest of
whole-body dynamics with its COP from the moment balance about the toe joint
(docs/synth.md). The same ``--seed`` gives the same bytes; every trial has
its own random stream (``numpy.random.SeedSequence(seed).spawn``). All files
of a trial appear together or not at all.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

from sts_pipeline.errors import InputError
from sts_pipeline.io.c3d_write import write_c3d
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, sha256_file
from sts_pipeline.settings import add_options
from sts_pipeline.synth import SynthTrial, build_subject, generate_trial
from sts_pipeline.synth.cohort import (
    SUBJECTS,
    draw_trial,
    subject_specs,
    trial_generators,
    with_duration,
)
from sts_pipeline.synth.opensim import opensim_files
from sts_pipeline.synth.variants import VARIANTS, sit_back
from sts_pipeline.synth_settings import SynthSettings

log = logging.getLogger(__name__)


def _variants(text: str) -> dict[str, str]:
    out = {}
    for item in filter(None, (t.strip() for t in text.split(","))):
        name, _, variant = item.partition("=")
        if variant not in VARIANTS:
            raise argparse.ArgumentTypeError(
                f"{item!r}: expected TRIAL=VARIANT with VARIANT one of {', '.join(VARIANTS)}"
            )
        out[name] = variant
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--subject",
        choices=sorted(SUBJECTS),
        default="thesis",
        help="built-in subject: 'thesis' (default, five trials), 'ci' (two short trials "
        "facing +X) or a cohort adult (docs/synth.md, 'Cohort')",
    )
    add_options(parser, SynthSettings, exclude=("motion", "duration_s"))
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument(
        "--sit-back",
        action="store_true",
        help="append each trial's time reversal: the subject sits back down",
    )
    parser.add_argument(
        "--variants",
        type=_variants,
        default={},
        metavar="TRIAL=VARIANT,...",
        help="per-trial variants, e.g. trial02=sit_back,trial03=two_rises (rise, sit back "
        "down, rise again); default: none",
    )
    add_options(parser, SynthSettings, only=("motion", "duration_s"))


def _write_trial(
    out: Path, name: str, trial: SynthTrial, *, layout: str = "plug-in-gait", rng=None
) -> None:
    with AtomicGroup() as group:
        truth = dict(trial.truth)
        if layout == "opensim":
            files = opensim_files(
                trial.truth_table, name=name, rate_hz=trial.c3d.point_rate_hz, rng=rng
            )
            group.path(out / f"{name}.trc").write_text(files.trc)
            group.path(out / f"{name}.mot").write_text(files.mot)
            if name == "trial01":  # one static trial per subject
                group.path(out / "static.trc").write_text(files.static_trc)
            truth["layout"] = "opensim (sts_pipeline.synth.opensim)"
        else:
            c3d_tmp = group.path(out / f"{name}.c3d")
            write_c3d(c3d_tmp, trial.c3d)
            truth["c3d_sha256"] = sha256_file(c3d_tmp)
        truth["provenance"] = provenance()
        group.path(out / f"{name}.truth.json").write_text(dumps_json(truth))
        trial.truth_table.to_parquet(group.path(out / f"{name}.truth.parquet"), index=False)


def run(args: argparse.Namespace) -> None:
    spec = subject_specs(args.motion)[args.subject]
    n_trials = spec.default_trials if args.trials is None else int(args.trials)
    if n_trials < 1 or n_trials > 99:
        raise InputError(None, f"--trials must be between 1 and 99, got {n_trials}")
    unknown = sorted(set(args.variants) - {f"trial{k:02d}" for k in range(1, n_trials + 1)})
    if unknown:
        raise InputError(None, f"--variants names unknown trial(s) {', '.join(unknown)}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(out, "--out exists and is not a folder")
    t_start = time.perf_counter()
    subject = build_subject(spec)
    rngs = trial_generators(args.seed, n_trials)
    names = []
    for k, rng in enumerate(rngs, start=1):
        t0 = time.perf_counter()
        params = draw_trial(spec, rng)
        if args.duration_s is not None:
            if args.duration_s < params.rise_s + 0.5:
                raise InputError(
                    None, f"--duration-s {args.duration_s} is shorter than the rise + 0.5 s"
                )
            params = with_duration(params, float(args.duration_s))
        name = f"trial{k:02d}"
        trial = generate_trial(subject, params, rng, trial=name)
        if args.sit_back:
            trial = sit_back(trial)
        elif name in args.variants:
            trial = VARIANTS[args.variants[name]](trial)
        _write_trial(out, name, trial, layout=args.layout, rng=rng)
        names.append(name)
        s = trial.truth["summary"]
        log.info(
            "%s: %.2f s, rise %.2f s, seat-off %.3f s, trunk flexion %.1f deg, "
            "peak hip/knee/ankle %.0f/%.0f/%.0f N m per side (%.2f s)",
            name,
            trial.truth["duration_s"],
            params.rise_s,
            trial.truth["seat_off_s"],
            s["peak_trunk_flexion_deg"],
            *(s["peak_tau_extension_Nm_per_side"][j] for j in ("hip", "knee", "ankle")),
            time.perf_counter() - t0,
        )
    cohort = {**subject.cohort_json(seed=args.seed, trials=names), "provenance": provenance()}
    true_model = {**subject.true_model_json(), "provenance": provenance()}
    with AtomicGroup() as group:
        group.path(out / "cohort.json").write_text(dumps_json(cohort))
        group.path(out / "true_model.json").write_text(dumps_json(true_model))
    log.info("wrote %d trials to %s in %.2f s", n_trials, out, time.perf_counter() - t_start)
