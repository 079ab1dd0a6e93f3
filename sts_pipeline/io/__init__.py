"""Input and output at the edges: file formats, units, atomic writes, provenance.

Only modules in this package touch paths and file formats; the numerical core
receives arrays and tables in SI units.
"""

#: the public modules (each an edge: a format, a file kind, or the results layout)
__all__ = [
    "c3d",
    "c3d_write",
    "contracts",
    "files",
    "gaps",
    "ingested",
    "labframe",
    "layout",
    "markerset",
    "model_files",
    "plausibility",
    "recording",
    "torques",
    "trc",
]
