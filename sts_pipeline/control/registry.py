"""The methods of ``sts simulate``, ``sts predict`` and ``sts whatif``: one declaration each.

Every name a run is made of (task approach, posture pseudo-inverse, controller and the
workflow's QP variants) is declared here once, with the label the report prints, the family
the report groups it under and the settings it implies. Everything else is derived from
these tuples (issue 27, item 3):

* the CLI ``choices=`` of ``--approach``, ``--posture`` and ``--controller``
  (``stages/simulation_inputs.py``, ``stages/simulate.py``, ``stages/predict.py``);
* the workflow's wildcard constraints, its run list and each variant's ``sts simulate`` flags
  (``workflow/rules/common.smk`` imports :func:`wildcard`, :func:`workflow_runs` and
  :func:`variant_options`);
* the schema's enums (``tests/control/test_registry.py`` holds them to these tuples) and the
  config keys a variant reads (``stages/config_keys.py`` lists them from :data:`VARIANTS`);
* the ``"method"`` block of a run's JSON (``sts_pipeline.methods``) and so the report's
  labels, families and legends;
* the controller dispatch (``control.simulate``) and the posture codes of the numba kernels.

A new QP variant is one :class:`Variant` below plus its config keys in the schema (and its
line in docs/osc.md). This module imports nothing but the standard library, so io, report,
stages and the Snakefile load it without numba or scipy.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

#: a setting a variant takes from the workflow config: the key under ``simulate.qp``
ConfigValue = float | str


@dataclass(frozen=True)
class Approach:
    """A task approach: which task coordinates the controller commands (docs/osc.md).

    Attributes
    ----------
    name : the CLI and file-stem name
    label : the report's wording
    task : the commanded task coordinates
    fixed_foot : the foot is held at its initial angle (the triple pendulum: no posture
        control, its own family and label)
    thesis_posture : the posture pseudo-inverse the thesis retained for it (5.1, 5.2)
    configurable : listed in the config's ``simulate.approaches`` (the triple pendulum has
        its own switch, ``simulate.triple_pendulum``)
    """

    name: str
    label: str
    task: tuple[str, ...]
    fixed_foot: bool = False
    thesis_posture: str | None = None
    configurable: bool = True


@dataclass(frozen=True)
class Posture:
    """A posture pseudo-inverse J_p^+ (eq. 4.31-4.33); ``code`` is the numba kernels' number."""

    name: str
    label: str
    code: int
    equation: str


@dataclass(frozen=True)
class Controller:
    """A controller: ``family`` is the report's group of a run with no registered variant."""

    name: str
    label: str
    family: str


@dataclass(frozen=True)
class Variant:
    """A run of the workflow: a controller with the settings that make it this variant.

    Attributes
    ----------
    name : the file stem's last part (``{approach}_{posture}_{name}``) and ``--label``
    controller : a :data:`CONTROLLERS` name
    family : the report's group (the method block's ``family``)
    label : the report's label; ``{approach}``, ``{posture}`` (their labels), ``{pct}`` (" 15 %"
        from the knee's torque-limit scale) and ``{limit}`` (" 0 deg", the knee's lower
        angle limit) are filled in
    legend : the figure legend; ``{first}`` is the label's first part after its title
    torque_limit_scale : hip, knee, ankle fractions of the Schultz strengths
        (``--torque-limit-scale``); a string is the ``simulate.qp`` key holding the value
    angle_limits : toe, ankle, knee, hip lower/upper joint-angle limits [rad]
        (``--angle-limits``; nan: unbounded); a string is a ``simulate.qp`` key
    switch : the ``simulate.qp`` key that turns the run on (with ``simulate.qp.enabled``);
        None: on with ``simulate.qp.enabled`` alone
    workflow : run by the workflow beside :data:`QP_RUN` (the controllers' own variants
        ``analytic`` and ``qp`` are listed in ``simulate.controllers`` instead)
    """

    name: str
    controller: str
    family: str
    label: str
    legend: str
    torque_limit_scale: tuple[ConfigValue, ConfigValue, ConfigValue] | None = None
    angle_limits: tuple[ConfigValue, ...] | None = None
    switch: str | None = None
    workflow: bool = True

    def config_keys(self) -> tuple[str, ...]:
        """The ``simulate.qp`` keys this variant reads (its switch and its settings)."""
        values = (*(self.torque_limit_scale or ()), *(self.angle_limits or ()))
        keys = [self.switch] if self.switch else []
        return tuple(dict.fromkeys([*keys, *(v for v in values if isinstance(v, str))]))

    def settings(self, qp_config: Mapping[str, Any]) -> dict[str, tuple[float, ...] | None]:
        """The variant's settings with its config keys read from ``qp_config``
        (``simulate.qp``): ``torque_limit_scale`` and ``angle_limits`` as numbers."""

        def resolve(values):
            if values is None:
                return None
            return tuple(float(qp_config[v]) if isinstance(v, str) else v for v in values)

        return {
            "torque_limit_scale": resolve(self.torque_limit_scale),
            "angle_limits": resolve(self.angle_limits),
        }


