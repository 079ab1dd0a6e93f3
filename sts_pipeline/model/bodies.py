"""Named bodies of the four-link model and the checks every subject's body passes.

Three named bodies (docs/model.md, "Bodies"):

* ``de_leva`` (the default): de Leva (1996)'s adjustment of Zatsiorsky-Seluyanov's segment
  parameters, by sex (``female``, ``male``; ``unspecified`` = the mean of the two columns),
  scaled to the measured link lengths. Feet, shanks and thighs from their rows (both sides);
  the HAT composed from trunk, head and both arms by the parallel-axis theorem about the
  model's hip-to-vertex line, with the centre of mass's offset across that line
  (``SegmentTable.com_perp_m[3]``) from the arms' posture (:class:`ArmPosture`).
* ``thesis_table_3_1``: thesis Table 3.1 (``winter_segments`` with the "thesis" HAT
  convention, numbers unchanged); it fails the HAT-inertia check for every adult.
* ``winter_gh``: Winter's trochanter/glenohumeral HAT row (the old ``--hat-convention
  winter_gh``); its radius of gyration, 0.496 of Winter's trochanter-to-shoulder length,
  applied to the longer hip-to-vertex link, is outside the published range.

The two Winter bodies are kept to reproduce earlier results (the thesis subject must run with
Table 3.1): their check failures are warnings; for every other body they are errors.

:func:`check_segments` checks a table (masses, centres of mass, radii of gyration, the HAT's
inertia against the whole body's); :func:`body_segments` builds a named body and checks it.

References
----------
de Leva, P. (1996). Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
J. Biomech. 29(9), 1223-1230, Table 4.
Winter, D. A. (2009). Biomechanics and Motor Control of Human Movement, 4th ed., Table 4.1.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, replace
from importlib import resources
from typing import Literal, get_args

import numpy as np

from sts_pipeline.model.anthropometry import SegmentTable, checked_lengths, winter_segments

BodyName = Literal["de_leva", "thesis_table_3_1", "winter_gh"]
Sex = Literal["female", "male", "unspecified"]
BODIES: tuple[str, ...] = get_args(BodyName)
SEXES: tuple[str, ...] = get_args(Sex)
DEFAULT_BODY = "de_leva"
THESIS_BODY = "thesis_table_3_1"
#: the named bodies whose check failures are warnings, not errors (kept to reproduce the
#: thesis and earlier results; never a default)
LEGACY_BODIES = (THESIS_BODY, "winter_gh")
#: the model JSON's old ``hat_convention`` -> body name (files written before ``body``)
BODY_OF_HAT_CONVENTION = {"thesis": THESIS_BODY, "winter_gh": "winter_gh"}
#: body name -> the ``hat_convention`` written beside it for old readers
HAT_CONVENTION_OF = {THESIS_BODY: "thesis", "winter_gh": "winter_gh", "de_leva": "de_leva"}
#: de Leva's mean subjects (stature [m], mass [kg]), Table 4's caption
DE_LEVA_SUBJECTS = {"female": (1.735, 61.9), "male": (1.741, 73.0)}


class BodyCheckError(ValueError):
    """A segment table is not a physically consistent body."""


@dataclass(frozen=True)
class DeLevaRow:
    """One de Leva (1996) Table 4 row for one sex (fractions of the segment length).

    Attributes
    ----------
    key, origin, other : the row's name and de Leva's end points
    mass : segment mass / body mass (one side) [-]
    com_from_origin : centre of mass from the ``origin`` end [-]
    rog_ml : radius of gyration about the medio-lateral axis (Table 4 "transverse") [-]
    length_m : de Leva's mean segment length [m]
    """

    key: str
    origin: str
    other: str
    mass: float
    com_from_origin: float
    rog_ml: float
    length_m: float


def de_leva_table(sex: Sex) -> dict[str, DeLevaRow]:
    """de Leva (1996) Table 4 rows as shipped in ``sts_pipeline/data/de_leva_1996.csv``.

    ``unspecified``: every number the mean of the female and male columns.
    """
    if sex not in SEXES:
        raise ValueError(f"sex must be one of {', '.join(SEXES)}, got {sex!r}")
    text = resources.files("sts_pipeline").joinpath("data/de_leva_1996.csv").read_text()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    cols = {"female": ("f",), "male": ("m",), "unspecified": ("f", "m")}[sex]
    rows = {}
    for rec in csv.DictReader(lines):

        def val(name: str, rec=rec) -> float:
            return float(np.mean([float(rec[f"{name}_{c}"]) for c in cols]))

        rows[rec["key"]] = DeLevaRow(
            key=rec["key"],
            origin=rec["origin"],
            other=rec["other"],
            mass=val("mass"),
            com_from_origin=val("com"),
            rog_ml=val("rog_ml"),
            length_m=float(np.mean([float(rec[f"length_{c}_mm"]) for c in cols])) / 1000.0,
        )
    return rows


def de_leva_stature_m(sex: Sex) -> float:
    """Mean stature of de Leva's subjects [m] (``unspecified``: mean of the two)."""
    if sex == "unspecified":
        return float(np.mean([v[0] for v in DE_LEVA_SUBJECTS.values()]))
    return DE_LEVA_SUBJECTS[sex][0]


