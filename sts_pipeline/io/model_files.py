"""Readers of the subject model and chair-contact JSON files (docs/contracts.md, "model" and
"contact"): the file read and checked here, the objects built by ``from_json_dict`` in
``sts_pipeline.model`` (which takes data, not paths)."""

from __future__ import annotations

from pathlib import Path

from sts_pipeline.io.files import read_json_as
from sts_pipeline.model.contact_laws import GaussianContact, KelvinVoigtContact
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.person import person_problem


def _checked_model(data: dict) -> FourLinkModel:
    """A model file's model, also checked against a person (height, masses, lengths)."""
    model = FourLinkModel.from_json_dict(data)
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
    return read_json_as(path, GaussianContact.from_json_dict, "Gaussian contact file")


def read_kelvin_voigt_contact(path: str | Path) -> KelvinVoigtContact:
    """Load ``contact/{subject}/kelvin_voigt.json``."""
    return read_json_as(path, KelvinVoigtContact.from_json_dict, "Kelvin-Voigt contact file")