NAN = math.nan
INF = math.inf

APPROACHES: tuple[Approach, ...] = (
    Approach("one", "approach one (x, y, φ)", ("x", "y", "phi4"), thesis_posture="inertia"),
    Approach("two", "approach two (y, φ)", ("y", "phi4"), thesis_posture="general"),
    Approach("triple", "triple pendulum", ("x", "y", "phi4"), fixed_foot=True,
             configurable=False),
)  # fmt: skip
POSTURES: tuple[Posture, ...] = (
    Posture("none", "no posture control", 0, "no posture law"),
    Posture("inertia", "inertia-weighted", 1, "eq. 4.31"),
    Posture("moore_penrose", "Moore-Penrose", 2, "eq. 4.32"),
    Posture("general", "general (tuned)", 3, "eq. 4.33"),
)
CONTROLLERS: tuple[Controller, ...] = (
    Controller("analytic", "OSC", "osc"),
    Controller("qp", "QP", "qp"),
)
VARIANTS: tuple[Variant, ...] = (
    Variant("analytic", "analytic", "osc", "OSC {approach}, {posture}",
            "analytic controller", workflow=False),
    Variant("qp", "qp", "qp", "QP {approach}, {posture}", "QP (inactive bounds)"),
    # thesis 5.1: only the knee weakened (Schultz et al.), hip at full strength, ankle free
    Variant("qpweak", "qp", "qp_whatif", "QP what-if: knee strength{pct}, {approach}, {posture}",
            "QP what-if ({first})", torque_limit_scale=(1.0, "what_if_knee_strength", INF)),
    # the knee kept out of hyperextension (docs/osc.md)
    Variant("qplimit", "qp", "qp_limit", "QP knee-angle limit{limit}, {approach}, {posture}",
            "QP (knee-angle limit)",
            angle_limits=(NAN, NAN, NAN, NAN, "knee_min_rad", NAN, NAN, NAN),
            switch="knee_limit_run"),
)  # fmt: skip
#: the approach and posture of the workflow's QP variants (``simulate.qp``)
QP_RUN = ("one", "inertia")
#: the families of the report, in its order: the variants', then the other methods'
FAMILIES: tuple[str, ...] = tuple(
    dict.fromkeys([*(v.family for v in VARIANTS), "triple", "baseline", "moco"])
)

APPROACH = {a.name: a for a in APPROACHES}
POSTURE = {p.name: p for p in POSTURES}
CONTROLLER = {c.name: c for c in CONTROLLERS}
VARIANT = {v.name: v for v in VARIANTS}
#: the report's views: label per name, the thesis's posture per approach
APPROACH_LABEL = {a.name: a.label for a in APPROACHES}
POSTURE_LABEL = {p.name: p.label for p in POSTURES}
THESIS_POSTURE = {a.name: a.thesis_posture for a in APPROACHES if a.thesis_posture}
#: the registry's kinds, for :func:`names` and :func:`wildcard`
KINDS = {"approach": APPROACH, "posture": POSTURE, "controller": CONTROLLER, "variant": VARIANT}


def names(kind: str) -> tuple[str, ...]:
    """The registered names of ``kind`` (approach, posture, controller, variant): the CLI's
    ``choices=``."""
    return tuple(KINDS[kind])


def wildcard(kind: str) -> str:
    """The workflow's wildcard regex of ``kind``: its names as alternatives."""
    return "|".join(names(kind))


