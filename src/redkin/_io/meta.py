"""What a run records about itself: the installed redkin version (for manifests and the report)."""
from __future__ import annotations

import importlib.metadata

__all__ = ["package_version"]


def package_version() -> str:
    """The installed redkin version, e.g. ``'0.1.0'``; ``'unknown'`` when run from a bare source tree."""
    try:
        return importlib.metadata.version("redkin")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - run from a source tree
        return "unknown"
