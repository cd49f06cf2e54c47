"""Run every benchmark (``make bench``): each benchmarks/bench_*.py module's main(), in name order."""
from __future__ import annotations

import importlib
import os
import sys
import time
from pathlib import Path

here = Path(__file__).resolve().parent
sys.path.insert(0, str(here))


def main():
    import numba_info  # noqa: F401  (prints the machine line)
    for f in sorted(here.glob("bench_*.py")):
        print(f"\n===== {f.stem} =====", flush=True)
        t0 = time.perf_counter()
        importlib.import_module(f.stem).main([])
        print(f"({f.stem}: {time.perf_counter() - t0:.1f} s)", flush=True)


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    main()
