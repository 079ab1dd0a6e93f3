"""Every table kind of the docs' generated blocks: the kind in a block's id -> its builder."""

from __future__ import annotations

from sts_pipeline.doctables import opensim, tables, truth
from sts_pipeline.doctables.tables import Builder

BUILDERS: dict[str, Builder] = {
    "simulation": tables.simulation_table,
    "verdicts": tables.verdict_table,
    "prediction": tables.prediction_table,
    "body-gap": tables.body_gap_table,
    "measurement": truth.measurement_table,
    "contact": truth.contact_table,
    "invdyn": truth.invdyn_table,
    "opensim-check": opensim.opensim_check_table,
    "moco": opensim.moco_table,
}
