"""The analysis report: one HTML page of sections (the only layer that knows HTML)."""
from .build import SECTIONS, build_report

__all__ = ["build_report", "SECTIONS"]
