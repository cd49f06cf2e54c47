"""HTML helpers of the report: tables of formatted cells and figures saved beside the page."""
from __future__ import annotations

import html
from pathlib import Path

from ..viz.canvas import save_figure

__all__ = ["html_table", "figure_html", "image_html", "NOWRAP"]

#: Cells of at most this many characters (numbers, branch labels, short ranges) never wrap.
NOWRAP = 16


def _cell(tag, text):
    text = str(text)
    style = ' style="white-space:nowrap"' if len(text) <= NOWRAP else ""
    return f"<{tag}{style}>{html.escape(text)}</{tag}>"


def html_table(header, rows, caption=None) -> str:
    """An HTML table of already formatted cells (escaped here); every row must have one cell per header.

    >>> t = html_table(["a (m)"], [["<1"]])
    >>> t[t.index("<tbody>"):]
    '<tbody><tr><td style="white-space:nowrap">&lt;1</td></tr></tbody></table>'
    """
    header = list(header)
    rows = [list(r) for r in rows]
    for i, r in enumerate(rows):
        if len(r) != len(header):
            raise ValueError(f"row {i} has {len(r)} cells, the header {len(header)}")
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    head = "".join(_cell("th", h) for h in header)
    body = "".join("<tr>" + "".join(_cell("td", c) for c in r) + "</tr>" for r in rows)
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def figure_html(fig, out: Path, name: str, caption: str = "") -> str:
    """Save a Matplotlib figure as ``out/name`` and return an HTML ``<figure>`` for it."""
    if not name or Path(name).name != name:
        raise ValueError(f"name must be a plain file name inside out, got {name!r}")
    save_figure(fig, Path(out) / name)
    return image_html(name, caption)


def image_html(name: str, caption: str = "") -> str:
    """An HTML ``<figure>`` showing the image file ``name`` (already written beside the page).

    >>> image_html("a.gif", "x < y")
    '<figure><img src="a.gif" alt="x &lt; y"><figcaption>x &lt; y</figcaption></figure>'
    """
    cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
    return f'<figure><img src="{html.escape(name)}" alt="{html.escape(caption or name)}">{cap}</figure>'
