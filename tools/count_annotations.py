"""Count redkin's public functions and how many annotate every parameter and the return.

The public surface is what the documentation site's API pages show (docs/_hooks/site.py): every name of
``__all__`` of ``redkin`` and of each module named by a ``<!-- api: MODULE -->`` line under docs/api/, following
modules named in an ``__all__``. A public function is such a function, or a public method of such a class
(its own ``def``s and those inherited from redkin classes: names without a leading underscore, ``__init__``,
``__call__``, and property getters), each function object counted once. A function is fully annotated when
every parameter but ``self``/``cls`` has an annotation and so does the return (``__init__`` needs no return).

Usage (from a checkout): ``PYTHONPATH=src python tools/count_annotations.py [--list]``; ``--list`` prints the
functions that are not fully annotated.
"""
from __future__ import annotations

import argparse
import importlib
import inspect
import re
import sys
from pathlib import Path
from typing import Any, Callable, Iterator

ROOT = Path(__file__).resolve().parents[1]
API = re.compile(r"^<!-- api: ([\w.]+) -->$", re.M)
DUNDERS = {"__init__", "__call__"}


def api_modules() -> list[str]:
    """The modules the API pages document, and ``redkin`` itself."""
    names = ["redkin"]
    for page in sorted((ROOT / "docs" / "api").glob("*.md")):
        names += [m for m in API.findall(page.read_text(encoding="utf-8")) if m not in names]
    return names


def _own(obj: Any) -> bool:
    return (getattr(obj, "__module__", None) or "").split(".")[0] == "redkin"


def _methods(cls: type) -> Iterator[tuple[str, Callable[..., Any]]]:
    seen: set[str] = set()
    for klass in cls.__mro__:
        if not _own(klass):
            continue
        for name, attr in vars(klass).items():
            if name in seen or (name.startswith("_") and name not in DUNDERS):
                continue
            seen.add(name)
            if isinstance(attr, (staticmethod, classmethod)):
                attr = attr.__func__
            elif isinstance(attr, property):
                attr = attr.fget
            if inspect.isfunction(attr) and _own(attr):
                yield f"{cls.__qualname__}.{name}", attr


def public_functions() -> dict[int, tuple[str, Callable[..., Any]]]:
    """id(function) -> (dotted name, function) of every public function and method, each object once."""
    found: dict[int, tuple[str, Callable[..., Any]]] = {}
    todo, done = api_modules(), set()
    while todo:
        modname = todo.pop(0)
        if modname in done:
            continue
        done.add(modname)
        mod = importlib.import_module(modname)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if inspect.ismodule(obj):
                todo.append(obj.__name__)
            elif inspect.isclass(obj) and _own(obj):
                for qual, fn in _methods(obj):
                    found.setdefault(id(fn), (f"{obj.__module__}.{qual}", fn))
            elif inspect.isfunction(obj) and _own(obj):
                found.setdefault(id(obj), (f"{obj.__module__}.{obj.__qualname__}", obj))
    return found


def fully_annotated(fn: Callable[..., Any]) -> bool:
    """Every parameter (but a method's first) and the return (but ``__init__``'s) carries an annotation."""
    notes = getattr(fn, "__annotations__", {})
    params = list(inspect.signature(fn).parameters)
    if params and params[0] in ("self", "cls"):
        params = params[1:]
    return all(p in notes for p in params) and (fn.__name__ == "__init__" or "return" in notes)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="print the functions that are not fully annotated")
    args = parser.parse_args(argv)
    functions = sorted(public_functions().values(), key=lambda item: item[0])
    missing = [name for name, fn in functions if not fully_annotated(fn)]
    if args.list:
        print("\n".join(missing))
    print(f"{len(functions) - len(missing)} of {len(functions)} public functions are fully annotated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
