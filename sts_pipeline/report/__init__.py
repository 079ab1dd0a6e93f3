"""The comparison report's core: read the results tree, tabulate, write the page.

``collect`` (which subjects, trials and runs exist, from the results alone), ``summary``
(summary.csv rows, thesis rows, metric merging), ``motion`` (columns, joint positions),
``html`` (stylesheet, tables, page), ``context``, ``sections`` and ``run_sections`` (one
function per section), ``figures`` (matplotlib) and ``build`` (``build_report``). The
command-line edge is ``sts_pipeline.stages.report``; see docs/report.md.
"""

#: the public modules: ``build.build_report`` writes the page from ``collect``'s results and
#: ``summary``'s rows; the sections, figures and HTML helpers are its internals
__all__ = ["build", "collect", "summary"]
