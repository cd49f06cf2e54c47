"""The layer rules that import-linter cannot see: no module uses another module's private names.

(import-linter itself runs in ``make test``: the import direction and the forbidden libraries.)
A name with a leading underscore is private to its module. Importing it from another module
(``from .ranges import _candidates``), or reaching it through a module alias
(``K._consts``), couples the two modules' insides. The packages ``_numeric``, ``_backend``
and ``_io`` are private to redkin, not to a module: their public names are for every layer.
"""
import ast
from pathlib import Path

import pytest

import redkin

SRC = Path(redkin.__file__).parent
MODULES = sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def _private(name):
    return name.startswith("_") and not name.startswith("__")


def violations(code):
    """Every use of another module's private name in the source ``code``."""
    tree = ast.parse(code)
    aliases, bad = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("redkin")):
            for a in node.names:
                if _private(a.name) and a.name not in ("_numeric", "_backend", "_io"):
                    bad.append(f"from {'.' * node.level}{node.module or ''} import {a.name}")
                aliases.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            aliases.update(a.asname or a.name for a in node.names if a.name.startswith("redkin"))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                and _private(node.attr)):
            bad.append(f"{node.value.id}.{node.attr} (line {node.lineno})")
    return bad


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_private_names_of_other_modules(path):
    assert not violations(path.read_text(encoding="utf-8"))


def test_the_rule_flags_both_forms_and_allows_the_private_packages():
    code = ("from .ranges import _candidates, redundant_range\nfrom . import ik as K\nx = K._consts + K.SMALL\n"
            "from .._numeric import runs\nfrom .. import _backend\nself._cache = None\n")
    assert violations(code) == ["from .ranges import _candidates", "K._consts (line 3)"]