@dataclass(frozen=True, kw_only=True)
class ArmPosture:
    """Both arms' sagittal posture relative to the trunk (the HAT link).

    Angles are measured in the HAT's frame from the trunk's downward direction (shoulder
    towards hip), positive anterior (flexion): 0 hangs along the trunk, pi/2 points forward,
    pi points up along the trunk. The hand continues the forearm (wrist neutral).

    Attributes
    ----------
    name : label written to the model JSON
    upper_arm_rad : shoulder -> elbow direction [rad]
    forearm_rad : elbow -> wrist direction [rad]
    """

    name: str
    upper_arm_rad: float
    forearm_rad: float

    def to_json_dict(self) -> dict:
        return {
            "name": self.name,
            "upper_arm_rad": float(self.upper_arm_rad),
            "forearm_rad": float(self.forearm_rad),
        }


#: ``hanging``: along the trunk; ``crossed``: on the chest, the upper arms 25 deg forward of
#: the trunk line and the forearms pointing up and forward to the opposite shoulder (150 deg),
#: projected on the sagittal plane (docs/model.md, "Arms")
ARM_POSTURES = {
    "hanging": ArmPosture(name="hanging", upper_arm_rad=0.0, forearm_rad=0.0),
    "crossed": ArmPosture(
        name="crossed", upper_arm_rad=math.radians(25.0), forearm_rad=math.radians(150.0)
    ),
}
#: clips without arm markers: the arms crossed on the chest, as in the thesis's simulated
#: trial (thesis 5.2) and the usual sit-to-stand protocols
DEFAULT_ARMS = "crossed"
#: the sagittal table's optional arm angles relative to the HAT line (docs/sagittal.md;
#: measured by ``kinematics.arms``, averaged by :func:`mean_posture` for the subject model)
ARM_COLUMNS = ("upper_arm_rel_rad", "forearm_rel_rad")


def mean_posture(upper_arm_rad: np.ndarray, forearm_rad: np.ndarray) -> dict[str, float]:
    """Circular means and SDs of per-frame arm angles over their finite frames [rad].

    SD: the circular standard deviation sqrt(-2 ln R) (R the mean resultant length), equal
    to the ordinary SD to second order for angles that vary little.
    """
    out: dict[str, float] = {}
    for key, a in (("upper_arm", upper_arm_rad), ("forearm", forearm_rad)):
        a = np.asarray(a, float)
        a = a[np.isfinite(a)]
        if a.size == 0:
            raise ValueError("no finite arm angle")
        c, s = float(np.mean(np.cos(a))), float(np.mean(np.sin(a)))
        r = min(np.hypot(c, s), 1.0)
        out[f"{key}_rad"] = float(np.arctan2(s, c))
        out[f"{key}_sd_rad"] = float(np.sqrt(-2.0 * np.log(r))) if r > 0 else float("inf")
    return out


