"""Tables of measured figures in the docs, written from a results tree (issue 33).

``tables`` builds each table kind from a results tree; ``blocks`` finds the generated
blocks of a Markdown page, rewrites them and compares them with a tolerance. The edge is
``sts docs-tables`` (``sts_pipeline.stages.docs_tables``).
"""

#: the public modules
__all__ = ["blocks", "kinds", "opensim", "tables", "truth"]
