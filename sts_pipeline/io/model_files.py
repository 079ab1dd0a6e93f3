"""The subject model and chair-contact files (docs/contracts.md, "model" and "contact"):
read, checked and turned into the objects of ``sts_pipeline.model`` here, so ``model/``
has no file formats and no I/O (it writes its JSON form with ``to_json_dict``; the parsers
``*_from_json`` are their inverses on the parsed JSON, raising ``KeyError``/``ValueError``
on bad content).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from sts_pipeline.io.files import read_json_as
from sts_pipeline.model.anthropometry import SEGMENT_NAMES, SegmentTable
from sts_pipeline.model.contact_geometry import ContactGeometry
from sts_pipeline.model.contact_laws import (
    Gauss5,
    GaussianContact,
    KelvinVoigtContact,
    KelvinVoigtLaw,
)
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.person import person_problem


def segments_from_json(segments: list[dict]) -> SegmentTable:
    """The ``segments`` list of a model JSON (inverse of ``SegmentTable.to_json_list``)."""
    if len(segments) != 4:
        raise ValueError(f"expected 4 segments, got {len(segments)}")
    keys = ("mass_kg", "length_m", "com_m", "radius_of_gyration_m", "inertia_kg_m2")
    vals = {k: [float(seg[k]) for seg in segments] for k in keys}
    vals["com_perp_m"] = [float(seg.get("com_perp_m", 0.0)) for seg in segments]
    return SegmentTable(
        names=tuple(str(seg.get("name", SEGMENT_NAMES[i])) for i, seg in enumerate(segments)),
        **vals,
    )


def geometry_from_json(data: dict) -> ContactGeometry:
    """A ``contact_geometry`` block (inverse of ``ContactGeometry.to_json_dict``)."""
    return ContactGeometry(
        seat_height_m=float(data["seat_height_m"]),
        L_m=float(data["L_m"]),
        R_m=float(data["R_m"]),
        x_ref_m=float(data["x_ref_m"]),
        eta_seated=float(data.get("eta_seated", 0.5)),
    )


def model_from_json(data: dict) -> FourLinkModel:
    """The model of a parsed model JSON (inverse of ``FourLinkModel.to_json_dict``)."""
    segments = list(data["segments"])
    names = [seg.get("name") for seg in segments]
    if sorted(map(str, names)) == sorted(SEGMENT_NAMES) and names != list(SEGMENT_NAMES):
        segments = sorted(segments, key=lambda seg: SEGMENT_NAMES.index(seg["name"]))
    table = replace(
        segments_from_json(segments),
        height_m=float(data.get("height_m", float("nan")) or float("nan")),
        body_mass_kg=float(data.get("mass_kg", float("nan")) or float("nan")),
    )
    geom = data.get("contact_geometry")
    return FourLinkModel(
        segments=table,
        b_x_m=float(data["b_x_m"]),
        b_y_m=float(data["b_y_m"]),
        g_m_s2=float(data.get("g_m_s2", 9.81)),
        contact_geometry=None if not geom else geometry_from_json(geom),
    )


def gaussian_from_json(data: dict) -> GaussianContact:
    """A parsed ``gaussian.json`` (or a template's contact block)."""

    def law(d: dict) -> Gauss5:
        return Gauss5(a=d["a_N"], b=d["b"], c=d["c"])

    geom = data.get("contact_geometry")
    return GaussianContact(
        vertical=law(data["vertical"]),
        horizontal=law(data["horizontal"]),
        geometry=geometry_from_json(geom) if geom else None,
    )


def kelvin_voigt_from_json(data: dict) -> KelvinVoigtContact:
    """A parsed ``kelvin_voigt.json``."""

    def law(d: dict) -> KelvinVoigtLaw:
        return KelvinVoigtLaw(float(d["mu1_N"]), float(d["mu2_N"]), float(d["c_N_s_m"]))

    geom = data.get("contact_geometry")
    return KelvinVoigtContact(
        vertical=law(data["vertical"]),
        horizontal=law(data["horizontal"]),
        geometry=geometry_from_json(geom) if geom else None,
    )


def _checked_model(data: dict) -> FourLinkModel:
    """A model file's model, also checked against a person (height, masses, lengths)."""
    model = model_from_json(data)
    seg = model.segments
    why = person_problem(seg.height_m, seg.body_mass_kg, seg.length_m, seg.mass_kg)
    if why is not None:
        raise ValueError(why)
    return model


def read_model(path: str | Path) -> FourLinkModel:
    """Load ``results/model/{subject}.json``; an unreadable or invalid file is one
    ``InputError`` line naming it."""
    return read_json_as(path, _checked_model, "model file")


def read_gaussian_contact(path: str | Path) -> GaussianContact:
    """Load ``contact/{subject}/gaussian.json``."""
    return read_json_as(path, gaussian_from_json, "Gaussian contact file")


def read_kelvin_voigt_contact(path: str | Path) -> KelvinVoigtContact:
    """Load ``contact/{subject}/kelvin_voigt.json``."""
    return read_json_as(path, kelvin_voigt_from_json, "Kelvin-Voigt contact file")
