"""Reading the report page in tests: tables (caption, header, cells), images with captions, links, numbers.

A table's header is its list of column names; a grouped header (a cell over several columns) gives the
columns under it the names 'group: name'.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from html.parser import HTMLParser


@dataclass
class Table:
    caption: str = ""
    header: list = field(default_factory=list)
    rows: list = field(default_factory=list)

    def column(self, name):
        k = self.header.index(name)
        return [r[k] for r in self.rows]


@dataclass
class Page:
    tables: list = field(default_factory=list)
    images: list = field(default_factory=list)      # (src, figcaption)
    links: list = field(default_factory=list)       # href
    ids: list = field(default_factory=list)
    headings: list = field(default_factory=list)    # (tag, text)
    text: str = ""

    def table(self, words):
        """The one table whose caption contains ``words``."""
        found = [t for t in self.tables if words in t.caption]
        assert len(found) == 1, (words, [t.caption for t in self.tables])
        return found[0]


class _Parser(HTMLParser):
    def __init__(self):
        super().__init__()
        self.page = Page()
        self._buf = None
        self._row = None
        self._img = None
        self._text = []
        self._span = (1, 1)
        self._head = None        # header rows of the current <thead>: [[(text, colspan, rowspan)]]

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.page.ids.append(a["id"])
        if tag == "table":
            self.page.tables.append(Table())
        elif tag == "thead":
            self._head = []
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th", "caption", "figcaption", "h1", "h2", "h3"):
            self._buf = []
            self._span = (int(a.get("colspan", 1)), int(a.get("rowspan", 1)))
        elif tag == "img":
            self._img = a["src"]
            self.page.images.append((a["src"], ""))
        elif tag == "a" and "href" in a:
            self.page.links.append(a["href"])

    def handle_endtag(self, tag):
        text = "".join(self._buf).strip() if self._buf is not None else ""
        t = self.page.tables[-1] if self.page.tables else None
        if tag in ("td", "th"):
            self._row.append(text if self._head is None else (text, *self._span))
        elif tag == "tr":
            if self._head is not None:
                self._head.append(self._row)
            elif t.header:
                t.rows.append(self._row)
            else:
                t.header = self._row
        elif tag == "thead":
            t.header = _flat_header(self._head)
            self._head = None
        elif tag == "caption":
            t.caption = text
        elif tag == "figcaption":
            self.page.images[-1] = (self.page.images[-1][0], text)
        elif tag in ("h1", "h2", "h3"):
            self.page.headings.append((tag, text))
        if tag in ("td", "th", "caption", "figcaption", "h1", "h2", "h3"):
            self._buf = None

    def handle_data(self, data):
        self._text.append(data)
        if self._buf is not None:
            self._buf.append(data)

    def close(self):
        super().close()
        self.page.text = "".join(self._text)
        return self.page


def _flat_header(rows):
    """Column names of header rows: a cell spanning n columns in the first row is a group over n cells of the
    second, read as 'group: name' (``redkin.report.html.column_name``); a cell spanning both rows is one column."""
    if not rows:
        return []
    if len(rows) == 1:
        return [text for text, _, _ in rows[0]]
    sub = iter(text for text, _, _ in rows[1])
    out = []
    for text, colspan, rowspan in rows[0]:
        if rowspan == 2:
            out.append(text)
        else:
            out += [f"{text}: {next(sub)}" for _ in range(colspan)]
    return out


def parse_page(html_text) -> Page:
    """The page's tables (caption, header, rows of cell text), images with captions, links, ids, headings, text."""
    p = _Parser()
    p.feed(html_text)
    return p.close()


def floats(text):
    """The numbers in a cell, e.g. '[70.36, 84.57] (span 14.21)' -> [70.36, 84.57, 14.21]."""
    return [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text.replace(",", " ").replace("−", "-"))]
