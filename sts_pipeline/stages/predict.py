"""Predict one subject's rise in one scenario from the cohort's template (docs/predict.md).

Reads --template (``sts template``) and the subject: --height-m, --mass-kg, --chair-height-m,
optionally measured link lengths (--lengths-m l1 l2 l3 l4) and joint strengths per side
(--strength-nm hip knee ankle; default Schultz et al. 126, 160, 44 N m). The scenario
(--scenario NAME) may change the chair height (--scenario-chair-height-m), scale the
strengths (--strength-scale hip knee ankle) and add mass on the trunk (--added-mass-kg).

The body is Winter's four-link model (lengths from the template's length/height ratios
unless given), the seated posture fits the chair by inverse kinematics, the phase durations
come from the timing the person gave (--rise-duration-s, --five-sts-s or --chair-stands-30s,
mapped by the template's timing model) or, without one, the template's duration model (the
JSON's ``prediction.timing`` says which), the task reference from the template's mean
curves (head position times the subject's scale length) blended from the seated posture
into the template's path with the foot flat, and the OSC controller (--approach triple by
default: head x, y, phi4 with the foot held flat; --controller analytic, numba fast path)
or the QP (--controller qp, approach one: the scaled strengths as torque bounds, the knee at
least --knee-min-rad, the foot angle within its predicted range +- 2 deg, and the balance
constraint: the feet's centre of pressure on the foot, --balance, or in --cop-limits-m)
drives the model along it (``control.simulate.simulate_trial``).

Writes --out (parquet in simulate's contract: time_s, phi{i}_rad with rates and
accelerations, phi{i}_ref_rad = the predicted reference, head_* and _des, Gamma{i}_Nm,
tau_{joint}_Nm_per_side, chair_Fbx_N, chair_Fby_N, feet_Fx_N, feet_Fy_N, feet_Mz_Nm,
feet_COPx_m) and a JSON beside it: success/status/message, method, metrics (as simulate's,
against the predicted reference), the verdict as simulate's (the COP off the foot judged
against the template's measured rises' own fraction, the template's ``balance``) plus the
strength bounds where strengths are part of the question (--strength-nm given or
--strength-scale not 1 1 1), wall times, settings,
``prediction`` (subject, scenario, events_s, chair, strengths, seated posture, reach
shortfall, template scaling) and provenance. A run that diverges is a result: success false,
verdict failed, an empty table, exit 0 (a scenario grid keeps its other points).
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np

from sts_pipeline.control import registry
from sts_pipeline.control.settings import QpSettings
from sts_pipeline.errors import InputError
from sts_pipeline.person import bmi_problem
from sts_pipeline.predict.settings import (
    PersonOptions,
    PredictLimits,
    PredictSettings,
    ScenarioOptions,
    TimingOptions,
)
from sts_pipeline.settings import add_options
from sts_pipeline.stages.options import add_verdict_arguments, verdict_limits

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from sts_pipeline.signal import add_lowpass_argument

    s = parser.add_argument_group("template and subject")
    s.add_argument("--template", required=True, type=Path, help="the template JSON")
    s.add_argument("--subject", default="subject", help="the subject's name (informational)")
    add_options(s, PersonOptions)
    add_lowpass_argument(s, what="the predicted link angles are smoothed (as simulate does)")
    t = parser.add_argument_group(
        "timing the person gave (at most one; docs/predict.md, 'Timing the person can give')"
    ).add_mutually_exclusive_group()
    add_options(t, TimingOptions, only=("rise_duration_s", "five_sts_s"))
    s.add_argument("--chair-law-from", type=Path, default=None, metavar="TEMPLATE",
                   help="take the chair law (per N of body weight) from this other template, "
                   "e.g. a cohort with chair plates, where --template has none (rises without "
                   "a chair plate, config/real_cohort.yaml); the JSON records it")  # fmt: skip
    add_options(t, TimingOptions, only=("chair_stands_30s",))
    c = parser.add_argument_group("scenario")
    c.add_argument("--scenario", default="base",
                   help="the scenario's name (informational; default %(default)s)")  # fmt: skip
    add_options(c, ScenarioOptions)
    k = parser.add_argument_group("controller")
    add_options(k, PredictSettings)
    k.add_argument(
        "--approach",
        choices=registry.names("approach"),
        default=None,
        help="task: triple = head x, y, phi4 with the foot held flat at its predicted angle "
        "(default with the analytic controller: the thesis's triple pendulum, appendix F; no "
        "null space, so the knee cannot flip to the hyperextended branch in standing); one = "
        "the same task with the foot free under posture control (eq. 5.2; default with the QP, "
        "whose balance constraint needs the foot torque); two = y, phi4",
    )
    k.add_argument(
        "--posture",
        choices=registry.names("posture"),
        default=None,
        help="posture pseudo-inverse (default: none for triple, inertia for one and two)",
    )
    add_options(k, QpSettings, only=("backend",))
    add_options(k, PredictLimits, only=("knee_min_rad",))
    k.add_argument("--balance", choices=("foot", "none"), default="foot",
                   help="QP, approaches one and two: foot (default) keeps the feet COP on the "
                   "foot (0.5 mm inside: heel --verdict-heel-behind-ankle-m behind the ankle to "
                   "--verdict-toes-ahead-m ahead of the toe joint); none: no balance "
                   "constraint")  # fmt: skip
    add_options(k, PredictLimits, only=("cop_limits_m",))
    add_verdict_arguments(parser)
    parser.add_argument(
        "--out", required=True, type=Path, help="output parquet; the JSON summary beside it (.json)"
    )


def _chair_law(template, other: Path | None):
    """The template with the chair law of ``other`` (``--chair-law-from``) where given, and
    what the JSON says about its chair law."""
    from dataclasses import replace

    from sts_pipeline.io.files import read_json_as
    from sts_pipeline.predict.template import Template

    if other is None:
        if template.contact is None:
            return template, {"source": "none", "note": "the template has no chair law (its "
                              "rises had no chair plate): no chair force is simulated, the "
                              "feet carry the seated body (--chair-law-from)"}  # fmt: skip
        return template, {"source": "template", "from_subject": template.contact.get(
            "from_subject")}  # fmt: skip
    law = read_json_as(other, Template.from_json_dict, "rise template").contact
    if law is None:
        raise InputError(other, "--chair-law-from: this template has no chair law either")
    return replace(template, contact=law), {"source": str(other),
                                            "from_subject": law.get("from_subject")}  # fmt: skip


def timing_input(args: argparse.Namespace):
    """The timing option given (``timing.TimingInput``), or None: the duration model."""
    from sts_pipeline.predict.timing import TimingInput

    given = (("rise_duration", args.rise_duration_s), ("five_times_sts", args.five_sts_s),
             ("chair_stand_30s", args.chair_stands_30s))  # fmt: skip
    for kind, value in given:
        if value is not None:  # its range: TimingOptions' (checked by sts)
            return TimingInput(kind=kind, value=float(value))
    return None


def subject_from_args(args: argparse.Namespace):
    """The subject (``prediction.Subject``) and the scenario (``prediction.Scenario``)."""
    from sts_pipeline.predict.prediction import Scenario, Subject

    problem = bmi_problem(args.height_m, args.mass_kg)
    if problem is not None:
        raise InputError(None, f"--height-m {args.height_m:g} with --mass-kg {args.mass_kg:g}: "
                         f"{problem}")  # fmt: skip
    subject = Subject(
        height_m=args.height_m, mass_kg=args.mass_kg, chair_height_m=args.chair_height_m,
        lengths_m=None if args.lengths_m is None else tuple(args.lengths_m),
        strength_Nm_per_side=None if args.strength_nm is None else tuple(args.strength_nm),
        timing=timing_input(args),
    )  # fmt: skip
    scenario = Scenario(
        name=args.scenario, chair_height_m=args.scenario_chair_height_m,
        strength_scale=tuple(args.strength_scale), added_mass_kg=args.added_mass_kg,
    )  # fmt: skip
    return subject, scenario


def settings_from_args(args: argparse.Namespace, ref, limits):
    """The prediction's ``SimulationSettings`` from the controller options and the predicted
    reference ``ref`` (--balance foot: the COP bounds of its foot; ``limits``: the verdict's
    support)."""
    from sts_pipeline.predict.outcome import foot_cop_limits
    from sts_pipeline.predict.prediction import prediction_settings

    knee = None if np.isnan(args.knee_min_rad) else args.knee_min_rad
    cop = None if args.cop_limits_m is None else tuple(args.cop_limits_m)
    if cop is None and args.controller == "qp" and args.balance == "foot":
        if args.approach == "triple":
            raise InputError(
                None,
                "--balance foot needs --approach one or two (the triple "
                "pendulum's QP has no foot torque); or --balance none",
            )
        cop = foot_cop_limits(ref, limits)
    return prediction_settings(
        ref, controller=args.controller, approach=args.approach, posture=args.posture,
        knee_min_rad=knee, cop_limits_m=cop, qp_backend=args.qp_backend,
    )  # fmt: skip


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json_as
    from sts_pipeline.io.layout import summary_path
    from sts_pipeline.methods import simulate_method
    from sts_pipeline.predict.body import ChairHeightError
    from sts_pipeline.predict.outcome import run_prediction
    from sts_pipeline.predict.prediction import predicted_reference
    from sts_pipeline.predict.template import Template
    from sts_pipeline.predict.timing import TimingValueError

    if args.cop_limits_m is not None and not args.cop_limits_m[0] < args.cop_limits_m[1]:
        raise InputError(None, "--cop-limits-m: LO must be below HI")
    limits = verdict_limits(args)
    template = read_json_as(args.template, Template.from_json_dict, "rise template")
    template, chair_law = _chair_law(template, args.chair_law_from)
    subject, scenario = subject_from_args(args)
    if args.approach is None:
        args.approach = "triple" if args.controller == "analytic" else "one"
    if args.posture is None:
        args.posture = "none" if args.approach == "triple" else "inertia"
    try:
        ref = predicted_reference(template, subject, scenario, lowpass_hz=args.lowpass_hz)
        settings = settings_from_args(args, ref, limits)
    except ChairHeightError as exc:  # the chair (an option) against the leg, not the template
        flag = "--chair-height-m" if args.scenario_chair_height_m is None else (
            "--scenario-chair-height-m")  # fmt: skip
        raise InputError(None, f"{flag} {exc.chair_height_m:g} m: {exc}") from None
    except TimingValueError as exc:  # the timing option's value, not the template
        flag = {"rise_duration": "--rise-duration-s", "five_times_sts": "--five-sts-s",
                "chair_stand_30s": "--chair-stands-30s"}[subject.timing.kind]  # fmt: skip
        raise InputError(None, f"{flag} {subject.timing.value:g}: {exc}") from None
    except ValueError as exc:
        raise InputError(args.template, str(exc)) from None
    method = simulate_method(args.approach, args.posture, f"predict_{args.controller}",
                             controller=args.controller)  # fmt: skip
    log.info("predict %s, scenario %s: chair %.3f m, rise %.2f s (%s), %s controller",
             args.subject, args.scenario, ref.chair_height_m,
             ref.events_s[2] - ref.events_s[0], ref.timing["note"], args.controller)  # fmt: skip
    pred = run_prediction(
        template=template, ref=ref, settings=settings, scenario=scenario, method=method,
        limits=limits, chair_law=chair_law, log=log,
        subject={"subject": args.subject, "height_m": args.height_m, "mass_kg": args.mass_kg},
        strength_given=args.strength_nm is not None or tuple(args.strength_scale) != (1, 1, 1),
    )  # fmt: skip
    inputs = [args.template, *filter(None, [args.chair_law_from])]
    summary = {**pred.to_json_dict(), "provenance": provenance(inputs)}
    out = Path(args.out)
    with AtomicGroup() as group:
        pred.table().to_parquet(group.path(out), index=False)
        group.path(summary_path(out)).write_text(dumps_json(summary))
    log.info("wrote %s: %s%s", out, pred.verdict.verdict,
             "".join(f"; {r}" for r in pred.verdict.reasons))  # fmt: skip