def arm_posture(arms: str | ArmPosture) -> ArmPosture:
    """The named posture (``hanging``, ``crossed``) or ``arms`` itself."""
    if isinstance(arms, ArmPosture):
        return arms
    if arms not in ARM_POSTURES:
        raise ValueError(f"arm posture must be one of {', '.join(ARM_POSTURES)}, got {arms!r}")
    return ARM_POSTURES[arms]


@dataclass(frozen=True)
class Part:
    """A rigid part of a composite link, in the link's frame.

    Attributes
    ----------
    name : which segment
    mass_kg : its mass [kg]
    along_m, across_m : its centre of mass along the link line from the lower joint and
        across it (positive anterior for an upright link) [m]
    inertia_kg_m2 : about its own centre of mass, medio-lateral axis [kg m^2]
    """

    name: str
    mass_kg: float
    along_m: float
    across_m: float
    inertia_kg_m2: float


def compose(parts: list[Part]) -> tuple[float, float, float, float]:
    """Mass, centre of mass (along, across) and inertia about it of rigid parts [kg, m, m, kg m^2].

    The parallel-axis theorem: J = sum_k (J_k + m_k |c_k - c|^2).
    """
    m = sum(p.mass_kg for p in parts)
    s = sum(p.mass_kg * p.along_m for p in parts) / m
    q = sum(p.mass_kg * p.across_m for p in parts) / m
    j = sum(p.inertia_kg_m2 + p.mass_kg * ((p.along_m - s) ** 2 + (p.across_m - q) ** 2)
            for p in parts)  # fmt: skip
    return float(m), float(s), float(q), float(j)


def _mass_scale(rows: dict[str, DeLevaRow]) -> float:
    """Sum of the fractions the body uses (the published ones sum to 1 within rounding)."""
    r = rows
    legs = r["foot"].mass + r["shank"].mass + r["thigh"].mass
    arm = r["upper_arm"].mass + r["forearm"].mass + r["hand"].mass
    return 2 * legs + r["head"].mass + r["trunk"].mass + 2 * arm


def hat_parts(
    *, sex: Sex, mass_kg: float, hat_length_m: float, arms: str | ArmPosture = DEFAULT_ARMS
) -> list[Part]:
    """Trunk, head and both arms of a de Leva body in the HAT link's frame.

    The model's HAT link runs from the mid-hip to the vertex; de Leva's trunk (CERV-MIDH) and
    head (VERT-CERV) are laid end to end on it, scaled by ``hat_length_m`` over the sum of
    their mean lengths; the shoulder joint sits on the line at de Leva's MIDS-MIDH length
    (same scale); the arm segments keep their mean lengths times that scale. Masses are the
    Table 4 fractions over their sum (so that the body's masses sum to ``mass_kg``).
    """
    r = de_leva_table(sex)
    pose = arm_posture(arms)
    scale_m = mass_kg / _mass_scale(r)
    k = hat_length_m / (r["trunk"].length_m + r["head"].length_m)
    tr, hd = r["trunk"], r["head"]
    l_tr, l_hd = k * tr.length_m, k * hd.length_m

    def own(row: DeLevaRow, length: float, n: int = 1) -> float:
        return n * row.mass * scale_m * (row.rog_ml * length) ** 2

    parts = [
        # trunk: CoM given from CERV (its upper end)
        Part("trunk", tr.mass * scale_m, (1.0 - tr.com_from_origin) * l_tr, 0.0, own(tr, l_tr)),
        # head: CoM given from the vertex (its upper end)
        Part("head", hd.mass * scale_m, hat_length_m - hd.com_from_origin * l_hd, 0.0,
             own(hd, l_hd)),
    ]  # fmt: skip
    shoulder = np.array([k * r["trunk_mids"].length_m, 0.0])

    def direction(angle: float) -> np.ndarray:  # (along, across) of an arm segment
        return np.array([-math.cos(angle), math.sin(angle)])

    d_ua, d_fa = direction(pose.upper_arm_rad), direction(pose.forearm_rad)
    ua, fa, hn = r["upper_arm"], r["forearm"], r["hand"]
    l_ua, l_fa, l_hn = k * ua.length_m, k * fa.length_m, k * hn.length_m
    elbow = shoulder + l_ua * d_ua
    wrist = elbow + l_fa * d_fa
    for row, start, d, length in ((ua, shoulder, d_ua, l_ua), (fa, elbow, d_fa, l_fa),
                                  (hn, wrist, d_fa, l_hn)):  # fmt: skip
        c = start + row.com_from_origin * length * d
        parts.append(Part(f"{row.key}s", 2 * row.mass * scale_m, float(c[0]), float(c[1]),
                          own(row, length, n=2)))  # fmt: skip
    return parts


