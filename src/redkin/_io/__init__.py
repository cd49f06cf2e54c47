"""Writing outputs safely: atomic files and whole-run output folders with a manifest."""
from .atomic import MANIFEST, OutputDir, atomic_file, write_text
from .meta import package_version

__all__ = ["atomic_file", "write_text", "OutputDir", "MANIFEST", "package_version"]
