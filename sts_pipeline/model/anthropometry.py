"""Winter anthropometry for the four-link sagittal model (thesis section 3.2.1, Table 3.1).

Segment masses, centre-of-mass offsets ``s_i`` (from the LOWER joint of link i,
DESIGN.md), radii of gyration about the centre of mass and moments of inertia
``J_i = m_i rho_i**2`` are computed from body mass and the four measured link
lengths with the ratios of Winter's Table 4.1 (kept in
``sts_pipeline/data/winter_segments.csv`` with its source). Links 1-3 (feet,
shanks, thighs) represent both sides: their masses and inertias are doubled.

Which Winter ratio gives each value of thesis Table 3.1 (see docs/model.md):

* foot: m = 2 * 0.0145 M, s = 0.50 l (the foot is symmetric), rho = 0.475 l;
* shank, thigh: m = 2 * 0.0465 M, 2 * 0.100 M; s = 0.567 l, Winter's *distal*
  ratio, i.e. measured from the ankle resp. knee = the lower joint (consistent
  with DESIGN.md); rho = 0.302 l, 0.323 l (about the centre of mass);
* HAT: m = 0.678 M; s = 0.374 l4 from the hip, which is Winter's *distal*
  ratio of the "greater trochanter / glenohumeral joint" row applied from the
  proximal (hip) end; rho = 0.903 l4, the centre-of-mass radius of gyration of
  the *other* HAT row ("greater trochanter / mid rib", whose centre of mass
  lies at 1.142 of that length). Both HAT values therefore mix reference
  points; ``hat_convention="winter_gh"`` gives the self-consistent Winter row
  (s = 0.626 l4 from the hip, rho = 0.496 l4) instead.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from importlib import resources
from typing import Literal

import numpy as np

SEGMENT_NAMES: tuple[str, str, str, str] = ("foot", "shank", "thigh", "hat")

HatConvention = Literal["thesis", "winter_gh"]


@dataclass(frozen=True)
class WinterRow:
    """One row of Winter's Table 4.1 (fractions of segment length / body mass)."""

    key: str
    segment: str
    definition: str
    mass_fraction: float
    com_proximal: float
    com_distal: float
    rog_com: float
    rog_proximal: float
    rog_distal: float


def _float(text: str) -> float:
    return float(text) if text.strip() else float("nan")


def winter_table() -> dict[str, WinterRow]:
    """Winter's segment table as shipped in ``sts_pipeline/data/winter_segments.csv``.

    Returns
    -------
    rows keyed by ``foot``, ``leg``, ``thigh``, ``hat_gh``, ``hat_midrib``.

    References
    ----------
    Winter, D. A. (2009). Biomechanics and Motor Control of Human Movement,
    4th ed., Wiley, Table 4.1.
    """
    text = resources.files("sts_pipeline").joinpath("data/winter_segments.csv").read_text()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    rows = {}
    for rec in csv.DictReader(lines):
        rows[rec["key"]] = WinterRow(
            key=rec["key"],
            segment=rec["segment"],
            definition=rec["definition"],
            mass_fraction=_float(rec["mass_fraction"]),
            com_proximal=_float(rec["com_proximal"]),
            com_distal=_float(rec["com_distal"]),
            rog_com=_float(rec["rog_com"]),
            rog_proximal=_float(rec["rog_proximal"]),
            rog_distal=_float(rec["rog_distal"]),
        )
    return rows


#: The per-segment arrays of a SegmentTable (each shape (4,)).
ARRAY_FIELDS = (
    "mass_kg",
    "length_m",
    "com_m",
    "radius_of_gyration_m",
    "inertia_kg_m2",
    "com_perp_m",
)


