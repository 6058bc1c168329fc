"""The report's document model and its two renderings: Markdown (``report.md``) and HTML (``report.html``).

A report is a list of :class:`Block` (title, headings, paragraphs, tables, figures), built once by
:mod:`vavlab.report.sections` and rendered here twice: :func:`render_markdown` (figures linked)
and :func:`render_html` (one self-contained page: figures embedded as base64 PNG, tables as
HTML in scroll boxes, prose through Python-Markdown).
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from vavlab.report.tables import to_html, to_markdown


def demote_headings(text: str, levels: int = 2) -> str:
    """Markdown with every ``#`` heading moved down ``levels`` levels (to nest a document in the report)."""
    return re.sub(r"^(#+) ", lambda m: "#" * min(len(m.group(1)) + levels, 6) + " ", text, flags=re.M)


def _md_figure(name: str, caption: str, prefix: str) -> str:
    """A figure in Markdown: the image (linked under ``prefix``), then its caption in italics."""
    return f"![{caption}]({prefix}{name})\n\n*{caption}*\n"


def _md_to_html(text: str) -> str:
    """Markdown (generated paragraphs, bullets, rules.md) as HTML.

    Python-Markdown with its ``tables`` extension; raw HTML in the text is escaped. Nested
    documents arrive with their headings already moved down (:func:`demote_headings`).
    """
    import markdown

    md = markdown.Markdown(extensions=["tables"])
    md.preprocessors.deregister("html_block")
    md.inlinePatterns.deregister("html")
    return md.convert(text)


@dataclass(frozen=True)
class Block:
    """One block of the report document, rendered to Markdown and to HTML alike.

    ``kind``: ``"title"``, ``"heading"``, ``"text"`` (a Markdown paragraph), ``"markdown"``
    (Markdown that brings its own blank lines), ``"table"`` (``frame`` with ``digits``) or
    ``"figure"`` (``path`` with ``text`` as caption).
    """

    kind: str
    text: str = ""
    frame: pd.DataFrame | None = None
    digits: int = 2
    path: Path | None = None


def _markdown_of(block: Block, prefix: str) -> list[str]:
    """The Markdown lines of one block (figures linked under ``prefix``)."""
    if block.kind == "title":
        return [f"# {block.text}", ""]
    if block.kind == "heading":
        return [f"## {block.text}", ""]
    if block.kind == "text":
        return [block.text, ""]
    if block.kind == "markdown":
        return [block.text]
    if block.kind == "table":
        assert block.frame is not None
        return [to_markdown(block.frame, block.digits)]
    assert block.path is not None
    return [_md_figure(block.path.name, block.text, prefix)]


def slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading (lower case, punctuation dropped, spaces as hyphens)."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _html_of(block: Block) -> str:
    """The HTML of one block (headings with their GitHub anchor, figures embedded as base64 PNG)."""
    if block.kind == "title":
        return f"<h1>{html.escape(block.text)}</h1>"
    if block.kind == "heading":
        return f"<h2 id='{slug(block.text)}'>{html.escape(block.text)}</h2>"
    if block.kind in ("text", "markdown"):
        return _md_to_html(block.text)
    if block.kind == "table":
        assert block.frame is not None
        return to_html(block.frame, block.digits)
    assert block.path is not None
    data = base64.b64encode(block.path.read_bytes()).decode("ascii")
    caption = html.escape(block.text)
    return (
        f"<figure><img alt='{caption}' src='data:image/png;base64,{data}'><figcaption>{caption}</figcaption></figure>"
    )


def render_markdown(doc: Sequence[Block], prefix: str = "figures/") -> str:
    """The document as Markdown (figures linked under ``prefix``)."""
    return "\n".join(line for block in doc for line in _markdown_of(block, prefix))


def wrap_tables(text: str) -> str:
    """Every ``<table>`` of ``text`` inside a ``div.tablewrap`` box that scrolls horizontally (:data:`_CSS`)."""
    text = re.sub(r"<table\b", "<div class='tablewrap'><table", text)
    return text.replace("</table>", "</table></div>")


def render_html(doc: Sequence[Block]) -> str:
    """The document as one self-contained HTML page (figures embedded, tables in scroll boxes)."""
    return "\n".join(
        [
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            "<meta name='viewport' content='width=device-width, initial-scale=1'><title>vavlab study report</title>",
            f"<style>{_CSS}</style></head><body>",
            *(wrap_tables(_html_of(b)) for b in doc),
            "</body></html>",
        ]
    )


#: The page's style: readable width, tables that scroll sideways, figures that fit.
_CSS = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45}"
    ".tablewrap{overflow-x:auto;max-width:100%;margin:1em 0}"
    "table{border-collapse:collapse;font-size:82%}"
    "table td,table th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
    "table th{white-space:normal;overflow-wrap:anywhere;vertical-align:bottom;background:#f4f4f4}"
    "table td{white-space:nowrap}table td:first-child,table th:first-child{text-align:left}"
    "table td:first-child{white-space:normal;min-width:9em}"
    "img{max-width:100%;border:1px solid #ddd}figcaption{font-style:italic;margin-bottom:1.5em}"
)