def de_leva_segments(
    *,
    sex: Sex,
    height_m: float,
    mass_kg: float,
    lengths_m,
    arms: str | ArmPosture = DEFAULT_ARMS,
) -> SegmentTable:
    """The four-link segment table of a de Leva (1996) body (legs doubled, HAT composed).

    Parameters
    ----------
    sex : ``female``, ``male`` or ``unspecified`` (mean of the two columns)
    height_m : stature [m] (scales the foot's radius of gyration, see below)
    mass_kg : body mass [kg]
    lengths_m : l1 foot (toe joint -> ankle), l2 shank, l3 thigh, l4 HAT (hip -> vertex),
        shape (4,) [m]
    arms : arm posture for the HAT (:data:`ARM_POSTURES` name or an :class:`ArmPosture`)

    Returns
    -------
    SegmentTable with ``body="de_leva"``, ``sex``, and ``com_perp_m[3]`` from the arms.

    Notes
    -----
    Shank (KJC-AJC) and thigh (HJC-KJC) are de Leva's joint-centre rows, so their fractions
    apply to the measured links as they are (s from the LOWER joint = (1 - CoM from the
    upper joint) x l). de Leva's foot runs heel -> toe tip, not toe joint -> ankle: its mass
    is used, its centre of mass is put at mid-link (as Winter's ankle/metatarsal row has it)
    and its radius of gyration is 0.279/0.245 (F/M) of the foot length, estimated as de
    Leva's foot-to-stature ratio times ``height_m``.

    References
    ----------
    de Leva (1996), Table 4.
    """
    lengths = checked_lengths(height_m=height_m, mass_kg=mass_kg, lengths_m=lengths_m)
    r = de_leva_table(sex)
    scale_m = mass_kg / _mass_scale(r)
    l1, l2, l3, l4 = (float(v) for v in lengths)
    foot_length = r["foot"].length_m / de_leva_stature_m(sex) * height_m
    mass = np.array([2 * r[k].mass * scale_m for k in ("foot", "shank", "thigh")] + [0.0])
    com = np.array([0.5 * l1, (1.0 - r["shank"].com_from_origin) * l2,
                    (1.0 - r["thigh"].com_from_origin) * l3, 0.0])  # fmt: skip
    rho = np.array([r["foot"].rog_ml * foot_length, r["shank"].rog_ml * l2,
                    r["thigh"].rog_ml * l3, 0.0])  # fmt: skip
    inertia = mass * rho**2
    m4, s4, p4, j4 = compose(hat_parts(sex=sex, mass_kg=mass_kg, hat_length_m=l4, arms=arms))
    mass[3], com[3], inertia[3] = m4, s4, j4
    rho[3] = math.sqrt(j4 / m4)
    return SegmentTable(
        mass_kg=mass,
        length_m=lengths,
        com_m=com,
        radius_of_gyration_m=rho,
        inertia_kg_m2=inertia,
        height_m=float(height_m),
        body_mass_kg=float(mass_kg),
        hat_convention="de_leva",
        com_perp_m=np.array([0.0, 0.0, 0.0, p4]),
        body="de_leva",
        sex=sex,
    )


