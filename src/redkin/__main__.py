"""python -m redkin: the command line."""
from .cli import entry

entry()
