"""HTML helpers of the report: tables of formatted cells and figures saved beside the page."""
from __future__ import annotations

import html
from pathlib import Path

from ..viz.arm import save_figure

__all__ = ["html_table", "figure_html"]


def html_table(header, rows, caption=None) -> str:
    """An HTML table of already formatted cells (escaped here)."""
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def figure_html(fig, out: Path, name: str, caption: str = "") -> str:
    """Save a Matplotlib figure as ``out/name`` and return an HTML ``<figure>`` for it."""
    save_figure(fig, Path(out) / name)
    cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
    return f'<figure><img src="{html.escape(name)}" alt="{html.escape(caption or name)}">{cap}</figure>'