def standing_inertia_kg_m2(table: SegmentTable, *, ankle_height_m: float) -> float:
    """The whole body's inertia about its centre of mass in standing [kg m^2].

    Standing: shank, thigh and HAT upright (phi = pi), the foot from the toe joint on the
    floor up to the ankle at ``ankle_height_m``; medio-lateral axis; legs as the table's
    doubled links.
    """
    l, s, p = table.length_m, table.com_m, table.com_perp_m
    alpha = math.asin(min(max(ankle_height_m / l[0], 0.0), 0.95))
    phi = np.array([-math.pi / 2 - alpha, math.pi, math.pi, math.pi])
    u = np.stack([np.sin(phi), -np.cos(phi)], axis=1)
    w = np.stack([-np.cos(phi), -np.sin(phi)], axis=1)
    joints = np.vstack([np.zeros(2), np.cumsum(l[:, None] * u, axis=0)])[:4]
    c = joints + s[:, None] * u + p[:, None] * w
    m = table.mass_kg
    c_all = (m[:, None] * c).sum(axis=0) / m.sum()
    return float(np.sum(table.inertia_kg_m2 + m * np.sum((c - c_all) ** 2, axis=1)))


#: rho_i / l_i ranges [-] (foot, shank, thigh, HAT). The published values, converted to
#: this project's links: Winter (2009) Table 4.1 (foot 0.475, shank 0.302, thigh 0.323; HAT
#: trochanter-glenohumeral 0.496 x l_gh, l_gh / l4 = 0.288 / 0.470 of stature (Winter fig. 4.1)
#: -> 0.304) and de Leva (1996) Table 4, both sexes (foot 0.279/0.245 of a foot 0.132/0.148 h
#: long, l1 = 0.107 h -> 0.34; shank 0.246-0.263; thigh 0.329-0.364; the HAT composed here,
#: 0.28-0.31 for hanging or crossed arms), widened by 25 % on either side.
RHO_RANGES = {
    "foot": (0.25, 0.59),
    "shank": (0.18, 0.38),
    "thigh": (0.25, 0.46),
    "hat": (0.21, 0.39),
}
#: largest |p_i| / l_i for a centre of mass still "inside" its segment [-]
MAX_PERP_FRACTION = 0.25
#: masses must sum to the body mass within this relative tolerance [-]
MASS_RTOL = 1e-6
#: ankle height / stature for the standing posture of the inertia check (thesis subject:
#: 0.0673 m / 1.59 m)
ANKLE_HEIGHT_PER_STATURE = 0.0673 / 1.59


