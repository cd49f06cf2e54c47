"""New figures on the Agg canvas, and saving them: no pyplot, no global Matplotlib state."""
from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["figure", "save_figure"]


def figure(size, **kw) -> Figure:
    """A new :class:`~matplotlib.figure.Figure` of ``size`` (inches) attached to its own Agg canvas.

    >>> figure((4, 3)).canvas.__class__.__name__
    'FigureCanvasAgg'
    """
    fig = Figure(figsize=size, **kw)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, path, dpi=110):
    """Save ``fig`` to ``path`` (format by its suffix: .png, .pdf, .svg, ...); returns the path."""
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return path
