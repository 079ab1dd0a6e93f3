"""Bad input on every stage's command line: one error line, exit 2, nothing written or lost.

A small valid input set (the ``ci`` cohort, two trials, run through the stages
with the workflow's command lines) is built once per session. Each case copies
it, breaks one input (or passes one bad option value) and runs the stage twice:

* into a fresh output location: exit code 2, exactly one line on stderr,
  ``sts <stage>: error: <file>: <problem>`` naming the broken file, and no
  file created;
* onto the outputs of the good run: the same, and every file of the tree
  (good outputs included) is byte-for-byte unchanged, no temporary left over.

The stages run in-process through ``sts_pipeline.cli.main`` (fast); a few cases
also run as a real subprocess, where log lines share stderr with the error line.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib
import json
import re
import shutil
import subprocess
import sys
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sts_pipeline import cli

TRIALS = ("trial01", "trial02")
SIM_RUN = "one_inertia_analytic"


# --------------------------------------------------------------------------- command lines
# The workflow's command lines (workflow/rules/*.smk) with the ci config's values; ``w`` is
# the root of the inputs, ``o`` the root the outputs go under (``w`` itself: rerun over the
# good outputs; ``w / "fresh"``: a new location).


def argv_synth(w: Path, o: Path) -> list[str]:
    return ["synth", "--subject", "ci", "--trials", "2", "--seed", "7", "--out", str(o / "raw")]


def argv_ingest(w: Path, o: Path, trial: str = "trial02") -> list[str]:
    return [
        "ingest",
        str(w / f"raw/{trial}.c3d"),
        "--out",
        str(o / f"ingest/ci/{trial}"),
        "--subject",
        "ci",
        "--trial",
        trial,
        "--max-gap-s",
        "0.1",
        "--cop-min-force-n",
        "20",
    ]


def argv_sagittal(w: Path, o: Path, trial: str = "trial02") -> list[str]:
    return [
        "sagittal",
        "--ingest-dir",
        str(w / f"ingest/ci/{trial}"),
        "--out",
        str(o / f"sagittal/ci/{trial}.parquet"),
        "--events-out",
        str(o / f"sagittal/ci/{trial}.events.json"),
        *("--foot-length-m 0.17 --head-offset-m 0.1536 --chair-plate 1 --feet-plate 2").split(),
        *("--body-mass-kg 48 --chair-height-m 0.45 --rise first_complete").split(),
        *("--forward-axis auto --seat-off-threshold-bw 0.02").split(),
    ]


def argv_model(w: Path, o: Path) -> list[str]:
    return [
        "model",
        "--sagittal",
        *(str(w / f"sagittal/ci/{t}.parquet") for t in TRIALS),
        "--out",
        str(o / "model/ci.json"),
        "--figure",
        str(o / "model/ci_segment_lengths.png"),
        *("--height-m 1.59 --mass-kg 48 --foot-length-m 0.17 --chair-height-m 0.45").split(),
        *("--b-x-m 0.3156 --b-y-m 0.0403 --eta-seated 0.5 --subject ci").split(),
    ]


def argv_anthropometry(w: Path, o: Path) -> list[str]:
    return [
        "anthropometry",
        *("--height-m 1.59 --mass-kg 48 --lengths-m 0.17 0.3717 0.3771 0.7742").split(),
        "--out",
        str(o / "anthropometry.json"),
    ]


def argv_contact(w: Path, o: Path) -> list[str]:
    return [
        "contact",
        "--model",
        str(w / "model/ci.json"),
        "--sagittal",
        *(str(w / f"sagittal/ci/{t}.parquet") for t in TRIALS),
        "--out-dir",
        str(o / "contact/ci"),
        "--figures-dir",
        str(o / "contact/ci/figures"),
        *("--starts 2 --lowpass-hz 3.5").split(),
    ]


def _dynamics_inputs(w: Path) -> list[str]:
    return [
        "--sagittal",
        str(w / "sagittal/ci/trial02.parquet"),
        "--model",
        str(w / "model/ci.json"),
        "--contact",
        str(w / "contact/ci/gaussian.json"),
    ]


def argv_invdyn(w: Path, o: Path) -> list[str]:
    return [
        "invdyn",
        *_dynamics_inputs(w),
        "--out",
        str(o / "invdyn/ci/trial02.parquet"),
        *("--lowpass-hz 3.5").split(),
    ]


def argv_simulate(w: Path, o: Path) -> list[str]:
    return [
        "simulate",
        *_dynamics_inputs(w),
        "--invdyn",
        str(w / "invdyn/ci/trial02.parquet"),
        *("--approach one --posture inertia --controller analytic --t-end-s 7").split(),
        "--out",
        str(o / f"simulate/ci/trial02/{SIM_RUN}.parquet"),
        *("--lowpass-hz 3.5").split(),
    ]


def argv_whatif(w: Path, o: Path) -> list[str]:
    return [
        "whatif",
        *_dynamics_inputs(w),
        *("--knee-strengths 0.15 0.5 --t-end-s 0.5").split(),
        "--out",
        str(o / "whatif/ci/trial02_knee.parquet"),
    ]


def argv_baseline(w: Path, o: Path) -> list[str]:
    return [
        "baseline",
        *_dynamics_inputs(w),
        "--invdyn",
        str(w / "invdyn/ci/trial02.parquet"),
        *("--max-iterations 1 --init thesis").split(),
        "--out",
        str(o / "baseline/ci/trial02.parquet"),
    ]


def argv_report(w: Path, o: Path) -> list[str]:
    return [
        "report",
        "--results",
        str(w),
        "--out",
        str(o / "report"),
        "--logs",
        str(w / "logs"),
    ]


def argv_export_osim(w: Path, o: Path) -> list[str]:
    return ["export-opensim", "--model", str(w / "model/ci.json"), "--osim-out",
            str(o / "opensim/ci/ci.osim")]  # fmt: skip


def argv_export_opensim(w: Path, o: Path) -> list[str]:
    return [
        "export-opensim",
        "--model",
        str(w / "model/ci.json"),
        "--osim",
        str(w / "opensim/ci/ci.osim"),
        "--sagittal",
        str(w / "sagittal/ci/trial02.parquet"),
        "--invdyn",
        str(w / "invdyn/ci/trial02.parquet"),
        "--out-dir",
        str(o / "opensim/ci"),
        *("--lowpass-hz 3.5").split(),
    ]


def argv_moco(w: Path, o: Path) -> list[str]:
    return [
        "moco",
        "--sagittal",
        str(w / "sagittal/ci/trial02.parquet"),
        "--invdyn",
        str(w / "invdyn/ci/trial02.parquet"),
        "--model",
        str(w / "model/ci.json"),
        "--window-from",
        str(w / f"simulate/ci/trial02/{SIM_RUN}.json"),
        "--out",
        str(o / "simulate/ci/trial02/moco.json"),
        *("--lowpass-hz 3.5").split(),
    ]


def argv_template(w: Path, o: Path) -> list[str]:
    return ["template", "--results-dir", str(w), "--rise", "ci", "trial01", "--rise", "ci",
            "trial02", "--scaling", "height",
            "--out", str(o / "predict/template.json")]  # fmt: skip


def argv_predict(w: Path, o: Path) -> list[str]:
    return ["predict", "--template", str(w / "predict/template.json"),
            *("--height-m 1.59 --mass-kg 48 --chair-height-m 0.45").split(),
            "--out", str(o / "predict/ci/base.parquet")]  # fmt: skip


def argv_validate_prediction(w: Path, o: Path) -> list[str]:
    return ["validate-prediction", "--results-dir", str(w), "--rise", "ci", "trial01", "--rise",
            "ci", "trial02", "--group-by", "trial", "--scaling", "height",
            "--out", str(o / "predict/validation.csv")]  # fmt: skip


def argv_truth(w: Path, o: Path) -> list[str]:
    return ["truth", "--synth-dir", str(w / "raw"), "--subject", "ci",
            "--out", str(o / "truth/ci.json")]  # fmt: skip


def argv_compile(w: Path, o: Path) -> list[str]:
    return ["compile", "--out", str(o / "numba_cache.json")]


def argv_init(w: Path, o: Path) -> list[str]:
    return ["init", str(w / "raw"), "--out", str(o / "init/ci.yaml")]


def argv_invdyn_trial01(w: Path, o: Path) -> list[str]:
    argv = argv_invdyn(w, o)
    return [a.replace("trial02", "trial01") for a in argv]


ARGV: dict[str, Callable[[Path, Path], list[str]]] = {
    "synth": argv_synth,
    "ingest": argv_ingest,
    "sagittal": argv_sagittal,
    "model": argv_model,
    "anthropometry": argv_anthropometry,
    "contact": argv_contact,
    "invdyn": argv_invdyn,
    "simulate": argv_simulate,
    "whatif": argv_whatif,
    "baseline": argv_baseline,
    "report": argv_report,
    "export-opensim": argv_export_opensim,
    "moco": argv_moco,
    "template": argv_template,
    "predict": argv_predict,
    "validate-prediction": argv_validate_prediction,
    "truth": argv_truth,
    "compile": argv_compile,
    "init": argv_init,
}


# --------------------------------------------------------------------------- running


@dataclass(frozen=True)
class Outcome:
    code: int
    stderr: str


def run_inprocess(argv: Sequence[str], capsys: pytest.CaptureFixture[str]) -> Outcome:
    """``sts -q <argv>`` in this process; warnings of the stage are not the point here."""
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            code = cli.main(["-q", *argv])
        except SystemExit as exc:  # argparse rejects an option value
            code = exc.code
    return Outcome(code=code, stderr=capsys.readouterr().err)


def run_subprocess(argv: Sequence[str]) -> Outcome:
    result = subprocess.run(
        [sys.executable, "-m", "sts_pipeline.cli", *argv],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return Outcome(code=result.returncode, stderr=result.stderr)


def tree_digest(root: Path) -> dict[str, str]:
    """Content hash of every file under ``root`` (relative path -> sha256)."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="session")