def check_segments(
    table: SegmentTable, *, body: str | None = None, sex: str | None = None
) -> tuple[str, ...]:
    """Check that a segment table is a physically consistent body.

    1. masses positive and summing to the body mass (relative tolerance ``MASS_RTOL``);
    2. each centre of mass inside its segment: 0 < s_i < l_i and |p_i| <= 0.25 l_i;
    3. rho_i / l_i within ``RHO_RANGES`` (Winter 2009 and de Leva 1996, widened 25 %);
    4. the HAT's inertia about its centre of mass below the whole body's about the whole
       body's centre of mass in standing, for the de Leva body (``sex``, arms hanging) on the
       same lengths (:func:`standing_inertia_kg_m2`).

    Parameters
    ----------
    table : the segment table
    body : its named body (default ``table.body``); for :data:`LEGACY_BODIES` the failures
        are returned as warnings instead of raised
    sex : for the reference body of check 4 (default ``table.sex``)

    Returns
    -------
    the failures as warning texts (only for a legacy body; empty otherwise)

    Raises
    ------
    BodyCheckError naming the first failing value (every body but the legacy ones).
    """
    body = table.body if body is None else body
    sex = table.sex if sex is None else sex
    if sex not in SEXES:
        sex = "unspecified"
    failures = []
    m, l, s = table.mass_kg, table.length_m, table.com_m
    for i, name in enumerate(table.names):
        if not m[i] > 0:
            failures.append(f"{name} mass {m[i]:.4g} kg is not positive")
    total = float(m.sum())
    if np.isfinite(table.body_mass_kg) and not math.isclose(
        total, table.body_mass_kg, rel_tol=MASS_RTOL
    ):
        failures.append(
            f"segment masses sum to {total:.6g} kg, not the body mass {table.body_mass_kg:.6g} kg"
        )
    for i, name in enumerate(table.names):
        if not 0 < s[i] < l[i]:
            failures.append(
                f"{name} centre of mass s = {s[i]:.4g} m is outside 0..l = {l[i]:.4g} m"
            )
        if abs(table.com_perp_m[i]) > MAX_PERP_FRACTION * l[i]:
            failures.append(
                f"{name} centre of mass {table.com_perp_m[i]:.4g} m off the link line is more "
                f"than {MAX_PERP_FRACTION:g} l = {MAX_PERP_FRACTION * l[i]:.4g} m"
            )
    for i, key in enumerate(("foot", "shank", "thigh", "hat")):
        lo, hi = RHO_RANGES[key]
        ratio = table.radius_of_gyration_m[i] / l[i]
        if not lo <= ratio <= hi:
            failures.append(
                f"{table.names[i]} radius of gyration {table.radius_of_gyration_m[i]:.4g} m = "
                f"{ratio:.3f} l is outside the published range {lo:g}..{hi:g} l"
            )
    height = table.height_m if np.isfinite(table.height_m) else float(l.sum() + 0.04 * l.sum())
    mass = table.body_mass_kg if np.isfinite(table.body_mass_kg) else total
    ankle = ANKLE_HEIGHT_PER_STATURE * height
    reference = de_leva_segments(sex=sex, height_m=height, mass_kg=mass, lengths_m=l,
                                 arms="hanging")  # fmt: skip
    whole = standing_inertia_kg_m2(reference, ankle_height_m=ankle)
    j4 = float(table.inertia_kg_m2[3])
    if not j4 < whole:
        failures.append(
            f"{table.names[3]} inertia {j4:.4g} kg m^2 about its centre of mass is not below "
            f"the whole body's {whole:.4g} kg m^2 about the body's centre of mass in standing"
        )
    if not failures:
        return ()
    if body in LEGACY_BODIES:
        return tuple(f"body {body}: {f}" for f in failures)
    raise BodyCheckError(f"body {body}: {failures[0]}")


def body_segments(
    *,
    body: BodyName = DEFAULT_BODY,
    sex: Sex = "unspecified",
    height_m: float,
    mass_kg: float,
    lengths_m,
    arms: str | ArmPosture = DEFAULT_ARMS,
) -> SegmentTable:
    """The segment table of a named body (not yet checked: see :func:`checked_segments`).

    ``thesis_table_3_1`` and ``winter_gh`` are ``winter_segments`` with the "thesis" and
    "winter_gh" HAT conventions, numbers unchanged (they ignore ``sex`` and ``arms``).
    """
    if sex not in SEXES:
        raise ValueError(f"sex must be one of {', '.join(SEXES)}, got {sex!r}")
    if body == "de_leva":
        return de_leva_segments(sex=sex, height_m=height_m, mass_kg=mass_kg,
                                lengths_m=lengths_m, arms=arms)  # fmt: skip
    hat = {THESIS_BODY: "thesis", "winter_gh": "winter_gh"}.get(body)
    if hat is None:
        raise ValueError(f"body must be one of {', '.join(BODIES)}, got {body!r}")
    table = winter_segments(height_m=height_m, mass_kg=mass_kg, lengths_m=lengths_m,
                            hat_convention=hat)  # fmt: skip
    return replace(table, body=body, sex=sex)


def checked_segments(**kwargs) -> tuple[SegmentTable, tuple[str, ...]]:
    """:func:`body_segments` and :func:`check_segments`: (table, warnings); raises
    ``BodyCheckError`` for a body that fails (``ValueError`` for bad arguments)."""
    table = body_segments(**kwargs)
    return table, check_segments(table)


def body_of(document: dict) -> str:
    """The named body of a model JSON (or template body): ``body``, else from the old
    ``hat_convention`` key (``thesis`` -> ``thesis_table_3_1``), else the thesis body (files
    written before either was recorded were all Table 3.1)."""
    if document.get("body"):
        return str(document["body"])
    return BODY_OF_HAT_CONVENTION.get(str(document.get("hat_convention", "thesis")), THESIS_BODY)
