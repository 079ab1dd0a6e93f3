"""Stage `export-opensim`: the subject model and a trial as files OpenSim 4 opens, and the check.

Reads the subject model JSON (--model) and, for a trial, its sagittal and invdyn tables.
With --osim-out: writes the subject's planar model (results/opensim/S/S.osim; bodies
foot, shank, thigh, hat with the model JSON's masses, centres of mass and inertias; pin
joints toe, ankle, knee, hip about z). With --sagittal and --invdyn (the trial's tables)
it writes into --out-dir, for trial T:

* T.mot: the OpenSim coordinates toe = phi1, ankle = phi2 - phi1, knee = phi3 - phi2,
  hip = phi4 - phi3 in degrees, the link angles low-passed as ``sts invdyn`` does
  (--lowpass-hz, the same value);
* T_loads.xml + T_loads.mot: ExternalLoads with the chair force (F_bx at P_x, F_by at
  P_y on the thigh, thesis eq. 3.2) and the foot-plate reaction on the foot;
* T_invdyn.sto: the ``sts invdyn`` torques as OpenSim generalised forces
  (``<coordinate>_moment``, both sides, N m; toe with the foot plate = eq. 5.4);
* T_id_check.json: OpenSim's InverseDynamicsTool on T.mot + T_loads.xml against
  T_invdyn.sto (max and RMS difference per coordinate), and InverseDynamicsSolver on our
  own rates (the model and loads alone). Without the ``opensim`` package (optional extra
  ``sts-pipeline[opensim]``) it says ``skipped`` with the reason; --check off never runs it;
* T_id_check.parquet beside it: the curves compared, ``check_table`` (``time_s`` and per
  coordinate ``{c}_sts_Nm``, ``{c}_opensim_tool_Nm``, ``{c}_opensim_solver_Nm``, both
  sides, generalised forces; NaN where ours is undefined), no rows when skipped.

Mapping and choices: docs/opensim.md.
"""

from __future__ import annotations

import argparse
import logging
import shutil
import tempfile
import time
from pathlib import Path

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import (
    AtomicGroup,
    dumps_json,
    provenance,
    provenance_name,
    read_json,
    read_parquet,
    sha256_file,
)
from sts_pipeline.io.layout import OPENSIM_TRIAL_FILES
from sts_pipeline.io.model_files import read_model
from sts_pipeline.io.trial import read_trial
from sts_pipeline.opensim.export import INVDYN_COLUMNS, opensim_trial, write_trial_files
from sts_pipeline.opensim.mapping import opensim_available
from sts_pipeline.opensim.model_xml import osim_document
from sts_pipeline.opensim.settings import ExportSettings
from sts_pipeline.settings import add_options
from sts_pipeline.signal import add_lowpass_argument

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", required=True, type=Path, help="subject model JSON")
    parser.add_argument("--osim-out", type=Path, default=None, help="write the .osim model here")
    parser.add_argument("--sagittal", type=Path, default=None, help="sagittal table of the trial")
    parser.add_argument("--invdyn", type=Path, default=None, help="sts invdyn table of the trial")
    parser.add_argument(
        "--osim",
        type=Path,
        default=None,
        help="the subject's .osim for the check (default: --osim-out, else OUT_DIR/<subject>.osim)",
    )
    parser.add_argument("--out-dir", type=Path, default=None, help="folder of the trial's files")
    add_options(parser, ExportSettings)
    add_lowpass_argument(parser, what="the exported coordinates (use the value sts invdyn used)")


def _write_xml(tree, path: Path) -> None:
    tree.write(path, xml_declaration=True, encoding="UTF-8")


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    trial_mode = args.sagittal is not None or args.invdyn is not None
    if trial_mode and (args.sagittal is None or args.invdyn is None or args.out_dir is None):
        raise InputError(None, "a trial needs --sagittal, --invdyn and --out-dir together")
    if args.osim_out is None and not trial_mode:
        raise InputError(None, "nothing to do: give --osim-out and/or a trial (--sagittal ...)")
    if args.check == "on" and not opensim_available():
        raise InputError(
            None,
            "--check on: the opensim package is not installed "
            "(pip install 'sts-pipeline[opensim]')",
        )
    model_json = read_json(args.model)
    model = read_model(args.model)
    subject = str(model_json.get("subject") or args.model.stem)
    doc = osim_document(model, name=subject, ankle_height_m=model_json.get("ankle_height_m"))
    if not trial_mode:
        with AtomicGroup() as group:
            _write_xml(doc, group.path(args.osim_out))
        log.info("%s: wrote %s", subject, args.osim_out)
        return

    # a trial: every input is read and checked, every file written (under its final name:
    # the loads document names its table) and checked in a temporary folder, then all of
    # them (the .osim too) move into place together, so a bad input leaves nothing new behind
    trial = args.sagittal.stem
    sag = read_trial(args.sagittal, events_optional=True)
    inv = read_parquet(args.invdyn, columns=INVDYN_COLUMNS)
    ex = opensim_trial(model, sag, inv, lowpass_hz=args.lowpass_hz, invdyn_file=args.invdyn)
    for note in ex.notes:
        log.info("%s: %s", trial, note)
    names = {kind: trial + suffix for kind, suffix in OPENSIM_TRIAL_FILES.items()}
    osim_path = args.osim or args.osim_out or args.out_dir / f"{subject}.osim"
    with tempfile.TemporaryDirectory() as tmp:
        staged = {kind: Path(tmp) / name for kind, name in names.items()}
        osim_staged = None
        if args.osim_out is not None:
            osim_staged = Path(tmp) / "model" / args.osim_out.name
            osim_staged.parent.mkdir()
            _write_xml(doc, osim_staged)
        check_osim = osim_staged if args.osim is None and osim_staged is not None else osim_path
        if args.check != "off" and not check_osim.exists():
            raise InputError(osim_path, "no .osim model for the check (give --osim)")
        write_trial_files(ex, staged, trial=trial)
        if args.check != "off":
            _check(ex, check_osim, staged, osim_path, [args.model, args.sagittal, args.invdyn],
                   subject=subject, trial=trial)  # fmt: skip
        with AtomicGroup() as group:
            if osim_staged is not None:
                shutil.copyfile(osim_staged, group.path(args.osim_out))
            for kind, src in staged.items():
                if src.exists():
                    shutil.copyfile(src, group.path(args.out_dir / names[kind]))
    if osim_staged is not None:
        log.info("%s: wrote %s", subject, args.osim_out)
    log.info("%s: OpenSim files in %s (%.2f s)", trial, args.out_dir, time.perf_counter() - t0)


def _check(ex, check_osim: Path, staged: dict[str, Path], osim_path: Path, inputs: list[Path],
           *, subject: str, trial: str) -> None:  # fmt: skip
    """Run OpenSim's inverse dynamics on the staged files (skipped without opensim) and
    write the check's JSON and curves beside them."""
    from sts_pipeline.opensim import check

    if opensim_available():
        result = check.id_check(ex, check_osim, staged["coordinates"], staged["loads"])
    else:
        result = check.skipped_check()
    log.info("%s", result.message)
    result.curves.to_parquet(staged["check_table"], index=False)
    summary = {**result.summary, "subject": subject, "trial": trial,
               "chair_source": ex.chair_source, "notes": list(ex.notes)}  # fmt: skip
    prov = provenance(inputs)
    prov["inputs"][provenance_name(osim_path)] = sha256_file(check_osim)
    staged["check"].write_text(dumps_json({**summary, "provenance": prov}))
