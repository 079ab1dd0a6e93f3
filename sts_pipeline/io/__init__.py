"""Input and output at the edges: file formats, units, atomic writes, provenance.

Only modules in this package touch paths and file formats; the numerical core
receives arrays and tables in SI units.
"""
