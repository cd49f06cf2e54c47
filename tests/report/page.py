"""Reading the report page in tests: tables (caption, header, cells), images with captions, links, numbers."""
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

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.page.ids.append(a["id"])
        if tag == "table":
            self.page.tables.append(Table())
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th", "caption", "figcaption", "h1", "h2", "h3"):
            self._buf = []
        elif tag == "img":
            self._img = a["src"]
            self.page.images.append((a["src"], ""))
        elif tag == "a" and "href" in a:
            self.page.links.append(a["href"])

    def handle_endtag(self, tag):
        text = "".join(self._buf).strip() if self._buf is not None else ""
        t = self.page.tables[-1] if self.page.tables else None
        if tag in ("td", "th"):
            self._row.append(text)
        elif tag == "tr":
            if t.header:
                t.rows.append(self._row)
            else:
                t.header = self._row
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


def parse_page(html_text) -> Page:
    """The page's tables (caption, header, rows of cell text), images with captions, links, ids, headings, text."""
    p = _Parser()
    p.feed(html_text)
    return p.close()


def floats(text):
    """The numbers in a cell, e.g. '[70.36, 84.57] (span 14.21)' -> [70.36, 84.57, 14.21]."""
    return [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text.replace(",", " ").replace("−", "-"))]
