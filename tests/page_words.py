"""Missing-value words ("nan", "NaN", "None") in a report page's visible text (issue 29,
item 5): used on the fixture's page (tests/report/test_missing_values.py) and on the CI
cohort's own page (tests/workflow/test_e2e_rerun.py)."""

from __future__ import annotations

import html as html_lib
import re

MISSING_WORD = re.compile(r"\b(?:nan|NaN|NAN|None)\b")


def page_text(page: str) -> str:
    """The page's visible text and attribute-free markup: no scripts, styles or URLs."""
    page = re.sub(r"<(script|style)\b.*?</\1>", " ", page, flags=re.S | re.I)
    page = re.sub(r'\b(?:src|href)="[^"]*"', " ", page)
    page = re.sub(r"<[^>]+>", " ", page)
    return html_lib.unescape(page)


def missing_words(page: str) -> list[str]:
    """Each missing-value word of the page with some text around it."""
    body = page_text(page)
    return [body[max(0, m.start() - 60) : m.end() + 20] for m in MISSING_WORD.finditer(body)]
