"""The workflow config's JSON schema: the schema file's structure plus every declared option.

The schema file (``workflow/schemas/config.schema.yaml``) keeps what is not an option of a
stage: the subjects and their trials, the paths, the run lists and switches the workflow
plans from, the prediction's people and scenarios. Every settings field that declares a
config key (``DECLARED``, ``sts_pipeline.settings.option(..., config=...)``) is written into it
by :func:`config_schema` (type, choices, bounds, default, description from the field), so
a new numeric option with a config key is its field and its docs line. Unknown keys still
fail: the blocks are closed (``additionalProperties: false``) and :func:`config_problem`
says which key in one line. Light imports only (the declarations), like ``workflow.params``;
beside the packages it reads, so that ``sts init`` (a stage) and the workflow share it.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Iterable, MutableMapping
from pathlib import Path

import yaml

from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.contact.settings import ContactSettings
from sts_pipeline.control.settings import (
    IntegratorSettings,
    OscSettings,
    QpSettings,
    SimulationSettings,
    WhatIfSettings,
)
from sts_pipeline.dynamics.settings import InvdynSettings
from sts_pipeline.guards import JobLimits
from sts_pipeline.io.settings import IngestSettings
from sts_pipeline.kinematics.settings import SagittalOptions
from sts_pipeline.opensim.settings import ExportSettings, MocoSettings
from sts_pipeline.predict.settings import PredictSettings, RiseSelection, TemplateSettings
from sts_pipeline.settings import inject_schema
from sts_pipeline.signal import Lowpass
from sts_pipeline.synth_settings import SynthSettings
from sts_pipeline.verdict import VerdictLimits

#: The settings classes whose fields declare their options (and config keys), in the order
#: their keys enter the schema.
DECLARED: tuple[type, ...] = (
    SynthSettings,
    IngestSettings,
    SagittalOptions,
    Lowpass,
    ContactSettings,
    InvdynSettings,
    OscSettings,
    IntegratorSettings,
    SimulationSettings,
    QpSettings,
    WhatIfSettings,
    BaselineSettings,
    ExportSettings,
    MocoSettings,
    TemplateSettings,
    RiseSelection,
    PredictSettings,
    VerdictLimits,
    JobLimits,
)


@functools.cache
def _built(path: str, classes: tuple[type, ...]) -> dict:
    schema = yaml.safe_load(Path(path).read_text())
    return inject_schema(schema, classes)


def config_schema(path: str | Path, classes: Iterable[type] | None = None) -> dict:
    """The schema file at ``path`` with the declared options of ``classes`` (default
    ``DECLARED``; a fresh copy: validation with defaults writes into its ``default``s)."""
    return copy.deepcopy(_built(str(path), tuple(DECLARED if classes is None else classes)))


def _with_defaults(validator_class):
    """The validator that fills each property's default as it validates (as
    ``snakemake.utils.validate`` does: jsonschema's FAQ recipe)."""
    from jsonschema import validators

    properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, props, instance, schema):
        if isinstance(instance, MutableMapping):
            for name, sub in props.items():
                if "default" in sub:
                    instance.setdefault(name, sub["default"])
        yield from properties(validator, props, instance, schema)

    return validators.extend(validator_class, {"properties": set_defaults})


def _where(error) -> str:
    """The dotted config key of a validation error; an unknown key named itself."""
    key = ".".join(str(p) for p in error.absolute_path)
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        known = set(error.schema.get("properties", {}))
        extra = sorted(str(k) for k in error.instance if k not in known)
        if extra:
            name = f"{key}.{extra[0]}" if key else extra[0]
            return f"{name}: unknown key (not in the schema, no option declares it)"
    return f"{key or '(top level)'}: {error.message}"


def config_problem(
    config: MutableMapping, schema_path: str | Path, sources: Iterable[str | Path]
) -> str | None:
    """Validate ``config`` against :func:`config_schema`, filling the defaults; the first
    problem as one line naming the config file(s) and the key, or None."""
    from jsonschema import Draft202012Validator
    from jsonschema.exceptions import best_match

    schema = config_schema(schema_path)
    validator = _with_defaults(Draft202012Validator)(schema)
    error = best_match(validator.iter_errors(config))
    if error is None:
        return None
    files = ", ".join(str(s) for s in sources) or "the config"
    return f"config error in {files}: {_where(error)}"
