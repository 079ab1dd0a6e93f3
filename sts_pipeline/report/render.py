"""The page's templates (``sts_pipeline/report/templates/``) and the one environment that
renders them.

A section's Python computes its context (numbers, rows, figure names, constants from their
definitions) and its template lays it out. The environment is jinja2's with autoescape on,
``StrictUndefined`` (a name the context lacks is an error, never an empty cell) and
``trim_blocks``/``lstrip_blocks``. Two choices keep the page byte-identical to the one
written as Python strings before (docs/report.md, "Templates"):

- every ``{{ value }}`` is escaped by ``html.escape`` (``&quot;``, ``&#x27;``) as ``esc``
  did, not by markupsafe's spelling (``&#34;``, ``&#39;``), and a missing value (None,
  NaN, pd.NA) prints as nothing: ``finalize`` escapes, so autoescape leaves it alone;
  ``Markup`` (HTML a helper already built) passes unchanged;
- the page has no whitespace between its tags, so an ``.html`` template's line breaks and
  the indentation after them are layout only and are dropped when it is loaded
  (``JoinLines``): write one element or tag per line, keep a tag (``{% ... %}``) and a run
  of prose on one line, and put a needed space inside a line. Other files (``style.css``)
  are included byte for byte.
"""

from __future__ import annotations

import html
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import jinja2
from jinja2.ext import Extension
from markupsafe import Markup

from sts_pipeline.report.text import cell_text

__all__ = ["Cell", "Markup", "line", "macro", "render"]

_LINE_BREAK = re.compile(r"\n[ \t]*")


class JoinLines(Extension):
    """Drop an ``.html`` template's line breaks and the indentation after them."""

    def preprocess(self, source: str, name: str | None, filename: str | None = None) -> str:
        if name is not None and name.endswith(".html"):
            return _LINE_BREAK.sub("", source)
        return source


def _finalize(value: Any) -> Any:
    """``{{ value }}`` as ``esc`` writes it (HTML passes as it is)."""
    if isinstance(value, Markup):
        return value
    return Markup(html.escape(cell_text(value)))


@dataclass(frozen=True)
class Cell:
    """A table cell laid out by the macro ``macro`` of ``templates/cells.html`` with the
    keyword arguments ``args`` (its data, escaped by the macro): ``table.html`` calls it."""

    macro: str
    args: Mapping[str, Any]


_ENV = jinja2.Environment(
    loader=jinja2.PackageLoader("sts_pipeline.report", "templates"),
    autoescape=True,
    undefined=jinja2.StrictUndefined,
    trim_blocks=True,
    lstrip_blocks=True,
    keep_trailing_newline=True,
    finalize=_finalize,
    extensions=[JoinLines],
)
_ENV.tests["cell"] = lambda value: isinstance(value, Cell)


def render(name: str, /, **context: Any) -> str:
    """The template ``name`` rendered with ``context``. A string of HTML, as the section
    functions return; wrap it in ``Markup`` to pass it into another template (a ``Markup``
    plus a ``str`` would escape the ``str``, so none is returned)."""
    return _ENV.get_template(name).render(**context)


def macro(template: str, name: str, /, **context: Any) -> str:
    """The macro ``name`` of the template ``template`` called with ``context`` (HTML, as
    ``render``): for a fragment a helper returns outside any template (``html.skip_html``)."""
    return str(getattr(_ENV.get_template(template).module, name)(**context))


def line(name: str, /, **context: Any) -> str:
    """One line of "At a glance": the macro ``name`` of ``templates/glance_lines.html``
    called with ``context`` (HTML, as ``render``)."""
    return macro("glance_lines.html", name, **context)
