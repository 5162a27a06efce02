"""MkDocs hook: the Sphinx roles of venosus' docstrings (``:mod:`venosus.io```, ``:func:`~venosus.x.f```)
as cross-references in the API reference.

mkdocstrings renders docstrings as Markdown, where a role stays literal text (``:func:`` before a code
span). This hook turns each role and its code span into an optional autorefs reference: a link where
the target is documented on the site (a full dotted path), the code span alone otherwise (a relative
name such as ``:func:`fit_direct``` inside its own module). A leading ``~`` shows the last component,
``title <target>`` shows the title, as in Sphinx. Optional references never warn.
"""

from __future__ import annotations

import html
import re

ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|exc|obj):<code>(?P<text>[^<]*)</code>")
EXPLICIT = re.compile(r"^(?P<title>.*?)\s*<(?P<target>[^<>]+)>$")


def _replace(match: re.Match) -> str:
    text = html.unescape(match["text"]).strip()
    explicit = EXPLICIT.match(text)
    if explicit:
        title, target = explicit["title"], explicit["target"]
    else:
        target = text.lstrip("~")
        title = target.rsplit(".", 1)[-1] if text.startswith("~") else target
    target = target.rstrip("()")
    shown = f"<code>{html.escape(title)}</code>"
    if not target.startswith("venosus."):
        return shown
    return f'<autoref identifier="{html.escape(target)}" optional>{shown}</autoref>'


def on_page_content(html_text: str, page, config, files) -> str:  # noqa: ARG001 (the MkDocs hook signature)
    return ROLE.sub(_replace, html_text)