def families(controller: str) -> tuple[str, ...]:
    """The families of a controller's variants (the report's QP section: ``qp``)."""
    return tuple(dict.fromkeys(v.family for v in VARIANTS if v.controller == controller))


def default_variant(controller: str, *, torque_limited: bool) -> str:
    """The variant name of a run given no ``--label``: the controller's first variant with
    (torque_limited) or without torque limits and without angle limits; else the controller."""
    for v in VARIANTS:
        if (v.controller == controller and v.angle_limits is None
                and (v.torque_limit_scale is not None) == torque_limited):  # fmt: skip
            return v.name
    return controller


def family_and_label(
    approach: str,
    posture: str,
    variant: str,
    controller: str,
    *,
    knee_strength: float | None = None,
    knee_min_rad: float | None = None,
) -> tuple[str, str]:
    """The report's family and label of a simulate run (``methods.simulate_method``)."""
    plabel = POSTURE[posture].label if posture in POSTURE else posture
    a = APPROACH.get(approach)
    if a is not None and a.fixed_foot:
        return "triple", f"{a.label} (foot fixed), {variant}"
    alabel = a.label if a is not None else approach
    v = VARIANT.get(variant)
    if v is None:
        fallback = CONTROLLER[controller].family if controller in CONTROLLER else "qp"
        return fallback, f"{alabel}, {plabel}, {variant}"
    pct = "" if knee_strength is None else f" {100 * knee_strength:.0f} %"
    limit = "" if knee_min_rad is None else f" {math.degrees(knee_min_rad):.0f} deg"
    return v.family, v.label.format(approach=alabel, posture=plabel, pct=pct, limit=limit)


def legend(family: str, label: str) -> str:
    """A short figure legend of a run: the legend of its family's first variant (the
    analytic controller's for a family without one)."""
    v = next((v for v in VARIANTS if v.family == family), None)
    if v is None:
        return VARIANT["analytic"].legend
    title = v.label.split(":", 1)[0] + ": " if ":" in v.label else ""
    return v.legend.format(first=label.split(",")[0].removeprefix(title))


def _number(value: float) -> str:
    """A constant as a flag value: ``nan``, ``inf``, ``1`` (whole), else its repr."""
    if math.isnan(value) or math.isinf(value):
        return str(value)
    return str(int(value)) if value.is_integer() else repr(value)


def _flag_values(values: tuple[ConfigValue, ...], qp_config: Mapping[str, Any]) -> str:
    """A variant's setting as ``sts simulate`` takes it: config values as the config has
    them, constants as numbers (nan, inf)."""
    return " ".join(str(qp_config[v]) if isinstance(v, str) else _number(v) for v in values)


def variant_options(name: str, qp_config: Mapping[str, Any]) -> str:
    """The ``sts simulate`` controller flags of a workflow run's variant (``simulate.qp``
    gives the control rate and the variant's settings)."""
    v = VARIANT[name]
    if v.controller != "qp":
        return f"--controller {v.controller}"
    options = [f"--controller qp --control-rate-hz {qp_config['control_rate_hz']}"]
    if v.torque_limit_scale is not None:
        options.append("--torque-limit-scale " + _flag_values(v.torque_limit_scale, qp_config))
    if v.angle_limits is not None:
        options.append("--angle-limits " + _flag_values(v.angle_limits, qp_config))
    if v.torque_limit_scale is not None or v.angle_limits is not None:
        options.append(f"--label {v.name}")
    return " ".join(options)


def workflow_runs(simulate_config: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """(approach, posture, variant) of every run of the config's ``simulate`` block:
    approach x posture x controller, the triple pendulum, then the QP variants at
    :data:`QP_RUN` that are switched on; each once, in this order."""
    runs = [
        (a, p, c)
        for a in simulate_config["approaches"]
        for p in simulate_config["postures"]
        for c in simulate_config["controllers"]
    ]
    if simulate_config["triple_pendulum"]:
        runs += [(a.name, "none", "analytic") for a in APPROACHES if a.fixed_foot]
    qp = simulate_config["qp"]
    if qp["enabled"]:
        runs += [(*QP_RUN, v.name) for v in VARIANTS
                 if v.workflow and (v.switch is None or qp[v.switch])]  # fmt: skip
    return list(dict.fromkeys(runs))
