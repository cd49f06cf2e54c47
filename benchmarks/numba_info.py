"""Print one line about the machine and the compiled paths the benchmarks run on."""
import os
import platform

import numpy as np

from redkin._backend import ik as _kernels

try:
    import numba
    nb = f"numba {numba.__version__}, {numba.config.NUMBA_NUM_THREADS} threads"
except ImportError:
    nb = "numba absent (NumPy fallback)"
print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
      f"NumPy {np.__version__}, {nb}, IK kernel: {'Numba' if _kernels.ik_serial else 'NumPy'}")