def good_tree(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Valid inputs and outputs of every stage for the ci cohort (built once)."""
    w = tmp_path_factory.mktemp("sts_good")
    steps = [argv_synth(w, w)]
    for trial in TRIALS:
        steps += [argv_ingest(w, w, trial), argv_sagittal(w, w, trial)]
    steps += [argv_model(w, w), argv_anthropometry(w, w), argv_contact(w, w)]
    steps += [argv_invdyn(w, w), argv_simulate(w, w), argv_baseline(w, w)]
    steps += [argv_export_osim(w, w), argv_export_opensim(w, w)]  # moco: too slow for here
    steps += [argv_invdyn_trial01(w, w), argv_template(w, w), argv_predict(w, w)]
    for argv in steps:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            code = cli.main(["-q", *argv])
        assert code == 0, f"good run failed: sts {' '.join(argv)}"
    # The real report takes seconds; a stand-in is enough to see that it survives.
    (w / "report").mkdir()
    (w / "report/index.html").write_text("<html>earlier report</html>\n")
    (w / "report/summary.csv").write_text("method,value\nearlier,1\n")
    return w


@pytest.fixture
def work(good_tree: Path, tmp_path: Path) -> Path:
    """A private copy of the good tree that a test may break."""
    w = tmp_path / "w"
    shutil.copytree(good_tree, w)
    return w


# --------------------------------------------------------------------------- breaking inputs


def remove(path: Path) -> None:
    path.unlink()


def truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])


def empty(path: Path) -> None:
    path.write_bytes(b"")


def garbage(path: Path) -> None:
    path.write_bytes(bytes(range(256)) * 64)


def remove_tree(path: Path) -> None:
    shutil.rmtree(path)


def make_directory(path: Path) -> None:
    path.unlink(missing_ok=True)
    path.mkdir(parents=True)


def make_file(path: Path) -> None:
    shutil.rmtree(path, ignore_errors=True)
    path.write_text("a file where a folder belongs\n")


def json_value(value: object) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        path.write_text(json.dumps(value))

    return mutate


def json_edit(edit: Callable[[dict], None]) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        data = json.loads(path.read_text())
        edit(data)
        path.write_text(json.dumps(data))

    return mutate


def drop_key(*keys: str) -> Callable[[dict], None]:
    def edit(data: dict) -> None:
        for key in keys:
            data.pop(key)

    return edit


def set_key(key: str, value: object) -> Callable[[dict], None]:
    def edit(data: dict) -> None:
        data[key] = value

    return edit


def segment_key(index: int, key: str, value: object) -> Callable[[dict], None]:
    def edit(model: dict) -> None:
        model["segments"][index][key] = value

    return edit


def shift_rises(by_s: float) -> Callable[[dict], None]:
    """Every rise time later by ``by_s`` (the events of a longer trial)."""

    def edit(events: dict) -> None:
        for rise in events["rises"]:
            for key in ("start_s", "seat_off_s", "standing_s"):
                rise[key] += by_s

    return edit


def segment_mass(index: int, mass_kg: float) -> Callable[[Path], None]:
    def edit(model: dict) -> None:
        model["segments"][index]["mass_kg"] = mass_kg

    return json_edit(edit)


def _select(columns: Sequence[str], prefixes: tuple[str, ...]) -> list[str]:
    return [c for c in columns if c.startswith(prefixes)]


def drop_columns(*prefixes: str) -> Callable[[Path], None]:
    """Remove every column whose name starts with one of ``prefixes``."""

    def mutate(path: Path) -> None:
        table = pd.read_parquet(path)
        dropped = _select(table.columns, prefixes)
        assert dropped, f"no column of {path} starts with {prefixes}"
        table.drop(columns=dropped).to_parquet(path, index=False)

    return mutate


def nan_columns(*prefixes: str) -> Callable[[Path], None]:
    """Set every column whose name starts with one of ``prefixes`` to NaN."""

    def mutate(path: Path) -> None:
        table = pd.read_parquet(path)
        chosen = _select(table.columns, prefixes)
        assert chosen, f"no column of {path} starts with {prefixes}"
        table[chosen] = np.nan
        table.to_parquet(path, index=False)

    return mutate


def keep_rows(n: int) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        pd.read_parquet(path).head(n).to_parquet(path, index=False)

    return mutate


def constant_time(path: Path) -> None:
    table = pd.read_parquet(path)
    table["time_s"] = 0.0
    table.to_parquet(path, index=False)


# --------------------------------------------------------------------------- cases


@dataclass(frozen=True)
class Case:
    """``stage`` run with the files ``targets`` (relative to the tree) broken by ``mutate``
    and/or the options ``extra`` appended (``{w}`` stands for the tree). The error line
    must name one of the targets (or ``names``, formatted the same way)."""

    id: str
    stage: str
    targets: tuple[str, ...] = ()
    mutate: Callable[[Path], None] | None = None
    extra: tuple[str, ...] = ()
    names: str | None = None

    def argv(self, w: Path, o: Path) -> list[str]:
        return [*ARGV[self.stage](w, o), *(e.format(w=w) for e in self.extra)]

    def accepted_names(self, w: Path) -> list[Path | str]:
        if self.names is not None:
            return [self.names.format(w=w)]
        return [w / t for t in self.targets]


def file(stage: str, what: str, target: str, mutate: Callable[[Path], None]) -> Case:
    return Case(f"{stage}-{what}", stage, (target,), mutate)


def option(stage: str, what: str, *extra: str, names: str) -> Case:
    return Case(f"{stage}-{what}", stage, extra=extra, names=names)


SAG = "sagittal/ci/trial02.parquet"
EVENTS = "sagittal/ci/trial02.events.json"
SAG1 = "sagittal/ci/trial01.parquet"
EVENTS1 = "sagittal/ci/trial01.events.json"
MODEL = "model/ci.json"
GAUSS = "contact/ci/gaussian.json"
INVDYN = "invdyn/ci/trial02.parquet"
INGEST = "ingest/ci/trial02"
C3D = "raw/trial02.c3d"
HEAD_MARKERS = ("HEDO", "LFHD", "RFHD", "LBHD", "RBHD", "C7_", "LSHO", "RSHO")


def dynamics_cases(stage: str) -> list[Case]:
    """Bad inputs that invdyn, simulate and baseline share (sagittal, events, model, contact)."""
    return [
        file(stage, "sagittal-missing", SAG, remove),
        file(stage, "sagittal-truncated", SAG, truncate),
        file(stage, "sagittal-no-phi3", SAG, drop_columns("phi3_rad")),
        file(stage, "sagittal-nan-angles", SAG, nan_columns("phi", "dphi", "ddphi")),
        file(stage, "events-is-a-list", EVENTS, json_value([1, 2])),
        file(stage, "model-missing", MODEL, remove),
        file(stage, "model-not-json", MODEL, garbage),
        file(stage, "model-is-a-list", MODEL, json_value([])),
        file(stage, "model-negative-mass", MODEL, segment_mass(2, -7.0)),
        file(stage, "model-no-segments", MODEL, json_edit(drop_key("segments"))),
        # the ranges of a person applied to the model file (sts_pipeline/person.py)
        file(stage, "model-body-mass-1e30", MODEL, json_edit(set_key("mass_kg", 1e30))),
        file(stage, "model-segment-mass-1e30", MODEL, segment_mass(3, 1e30)),
        file(stage, "model-height-103m", MODEL, json_edit(set_key("height_m", 103.0))),
        file(stage, "model-link-130m", MODEL, json_edit(segment_key(1, "length_m", 130.0))),
        # events of another trial: times off the table's clock (io/plausibility.check_events)
        file(stage, "events-rises-after-the-table", EVENTS, json_edit(shift_rises(100.0))),
        file(
            stage,
            "events-seat-off-before-the-table",
            EVENTS,
            json_edit(set_key("seat_off_s", -5.0)),
        ),
        file(stage, "contact-missing", GAUSS, remove),
        file(stage, "contact-truncated", GAUSS, truncate),
        file(stage, "contact-is-a-string", GAUSS, json_value("gauss5")),
        file(stage, "contact-no-vertical", GAUSS, json_edit(drop_key("vertical"))),
        Case(
            f"{stage}-out-is-a-directory", stage, ("adir",), make_directory, ("--out", "{w}/adir")
        ),
    ]


CASES: list[Case] = [
    # synth reads nothing: only option values and the output folder can be bad
    option("synth", "zero-trials", "--trials", "0", names="--trials"),
    option("synth", "negative-duration", "--duration-s", "-1", names="--duration-s"),
    Case("synth-out-is-a-file", "synth", ("raw",), make_file),
    # compile reads nothing either: only its output location can be bad
    Case("compile-out-is-a-directory", "compile", ("adir",), make_directory, ("--out", "{w}/adir")),
    # init reads every recording of a folder: a broken one, a missing folder, a bad output
    file("init", "truncated", C3D, truncate),
    file("init", "garbage", C3D, garbage),
    Case("init-folder-missing", "init", ("raw",), remove_tree),
    Case("init-out-is-a-directory", "init", ("adir",), make_directory, ("--out", "{w}/adir")),
    # ingest
    file("ingest", "missing", C3D, remove),
    file("ingest", "empty", C3D, empty),
    file("ingest", "truncated", C3D, truncate),
    file("ingest", "garbage", C3D, garbage),
    option("ingest", "negative-max-gap", "--max-gap-s", "-1", names="--max-gap-s"),
    Case("ingest-out-is-a-file", "ingest", ("ingest/ci",), make_file),
    # sagittal: ingest folder files
    file("sagittal", "markers-missing", f"{INGEST}/markers.parquet", remove),
    file("sagittal", "markers-truncated", f"{INGEST}/markers.parquet", truncate),
    file("sagittal", "markers-no-time", f"{INGEST}/markers.parquet", drop_columns("time_s")),
    file("sagittal", "markers-no-head", f"{INGEST}/markers.parquet", drop_columns(*HEAD_MARKERS)),
    file("sagittal", "markers-all-nan", f"{INGEST}/markers.parquet", nan_columns("L", "R")),
    file("sagittal", "forces-missing", f"{INGEST}/forces.parquet", remove),
    file("sagittal", "forces-no-chair-plate", f"{INGEST}/forces.parquet", drop_columns("fp1")),
    file("sagittal", "forces-no-plates", f"{INGEST}/forces.parquet", drop_columns("fp")),
    file("sagittal", "meta-missing", f"{INGEST}/meta.json", remove),
    file("sagittal", "meta-not-json", f"{INGEST}/meta.json", truncate),
    file("sagittal", "meta-is-a-list", f"{INGEST}/meta.json", json_value([])),
    file("sagittal", "meta-no-lab-frame", f"{INGEST}/meta.json", json_edit(drop_key("lab_frame"))),
    Case(
        "sagittal-chair-plate-3",
        "sagittal",
        (f"{INGEST}/forces.parquet",),
        None,
        ("--chair-plate", "3"),
    ),
    option("sagittal", "forward-axis-w", "--forward-axis", "+w", names="'+w'"),
    # model
    file("model", "sagittal-missing", SAG1, remove),
    file("model", "sagittal-truncated", SAG1, truncate),
    file("model", "sagittal-no-thigh", SAG1, drop_columns("thigh_length_m")),
    file("model", "sagittal-nan-angles", SAG, nan_columns("phi", "dphi", "ddphi")),
    file("model", "sagittal-nan-lengths", SAG, nan_columns("shank", "thigh", "ankle")),
    file("model", "events-missing", EVENTS1, remove),
    file("model", "events-is-a-list", EVENTS1, json_value([])),
    file("model", "events-no-rises", EVENTS1, json_edit(drop_key("rises"))),
    option("model", "negative-mass", "--mass-kg", "-48", names="--mass-kg"),
    option("model", "negative-height", "--height-m", "-1.59", names="--height-m"),
    option("model", "nan-foot-length", "--foot-length-m", "nan", names="--foot-length-m"),
    # anthropometry (reads nothing)
    option("anthropometry", "negative-mass", "--mass-kg", "-48", names="--mass-kg"),
    option("anthropometry", "zero-height", "--height-m", "0", names="--height-m"),
    option(
        "anthropometry",
        "zero-length",
        "--lengths-m",
        "0.17",
        "0",
        "0.38",
        "0.77",
        names="--lengths-m",
    ),  # fmt: skip
    # contact
    file("contact", "model-missing", MODEL, remove),
    file("contact", "model-truncated", MODEL, truncate),
    file("contact", "model-is-a-list", MODEL, json_value([])),
    file("contact", "model-negative-mass", MODEL, segment_mass(3, -30.0)),
    file("contact", "model-no-geometry", MODEL, json_edit(drop_key("contact_geometry"))),
    file("contact", "sagittal-missing", SAG, remove),
    file("contact", "sagittal-truncated", SAG, truncate),
    file("contact", "sagittal-no-phi3", SAG, drop_columns("phi3_rad")),
    file("contact", "events-missing", EVENTS, remove),
    file("contact", "events-is-a-list", EVENTS, json_value([])),
    file("contact", "events-rise-7", EVENTS, json_edit(lambda d: d.update(selected_rise=7))),
    # a broken trial is skipped with a warning (docs/contact.md); with none left, exit 2
    Case(
        "contact-all-nan-angles",
        "contact",
        (SAG1, SAG),
        nan_columns("phi"),
        names="{w}/sagittal/ci/trial01.parquet: phi1..phi4 are not finite at every sample",
    ),
    # a subject-level problem (each trial's reason is logged as a warning before it)
    Case(
        "contact-no-chair-plate",
        "contact",
        (SAG1, SAG),
        drop_columns("chair_"),
        names="no trial of subject ci has a chair plate",
    ),  # fmt: skip
    *dynamics_cases("invdyn"),
    file("invdyn", "events-missing", EVENTS, remove),
    *dynamics_cases("simulate"),
    file("simulate", "events-no-rises", EVENTS, json_edit(drop_key("rises"))),
    file("simulate", "invdyn-missing", INVDYN, remove),
    file("simulate", "invdyn-truncated", INVDYN, truncate),
    *dynamics_cases("whatif"),
    file("whatif", "events-no-rises", EVENTS, json_edit(drop_key("rises"))),
    option("whatif", "zero-strength", "--knee-strengths", "0.1", "0", names="--knee-strengths"),
    option(
        "whatif", "negative-tolerance", "--stand-tolerance-m", "-1", names="--stand-tolerance-m"
    ),  # fmt: skip
    *dynamics_cases("baseline"),
    file("baseline", "events-missing", EVENTS, remove),
    file("baseline", "events-no-rises", EVENTS, json_edit(drop_key("rises"))),
    file("baseline", "invdyn-missing", INVDYN, remove),
    file("baseline", "invdyn-truncated", INVDYN, truncate),
    # probes
    option("synth", "negative-seed", "--seed", "-1", names="--seed"),
    option("ingest", "negative-cop-min", "--cop-min-force-n", "-5", names="--cop-min-force-n"),
    option("sagittal", "rise-9", "--rise", "9", names="--rise 9"),
    option("sagittal", "rise-word", "--rise", "last", names="--rise"),
    option("sagittal", "negative-foot", "--foot-length-m", "-0.17", names="--foot-length-m"),
    option("sagittal", "zero-threshold", "--seat-off-threshold-bw", "0", names="--seat-off"),
    file("model", "sagittal-three-rows", SAG1, keep_rows(3)),  # io.trial: too few samples
    file("model", "events-seat-off-text", EVENTS, json_edit(lambda d: d.update(seat_off_s="x"))),
    file("model", "events-rise-7", EVENTS1, json_edit(lambda d: d.update(selected_rise=7))),
    file("model", "sagittal-constant-time", SAG1, constant_time),
    file("invdyn", "sagittal-three-rows", SAG, keep_rows(3)),
    file("invdyn", "sagittal-constant-time", SAG, constant_time),
    option("invdyn", "lowpass-above-nyquist", "--lowpass-hz", "80", names="--lowpass-hz"),
    option("invdyn", "negative-lowpass", "--lowpass-hz", "-1", names="--lowpass-hz"),
    file("invdyn", "model-mass-is-text", MODEL, segment_mass(1, "heavy")),
    file("invdyn", "model-mass-null", MODEL, segment_mass(1, None)),
    file("invdyn", "contact-short-a", GAUSS, json_edit(lambda d: d["vertical"].update(a_N=[1.0]))),
    option("contact", "lowpass-above-nyquist", "--lowpass-hz", "80", names="--lowpass-hz"),
    file("simulate", "sagittal-three-rows", SAG, keep_rows(3)),
    option("simulate", "lowpass-above-nyquist", "--lowpass-hz", "80", names="--lowpass-hz"),
    option("simulate", "negative-t-end", "--t-end-s", "-1", names="--t-end-s"),
    option("simulate", "zero-dt-out", "--dt-out-s", "0", names="--dt-out-s"),
    option("simulate", "two-gains", "--k", "1", "2", names="needs 3 task gains k"),
    option(
        "simulate",
        "zero-control-rate",
        "--controller",
        "qp",
        "--control-rate-hz",
        "0",
        names="--control-rate-hz",
    ),
    option(
        "simulate",
        "events-file-missing",
        "--events",
        "{w}/none.events.json",
        names="{w}/none.events.json",
    ),
    file("simulate", "events-rise-7", EVENTS, json_edit(lambda d: d.update(selected_rise=7))),
    option("baseline", "zero-iterations", "--max-iterations", "0", names="--max-iterations"),
    option("baseline", "zero-grid", "--grid-hz", "0", names="--grid-hz"),
    # the events file's rise does not fit the table: blaming the events file is fair
    file("baseline", "sagittal-three-rows", SAG, keep_rows(3)),  # io.trial: too few samples
    file("baseline", "events-rise-7", EVENTS, json_edit(lambda d: d.update(selected_rise=7))),
    file(
        "sagittal",
        "meta-plates-text",
        f"{INGEST}/meta.json",
        json_edit(lambda d: d.update(plates="x")),
    ),
    file(
        "sagittal",
        "meta-subject-list",
        f"{INGEST}/meta.json",
        json_edit(lambda d: d.update(subject_data=[1])),
    ),
    file("invdyn", "events-seat-off-text", EVENTS, json_edit(lambda d: d.update(seat_off_s="x"))),
    file(
        "model",
        "events-rise-text",
        EVENTS1,
        json_edit(lambda d: d.update(rises=[{"start_s": "a"}])),
    ),
    file(
        "contact",
        "events-rise-text",
        EVENTS,
        json_edit(lambda d: d.update(rises=[{"start_s": "a"}])),
    ),
    file("export-opensim", "model-missing", MODEL, remove),
    file("export-opensim", "sagittal-nan-angles", SAG, nan_columns("phi")),
    file("export-opensim", "invdyn-no-torques", INVDYN, drop_columns("tau_")),
    file("export-opensim", "invdyn-three-rows", INVDYN, keep_rows(3)),
    option("export-opensim", "osim-missing", "--osim", "{w}/none.osim", names="{w}/none.osim"),
    file("moco", "sagittal-missing", SAG, remove),
    file("moco", "invdyn-no-torques", INVDYN, drop_columns("tau_")),
    option("moco", "window-no-times", "--window-from", "{w}/" + MODEL, names="{w}/" + MODEL),
    file(
        "moco",
        "window-outside",
        f"simulate/ci/trial02/{SIM_RUN}.json",
        json_edit(lambda d: d.update(t_start_s=-5.0)),
    ),  # fmt: skip
    option("moco", "zero-mesh", "--mesh-interval-s", "0", names="--mesh-interval-s"),
    # report: only a skip file and the results folder can stop it (it reads no config)
    option("report", "results-missing", "--results", "{w}/nowhere", names="{w}/nowhere"),
    option(
        "report",
        "skip-file-not-a-list",
        "--skipped",
        "{w}/model/ci.json",
        names="{w}/model/ci.json",
    ),  # fmt: skip
    # issue 32, class 8: a missing skip file warned and the report exited 0
    option(
        "report", "skip-file-missing", "--skipped", "{w}/nowhere.yaml", names="{w}/nowhere.yaml"
    ),  # fmt: skip
    option("report", "skip-file-is-a-folder", "--skipped", "{w}/model", names="{w}/model"),
]


# --------------------------------------------------------------------------- issue 15
# The campaign's broken cases: hangs, unbounded work, silent garbage, tracebacks. Every
# numeric option is checked against its range (its settings field's declared range, the table in
# docs/cli_errors.md) and recordings against body weight (io/plausibility.py).
ING = f"{INGEST}"


def ingest_rows(n: int) -> Callable[[Path], None]:
    def mutate(folder: Path) -> None:
        for name in ("markers", "forces"):
            keep_rows(n)(folder / f"{name}.parquet")

    return mutate


def scale_forces(factor: float) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        table = pd.read_parquet(path)
        chosen = [c for c in table.columns if c.startswith("fp") and c.endswith(("_N", "_Nm"))]
        table[chosen] *= factor
        table.to_parquet(path, index=False)

    return mutate


def one_sample(column: str, value: float) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        table = pd.read_parquet(path)
        table.loc[100, column] = value
        table.to_parquet(path, index=False)

    return mutate


def empty_plate(plate: int) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        table = pd.read_parquet(path)
        chosen = [c for c in table.columns if c.startswith(f"fp{plate}_F")]
        table[chosen] = np.random.default_rng(0).normal(0.0, 2.0, (len(table), len(chosen)))
        table.to_parquet(path, index=False)

    return mutate


def text_column(column: str) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        table = pd.read_parquet(path)
        table[column] = table[column].astype(str)
        table.to_parquet(path, index=False)

    return mutate


def ranged(stage: str, what: str, flag: str, *values: str, pre: tuple[str, ...] = ()) -> Case:
    """An option value outside its range: the error line names the option."""
    return Case(f"{stage}-{what}", stage, extra=(*pre, flag, *values), names=flag)


QP = ("--controller", "qp")
TEMPLATE = "predict/template.json"
CASES += [
    # truth: a synthetic subject's ground truth (issue 17)
    file("truth", "cohort-missing", "raw/cohort.json", remove),
    file("truth", "cohort-no-trials", "raw/cohort.json", json_edit(drop_key("trials"))),
    file("truth", "true-model-truncated", "raw/true_model.json", truncate),
    file("truth", "trial-truth-missing", "raw/trial02.truth.parquet", remove),
]
CASES += [
    # the prediction stages (issue 20)
    file("template", "sagittal-missing", SAG, remove),
    file("template", "events-no-rise", EVENTS, json_edit(lambda d: d.update(rises=[]))),
    file("template", "model-truncated", MODEL, truncate),
    option("template", "degree-1", "--degree", "1", names="--degree"),
    file("predict", "template-missing", TEMPLATE, remove),
    file("predict", "template-garbage", TEMPLATE, garbage),
    file("predict", "template-no-variables", TEMPLATE, json_edit(drop_key("variables"))),
    option("predict", "negative-height", "--height-m", "-1", names="--height-m"),
    option(
        "predict", "cop-limits-reversed", "--cop-limits-m", "0.1", "-0.1", names="--cop-limits-m"
    ),  # fmt: skip
    file("validate-prediction", "invdyn-missing", INVDYN, remove),
    file("validate-prediction", "invdyn-no-knee", INVDYN, drop_columns("tau_knee")),
    file("validate-prediction", "events-no-rise", EVENTS, json_edit(lambda d: d.update(rises=[]))),
]

CASES += [
    # hangs (the integrators spun on a NaN step; the range check stops them first)
    ranged("simulate", "k-nan", "--k", "nan", "nan", "nan"),
    ranged("simulate", "k-inf", "--k", "inf", "inf", "inf"),
    ranged("simulate", "k-nan-no-fast", "--k", "nan", "nan", "nan", pre=("--no-fast",)),
    ranged("simulate", "xi-nan", "--xi", "nan", "nan", "nan"),
    ranged("simulate", "k-posture-inf", "--k-posture", "inf"),
    ranged(
        "simulate",
        "general-inverse-nan",
        "--general-inverse",
        "1",
        "nan",
        "0",
        "0",
        pre=("--posture", "general"),
    ),  # fmt: skip
    ranged("simulate", "phi1-des-nan", "--phi1-des-rad", "nan"),
    # unbounded work
    ranged("simulate", "dt-out-1e-7", "--dt-out-s", "1e-7"),
    ranged("simulate", "t-end-1e9", "--t-end-s", "1e9"),
    ranged("simulate", "control-rate-1e7", "--control-rate-hz", "1e7", pre=QP),
    ranged("simulate", "rtol-nan", "--rtol", "nan"),
    ranged("baseline", "grid-1e6", "--grid-hz", "1e6"),
    ranged("baseline", "iterations-1e6", "--max-iterations", "1000000"),
    ranged("contact", "starts-100000", "--starts", "100000"),
    ranged("synth", "trials-1e6", "--trials", "1000000"),
    # silent garbage: physical options without a range
    ranged("model", "height-103", "--height-m", "103"),
    ranged("model", "height-1e30", "--height-m", "1e30"),
    ranged("model", "mass-1e30", "--mass-kg", "1e30"),
    ranged("anthropometry", "mass-inf", "--mass-kg", "inf"),
    ranged("sagittal", "head-offset-1e30", "--head-offset-m", "1e30"),
    ranged("sagittal", "head-offset-negative", "--head-offset-m", "-5"),
    ranged("sagittal", "foot-length-130", "--foot-length-m", "130"),
    ranged("sagittal", "body-mass-nan", "--body-mass-kg", "nan"),
    ranged("ingest", "max-gap-inf", "--max-gap-s", "inf"),
    option("sagittal", "chair-is-feet-plate", "--feet-plate", "1", names="--feet-plate"),
    # silent garbage: the recording (io/plausibility.py)
    file("sagittal", "forces-x1000", f"{ING}/forces.parquet", scale_forces(1000.0)),
    file("sagittal", "forces-spike", f"{ING}/forces.parquet", one_sample("fp1_Fz_N", 1e30)),
    file("sagittal", "feet-plate-empty", f"{ING}/forces.parquet", empty_plate(2)),
    file("sagittal", "forces-x0.01", f"{ING}/forces.parquet", scale_forces(0.01)),
    # tracebacks
    Case(
        "sagittal-one-frame",
        "sagittal",
        (ING,),
        ingest_rows(1),
        names="{w}/" + f"{ING}/markers.parquet",
    ),  # fmt: skip
    Case(
        "sagittal-three-frames",
        "sagittal",
        (ING,),
        ingest_rows(3),
        names="{w}/" + f"{ING}/markers.parquet",
    ),  # fmt: skip
    file(
        "sagittal",
        "meta-rate-text",
        f"{ING}/meta.json",
        json_edit(lambda d: d.update(marker_rate_hz="fast")),
    ),  # fmt: skip
    file("invdyn", "sagittal-text-column", SAG, text_column("phi2_rad")),
    file("simulate", "sagittal-text-column", SAG, text_column("phi2_rad")),
    Case(
        "report-out-is-a-file", "report", ("report",), make_file, ("--out", "{w}/report")
    ),  # fmt: skip
    Case(
        "simulate-out-under-a-file",
        "simulate",
        (MODEL,),
        None,
        ("--out", "{w}/" + MODEL + "/x.parquet"),
        names="{w}/" + MODEL,
    ),  # fmt: skip
]


CASES += [
    # issue 32, class 6: the OpenSim edge leaves nothing new and lets no SimTK exception out
    Case(
        "export-opensim-invdyn-other-frames-with-osim-out",
        "export-opensim",
        (INVDYN,),
        keep_rows(200),  # the invdyn table of another (shorter) trial
        ("--osim-out", "{w}/fresh/opensim/ci/new.osim"),
    ),
    file("export-opensim", "osim-truncated", "opensim/ci/ci.osim", truncate),
    file("export-opensim", "osim-garbage", "opensim/ci/ci.osim", garbage),
    file("export-opensim", "osim-is-a-folder", "opensim/ci/ci.osim", make_directory),
]


def check_failure(outcome: Outcome, stage: str, accepted: Sequence[Path | str]) -> None:
    """Exit 2 and one line ``sts <stage>: error: ...`` naming one of ``accepted``.

    A file inside a stage's input folder is also named by the folder plus the file's name.
    """
    lines = outcome.stderr.strip().splitlines()
    assert outcome.code == 2, outcome.stderr
    if lines and lines[0].startswith(f"usage: sts {stage} "):  # argparse rejected a value
        lines = lines[-1:]
    assert len(lines) == 1, outcome.stderr
    line = lines[0]
    assert line.startswith(f"sts {stage}: error: "), line
    ok = any(
        str(a) in line or (isinstance(a, Path) and str(a.parent) in line and a.name in line)
        for a in accepted
    )
    assert ok, f"{line!r} names none of {[str(a) for a in accepted]}"


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_bad_input(case: Case, work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for target in case.targets if case.mutate is not None else ():
        case.mutate(work / target)
    accepted = case.accepted_names(work)

    # into a new location: nothing appears
    fresh = work / "fresh"
    if case.id.endswith("out-is-a-file"):
        fresh = work  # the broken output location is in the tree itself
    outcome = run_inprocess(case.argv(work, fresh), capsys)
    check_failure(outcome, case.stage, accepted)
    created = sorted(str(p) for p in (work / "fresh").rglob("*") if p.is_file())
    assert created == [], f"partial output: {created}"

    # over the good outputs: every file of the tree stays as it was, no temporary left
    before = tree_digest(work)
    outcome = run_inprocess(case.argv(work, work), capsys)
    check_failure(outcome, case.stage, accepted)
    after = tree_digest(work)
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert changed == [], f"files changed or left behind: {changed}"


def test_cases_cover_every_stage() -> None:
    # `sts check` is a workflow tool: its bad inputs are in tests/workflow/test_check.py;
    # `sts docs-tables` a docs tool: its bad inputs are in tests/doctables/test_docs_tables.py
    assert {c.stage for c in CASES} == {s[0] for s in cli.STAGES} - {"check", "docs-tables"}
    assert len({c.id for c in CASES}) == len(CASES)


def test_good_tree_reruns_cleanly(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The unbroken command lines succeed (so every failure above is the broken input's)."""
    for stage in ("ingest", "sagittal", "model", "invdyn"):
        outcome = run_inprocess(ARGV[stage](work, work / "fresh"), capsys)
        assert outcome.code == 0, outcome.stderr
    assert (work / "fresh/invdyn/ci/trial02.json").is_file()
    assert not list((work / "fresh").rglob(".*.tmp"))


# --------------------------------------------------------------------------- real processes

SUBPROCESS_CASES = ["ingest-truncated", "sagittal-meta-is-a-list", "simulate-model-negative-mass",
                    "report-skip-file-not-a-list"]  # fmt: skip


@pytest.mark.parametrize("case_id", SUBPROCESS_CASES)
def test_bad_input_real_process(case_id: str, work: Path) -> None:
    """As a real ``sts`` process (logging on stderr, -q off): the last line is the error
    line, there is exactly one, and no traceback."""
    case = next(c for c in CASES if c.id == case_id)
    for target in case.targets:
        case.mutate(work / target)
    outcome = run_subprocess(case.argv(work, work / "fresh"))
    assert outcome.code == 2, outcome.stderr
    lines = outcome.stderr.strip().splitlines()
    errors = [ln for ln in lines if ln.startswith(f"sts {case.stage}: error: ")]
    assert len(errors) == 1 and lines[-1] == errors[0], outcome.stderr
    assert "Traceback" not in outcome.stderr
    assert not (work / "fresh").exists() or not [p for p in (work / "fresh").rglob("*")
                                                 if p.is_file()]  # fmt: skip


def test_internal_error_exits_1_with_traceback(
    work: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A bug (not bad input) is exit 1 with the traceback, and still writes nothing."""
    from sts_pipeline.io import model_files

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(model_files, "model_from_json", broken)
    outcome = run_inprocess(ARGV["invdyn"](work, work / "fresh"), capsys)
    assert outcome.code == 1
    assert "Traceback" in outcome.stderr
    assert outcome.stderr.strip().splitlines()[-1] == (
        "sts invdyn: internal error: ZeroDivisionError: a bug"
    )
    assert not (work / "fresh").exists()


# --------------------------------------------------------------------------- shared writers


def test_outputs_get_the_umask_permissions(tmp_path: Path) -> None:
    """Atomic writers stage with mkstemp (mode 0600); the output gets what open() would give."""
    import os

    from sts_pipeline.io.files import AtomicGroup, write_json

    umask = os.umask(0o022)
    try:
        write_json(tmp_path / "a.json", {"x": 1})
        with AtomicGroup() as group:
            group.path(tmp_path / "b.txt").write_text("b")
        (tmp_path / "c.txt").write_text("c")
    finally:
        os.umask(umask)
    modes = {p.name: p.stat().st_mode & 0o777 for p in tmp_path.iterdir()}
    assert modes == {"a.json": 0o644, "b.txt": 0o644, "c.txt": 0o644}


def test_read_json_rejects_other_kinds(tmp_path: Path) -> None:
    from sts_pipeline.errors import InputError
    from sts_pipeline.io.files import read_json

    for text, kind in (("[1, 2]", "list"), ('"x"', "str"), ("3.5", "float"), ("null", "NoneType")):
        (tmp_path / "x.json").write_text(text)
        with pytest.raises(InputError, match=f"a {kind}, not an object"):
            read_json(tmp_path / "x.json")


# --------------------------------------------------------------------------- --help


def stage_parsers() -> list[tuple[str, argparse.ArgumentParser, str]]:
    out = []
    for name, module_name, _ in cli.STAGES:
        module = importlib.import_module(module_name)
        parser = argparse.ArgumentParser(prog=f"sts {name}")
        module.add_arguments(parser)
        out.append((name, parser, (module.__doc__ or "").strip()))
    return out


@pytest.mark.parametrize("stage", [s[0] for s in cli.STAGES])
def test_help_documents_every_option_and_its_default(stage: str) -> None:
    """Every option has a help text, and the text states a non-trivial default."""
    _, parser, doc = next(p for p in stage_parsers() if p[0] == stage)
    problems = []
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        name = "/".join(action.option_strings) or action.dest
        text = action.help or ""
        if not text.strip():
            problems.append(f"{name}: no help")
            continue
        text = text % {**vars(action), "default": action.default} if "%(" in text else text
        default = action.default
        if default in (None, False, True, argparse.SUPPRESS, []) or isinstance(default, bool):
            continue
        if "default" in text or str(default) in text:
            continue
        numbers = {float(x) for x in re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", text)}
        if not (isinstance(default, int | float) and float(default) in numbers):
            problems.append(f"{name}: default {default!r} not in {text!r}")
    assert problems == []
    # the description (module docstring) says what is read and what is written
    assert re.search(r"\b(read|reads|input)", doc, re.IGNORECASE), doc[:200]
    assert re.search(r"\b(write|writes|output|print)", doc, re.IGNORECASE), doc[:200]


def test_report_survives_unreadable_stage_outputs(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Broken stage outputs never stop the report: it says which file is unreadable and why."""
    truncate(work / MODEL)
    json_value("gauss5")(work / GAUSS)
    outcome = run_inprocess(ARGV["report"](work, work / "fresh"), capsys)
    assert outcome.code == 0, outcome.stderr
    assert (work / "fresh/report/summary.csv").is_file()
    page = (work / "fresh/report/index.html").read_text()
    assert "unreadable output model/ci.json: not valid JSON" in page  # its stage-table cell
    assert "output not found: model/ci.json" not in page
    assert "contact/ci/gaussian.json: not a stage JSON" in page


# --------------------------------------------------------------------------- issue 32
# Force files trusted too far (class 2), prediction inputs (class 7), messages that drop
# the reason (class 8). The OpenSim layout of the ci subject (trc + mot + static trc).


@pytest.fixture
def osim(tmp_path: Path) -> Path:
    """``sts synth --layout opensim`` of the ci subject, one trial."""
    out = tmp_path / "osim"
    assert cli.main(["-q", "synth", "--subject", "ci", "--trials", "1", "--seed", "7",
                     "--out", str(out), "--layout", "opensim"]) == 0  # fmt: skip
    return out


def osim_ingest(raw: Path, out: Path, *, static: str = "static.trc") -> list[str]:
    return ["ingest", str(raw / "trial01.trc"), "--mot", str(raw / "trial01.mot"),
            "--static", str(raw / static), "--out", str(out)]  # fmt: skip


def osim_sagittal(ingest: Path, out: Path) -> list[str]:
    return ["sagittal", "--ingest-dir", str(ingest), "--out", str(out / "t.parquet"),
            "--chair-plate", "none", "--feet-plate", "1,2", "--body-mass-kg", "48",
            "--marker-set", "opensim-medial-lateral"]  # fmt: skip


def osim_warnings(raw: Path, tmp: Path, capsys: pytest.CaptureFixture[str]) -> list[str]:
    """Ingest + sagittal of ``raw`` (both succeed); the events JSON's warnings."""
    for argv in (osim_ingest(raw, tmp / "ing"), osim_sagittal(tmp / "ing", tmp / "sag")):
        outcome = run_inprocess(argv, capsys)
        assert outcome.code == 0, outcome.stderr
    return json.loads((tmp / "sag/t.events.json").read_text())["warnings"]


def repeat_data_row(path: Path, first_data_line: int, row: int) -> int:
    """Write data row ``row`` (0-based) twice; returns the 1-based line of the copy."""
    lines = path.read_text().splitlines()
    k = first_data_line - 1 + row
    path.write_text("\n".join([*lines[: k + 1], lines[k], *lines[k + 1 :]]) + "\n")
    return k + 2


def test_mot_with_repeated_rows_is_one_line(osim: Path, capsys) -> None:
    """Class 2: a .mot whose time does not increase (a repeated row) names the file and the
    first bad line (was ZeroDivisionError or 'not uniformly sampled' without the row)."""
    mot = osim / "trial01.mot"
    end = mot.read_text().splitlines().index("endheader") + 1
    line = repeat_data_row(mot, end + 2, 40)
    outcome = run_inprocess(osim_ingest(osim, osim.parent / "ing"), capsys)
    check_failure(outcome, "ingest", [mot])
    assert f"time does not increase at line {line}" in outcome.stderr
    assert not (osim.parent / "ing").exists()
    # every row repeated: the median step is 0 (the ZeroDivisionError of the campaign)
    lines = mot.read_text().splitlines()
    body = [row for row in lines[end + 1 :] for _ in (0, 1)]
    mot.write_text("\n".join([*lines[: end + 1], *body]) + "\n")
    outcome = run_inprocess(osim_ingest(osim, osim.parent / "ing"), capsys)
    check_failure(outcome, "ingest", [mot])
    assert f"time does not increase at line {end + 3}" in outcome.stderr


def test_osim_that_is_a_folder_says_so(work: Path, capsys) -> None:
    """OpenSim reads a folder given as the model as std::bad_alloc: the line said "not a
    readable OpenSim model (... std::bad_alloc)"."""
    pytest.importorskip("opensim")
    make_directory(work / "opensim/ci/ci.osim")
    outcome = run_inprocess(ARGV["export-opensim"](work, work / "fresh"), capsys)
    check_failure(outcome, "export-opensim", [work / "opensim/ci/ci.osim"])
    assert "ci.osim: is a folder, not a model file" in outcome.stderr
    assert "bad_alloc" not in outcome.stderr


def test_mot_cut_short_is_one_line(osim: Path, capsys) -> None:
    """A .mot with fewer rows than its header's nRows (a copy cut short) is refused like a
    .trc with fewer rows than NumFrames (it was read as a shorter force file: the missing
    second was only warned about later, by sts sagittal, as missing force data)."""
    mot = osim / "trial01.mot"
    lines = mot.read_text().splitlines()
    end = lines.index("endheader") + 2
    mot.write_text("\n".join(lines[: end + 200]) + "\n")
    outcome = run_inprocess(osim_ingest(osim, osim.parent / "ing"), capsys)
    check_failure(outcome, "ingest", [mot])
    assert "nRows is 400 but the file has 200 rows" in outcome.stderr
    assert not (osim.parent / "ing").exists()


def test_trc_with_a_repeated_row_is_one_line(osim: Path, capsys) -> None:
    """Class 2: the .trc reader too (it took a repeated row as one more frame, or blamed
    NumFrames): names the file and the line whose Time does not increase."""
    trc = osim / "trial01.trc"
    lines = trc.read_text().splitlines()
    n = int(lines[2].split("\t")[2])
    line = repeat_data_row(trc, 7, 100)
    lines = trc.read_text().splitlines()
    lines[2] = lines[2].replace(f"\t{n}\t", f"\t{n + 1}\t", 1)  # NumFrames kept consistent
    trc.write_text("\n".join(lines) + "\n")
    outcome = run_inprocess(osim_ingest(osim, osim.parent / "ing"), capsys)
    check_failure(outcome, "ingest", [trc])
    assert f"Time does not increase at line {line}" in outcome.stderr
    assert not (osim.parent / "ing").exists()


def test_cop_off_the_foot_is_a_warning(osim: Path, tmp_path: Path, capsys) -> None:
    """Class 2: ``units=mm`` over a COP in metres puts both plates' COP 0.3-0.4 m off the
    feet: a warning naming the plate, the distance and the share of loaded frames."""
    assert not [w for w in osim_warnings(osim, tmp_path / "good", capsys) if "COP" in w]
    mot = osim / "trial01.mot"
    mot.write_text(mot.read_text().replace("endheader", "units=mm\nendheader", 1))
    got = [w for w in osim_warnings(osim, tmp_path / "mm", capsys) if "COP off the foot" in w]
    assert [w.split(":")[0] for w in got] == ["feet plate 1", "feet plate 2"], got
    for w in got:
        share = float(re.search(r"on ([\d.]+) % of the \d+ loaded frame", w).group(1))
        dist = float(re.search(r"by up to ([\d.]+) m", w).group(1))
        assert share == 100.0 and 0.2 < dist < 0.5, w


def test_static_trial_of_another_person_is_a_warning(osim: Path, tmp_path: Path, capsys) -> None:
    """Class 2: a static trial of a 20 % larger person leaves a 25 mm pelvis-fit residual
    (1.9 mm for the right one): a warning naming the residual and the threshold."""
    from sts_pipeline.io.trc import format_trc, read_trc

    good = osim_warnings(osim, tmp_path / "good", capsys)
    assert not [w for w in good if w.startswith("static trial")], good
    rec = read_trc(osim / "static.trc")
    centre = np.nanmean(rec.points_m.reshape(-1, 3), axis=0)
    big = centre + 1.2 * (rec.points_m - centre)
    (osim / "static.trc").write_text(
        format_trc("static.trc", list(rec.labels), big, rate_hz=rec.marker_rate_hz)
    )
    got = [w for w in osim_warnings(osim, tmp_path / "big", capsys) if w.startswith("static")]
    pelvis = [w for w in got if "pelvis cluster" in w]
    assert len(pelvis) == 1, got
    rms = float(re.search(r"residual of ([\d.]+) mm RMS", pelvis[0]).group(1))
    assert 20 < rms < 30 and "more than 15 mm" in pelvis[0]
    # the carried joint centres of a 20 % larger person: segment lengths off the static's too
    assert all("tolerance 5 mm" in w for w in got if w not in pelvis), got


@pytest.fixture
def template_json(tmp_path: Path) -> Path:
    """``sts template`` over the synthetic three-subject cohort of tests/predict."""
    from predict_factory import write_cohort

    root = tmp_path / "cohort"
    rises = [a for s, t in write_cohort(root) for a in ("--rise", s, t)]
    out = root / "predict/template.json"
    assert cli.main(["-q", "template", "--results-dir", str(root), *rises, "--out", str(out)]) == 0
    return out


def predict_argv(template: Path, out: Path, *extra: str) -> list[str]:
    return ["predict", "--template", str(template),
            *"--height-m 1.59 --mass-kg 48 --chair-height-m 0.45".split(), *extra,
            "--out", str(out / "base.parquet")]  # fmt: skip


@pytest.mark.parametrize("phase, intercept_s", [(0, -0.4), (1, 0.0), (1, 0.05)])
def test_template_with_a_non_positive_phase_is_refused(
    template_json: Path, tmp_path: Path, capsys, phase: int, intercept_s: float
) -> None:
    """Class 7: a duration model that gives a phase under 0.1 s (negative, zero) is refused
    with one line naming the template and the phase (it was clamped to 0.2 s silently)."""
    good = run_inprocess(predict_argv(template_json, tmp_path / "good"), capsys)
    assert good.code == 0, good.stderr
    json_edit(lambda d: d["durations"]["intercept_s"].__setitem__(phase, intercept_s))(
        template_json
    )
    outcome = run_inprocess(predict_argv(template_json, tmp_path / "fresh"), capsys)
    check_failure(outcome, "predict", [template_json])
    assert f"phase {phase + 1} (" in outcome.stderr and "at least 0.1 s" in outcome.stderr
    assert not (tmp_path / "fresh").exists()


@pytest.mark.parametrize("flag", ["--chair-height-m", "--scenario-chair-height-m"])
def test_chair_above_the_leg_blames_the_chair_height(
    template_json: Path, tmp_path: Path, capsys, flag: str
) -> None:
    """Class 7: a seat higher than the leg reaches names the chair-height option and the leg
    length, not the template ('ContactGeometry.L_m must be positive' before)."""
    argv = predict_argv(template_json, tmp_path / "fresh")
    if flag == "--chair-height-m":
        argv[argv.index(flag) + 1] = "0.9"
    else:
        argv[-2:-2] = [flag, "0.9"]
    outcome = run_inprocess(argv, capsys)
    check_failure(outcome, "predict", [f"{flag} 0.9 m:"])
    assert "leg length l2 + l3 = 0.749 m" in outcome.stderr
    assert "the highest seat for this leg is" in outcome.stderr
    assert str(template_json) not in outcome.stderr and "ContactGeometry" not in outcome.stderr
    assert not (tmp_path / "fresh").exists()


@pytest.mark.parametrize("height, mass", [("2.4", "48"), ("1.1", "130")])
def test_a_height_and_mass_of_no_person_are_refused(
    template_json: Path, tmp_path: Path, capsys, height: str, mass: str
) -> None:
    """Each in its range, together no person's (BMI 8.3 and 107 kg/m^2): one line naming
    both options and the index, nothing written; the child of vaila (1.03 m, 14.5 kg, BMI
    13.7) and the thesis subject (19.0) are people."""
    argv = predict_argv(template_json, tmp_path / "fresh")
    argv[argv.index("--height-m") + 1] = height
    argv[argv.index("--mass-kg") + 1] = mass
    outcome = run_inprocess(argv, capsys)
    check_failure(outcome, "predict", [f"--height-m {height} with --mass-kg {mass}:"])
    assert "body-mass index of" in outcome.stderr
    assert not (tmp_path / "fresh").exists()
    from sts_pipeline.person import bmi_problem

    assert bmi_problem(1.03, 14.5) is None and bmi_problem(1.59, 48.0) is None


def test_check_gives_snakemakes_reason(tmp_path: Path, capsys) -> None:
    """Class 8: ``sts check`` on a config that is not YAML gives Snakemake's reason and where
    the YAML breaks, on one line (it stopped at ``WorkflowError:``); a workflow that cannot
    be planned for another reason gives that reason too."""
    (tmp_path / "Snakefile").write_text(
        'configfile: "config.yaml"\n\nrule all:\n    input: "a.txt"\n\n'
        'rule a:\n    input: "in.txt"\n    output: "a.txt"\n    shell: "cp {input} {output}"\n'
    )
    (tmp_path / "config.yaml").write_text("x: 1\n")
    (tmp_path / "bad.yaml").write_text("x: [1, 2\ny: : 3\n")
    argv = ["check", "--directory", str(tmp_path), "--configfile"]
    outcome = run_inprocess([*argv, "bad.yaml"], capsys)
    check_failure(outcome, "check", ["bad.yaml"])
    line = outcome.stderr.strip()
    assert "WorkflowError: Config file is not valid JSON or YAML" in line, line
    assert line.endswith("(YAML: line 2, column 2: expected ',' or ']', but got ':')"), line
    # no in.txt: Snakemake's MissingInputException names the rule and the file
    outcome = run_inprocess([*argv, "config.yaml"], capsys)
    check_failure(outcome, "check", ["config.yaml"])
    assert "Missing input files for rule a" in outcome.stderr and "in.txt" in outcome.stderr