def _readonly(values) -> np.ndarray:
    arr = np.array(values, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class SegmentTable:
    """Inertial parameters of the four links (foot, shank, thigh, HAT).

    Attributes
    ----------
    mass_kg : segment masses m_i, shape (4,), [kg]; links 1-3 both sides
    length_m : link lengths l_i, shape (4,), [m]
    com_m : s_i, distance from the lower joint of link i to its centre of mass, (4,), [m]
    radius_of_gyration_m : rho_i about the centre of mass, (4,), [m]
    inertia_kg_m2 : J_i = m_i rho_i**2 about the centre of mass, (4,), [kg m^2]
    names : segment names
    height_m, body_mass_kg : subject data the table was made from (NaN if unknown)
    hat_convention : which Winter ratios gave the HAT values (``thesis``, ``winter_gh``,
        ``de_leva`` for the de Leva body, or ``custom`` for tables read from files); kept for
        old readers, ``body`` names the table
    body : the named body (``model/bodies.py``: ``de_leva``, ``thesis_table_3_1``,
        ``winter_gh``; ``custom`` for tables read from files)
    sex : which columns of a by-sex table (``female``, ``male``, ``unspecified``)
    com_perp_m : p_i, offset of the centre of mass perpendicular to the link line, (4,), [m];
        positive anterior for an upright segment: the centre of mass of link i sits at
        ``P_i + s_i u_i + p_i w_i`` with ``u_i = (sin phi_i, -cos phi_i)`` and
        ``w_i = (-cos phi_i, -sin phi_i)`` (u turned clockwise by 90 deg); zeros by default
        (docs/model.md, "Centre of mass off the link line")
    """

    mass_kg: np.ndarray
    length_m: np.ndarray
    com_m: np.ndarray
    radius_of_gyration_m: np.ndarray
    inertia_kg_m2: np.ndarray
    names: tuple[str, ...] = SEGMENT_NAMES
    height_m: float = float("nan")
    body_mass_kg: float = float("nan")
    hat_convention: str = field(default="custom")
    com_perp_m: np.ndarray | None = None
    body: str = "custom"
    sex: str = "unspecified"

    def __post_init__(self) -> None:
        if self.com_perp_m is None:
            object.__setattr__(self, "com_perp_m", np.zeros(4))
        for name in ARRAY_FIELDS:
            arr = _readonly(getattr(self, name))
            if arr.shape != (4,):
                raise ValueError(f"SegmentTable.{name} must have shape (4,), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"SegmentTable.{name} must be finite")
            object.__setattr__(self, name, arr)
        if len(self.names) != 4:
            raise ValueError("SegmentTable.names must have 4 entries")
        if np.any(self.mass_kg <= 0) or np.any(self.length_m <= 0):
            raise ValueError("segment masses and lengths must be positive")
        if np.any(self.inertia_kg_m2 < 0):
            raise ValueError("segment inertias must be non-negative")

    @property
    def total_mass_kg(self) -> float:
        """Sum of the four link masses (legs doubled) [kg]."""
        return float(self.mass_kg.sum())

    def to_json_list(self) -> list[dict[str, float | str]]:
        """The ``segments`` list of the model JSON (docs/contracts.md, "model")."""
        return [
            {
                "name": self.names[i],
                "mass_kg": float(self.mass_kg[i]),
                "length_m": float(self.length_m[i]),
                "com_m": float(self.com_m[i]),
                "radius_of_gyration_m": float(self.radius_of_gyration_m[i]),
                "inertia_kg_m2": float(self.inertia_kg_m2[i]),
                "com_perp_m": float(self.com_perp_m[i]),
            }
            for i in range(4)
        ]


def checked_lengths(*, height_m: float, mass_kg: float, lengths_m) -> np.ndarray:
    """The four link lengths as an array (4,) [m], after checking a body table's inputs:
    four finite positive lengths, a positive height and mass (``ValueError`` otherwise)."""
    lengths = np.asarray(lengths_m, dtype=float).reshape(-1)
    if lengths.shape != (4,):
        raise ValueError(f"lengths_m must have 4 entries, got {lengths.size}")
    if not (np.isfinite(height_m) and height_m > 0 and np.isfinite(mass_kg) and mass_kg > 0):
        raise ValueError("height_m and mass_kg must be positive")
    if np.any(~np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ValueError("lengths_m must be positive")
    return lengths


def winter_segments(
    *,
    height_m: float,
    mass_kg: float,
    lengths_m,
    hat_convention: HatConvention = "thesis",
) -> SegmentTable:
    """Winter anthropometry of the four-link model (thesis section 3.2.1, Table 3.1).

    Parameters
    ----------
    height_m : body height h [m] (kept for reference; the lengths are given)
    mass_kg : body mass M [kg]
    lengths_m : link lengths (l1 foot, l2 shank, l3 thigh, l4 HAT), shape (4,), [m];
        thesis: l4 = h - a - l2 - l3 (hip to the middle of the head)
    hat_convention : ``"thesis"`` (default, reproduces Table 3.1: s4 = 0.374 l4,
        rho4 = 0.903 l4) or ``"winter_gh"`` (the self-consistent Winter
        trochanter/glenohumeral row: s4 = 0.626 l4 from the hip, rho4 = 0.496 l4)

    Returns
    -------
    SegmentTable with legs and feet doubled.

    References
    ----------
    Winter (2009), Table 4.1; thesis section 3.2.1 and Table 3.1.
    """
    lengths = checked_lengths(height_m=height_m, mass_kg=mass_kg, lengths_m=lengths_m)
    w = winter_table()
    foot, leg, thigh, hat = w["foot"], w["leg"], w["thigh"], w["hat_gh"]
    mass = (
        np.array(
            [
                2 * foot.mass_fraction,
                2 * leg.mass_fraction,
                2 * thigh.mass_fraction,
                hat.mass_fraction,
            ]
        )
        * mass_kg
    )
    # Lower joint of foot (toe) / shank (ankle) / thigh (knee) is Winter's distal end;
    # the foot is symmetric (0.5 / 0.5).
    s_frac = [foot.com_distal, leg.com_distal, thigh.com_distal]
    rho_frac = [foot.rog_com, leg.rog_com, thigh.rog_com]
    if hat_convention == "thesis":
        s_frac.append(hat.com_distal)
        rho_frac.append(w["hat_midrib"].rog_com)
    elif hat_convention == "winter_gh":
        s_frac.append(hat.com_proximal)
        rho_frac.append(hat.rog_com)
    else:
        raise ValueError(f"unknown hat_convention {hat_convention!r}")
    com = np.array(s_frac) * lengths
    rho = np.array(rho_frac) * lengths
    return SegmentTable(
        mass_kg=mass,
        length_m=lengths,
        com_m=com,
        radius_of_gyration_m=rho,
        inertia_kg_m2=mass * rho**2,
        height_m=float(height_m),
        body_mass_kg=float(mass_kg),
        hat_convention=hat_convention,
        body={"thesis": "thesis_table_3_1", "winter_gh": "winter_gh"}[hat_convention],
    )
