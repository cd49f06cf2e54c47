"""Branch-free elementary functions that a compiler can vectorise (SIMD).

The IK kernel spends most of its time in atan2, sin and cos. The C
library's versions are scalar calls, which stop LLVM from vectorising the
kernel's loop. These are Cephes' double-precision rational/polynomial
approximations (S. L. Moshier, Cephes Math Library: ``atan.c``, ``sin.c``),
written with selects instead of branches. Accuracy: a few ulp (tests check
them against NumPy to 4e-16 absolute on their ranges).

Each function is plain Python on floats, compiled with Numba as a plain function:
LLVM inlines it into the kernels' loops, which still vectorise (``inline="always"``,
Numba's own inlining, typed it again at every call site: seconds of compile time each).
"""
from __future__ import annotations

import math

from .._numeric.angles import TAU_PARTS
from . import NUMBA

PI = math.pi
PIO2 = math.pi / 2
PIO4 = math.pi / 4
TAU = 2 * math.pi
INV_TAU = 1.0 / TAU
INV_PIO2 = 2.0 / math.pi
TAU_LO = 2.4492935982947064e-16           # 2 pi - float(2 pi)
TC1, TC2, TC3 = TAU_PARTS                  # 2 pi in three parts: k TC1, k TC2 exact for |k| < 2^18
MOREBITS = 6.123233995736765886130e-17   # pi/2 - float(pi/2)

# atan(x) = x + x z P(z)/Q(z), z = x^2, |x| <= 0.66 (Cephes atan.c)
P0, P1, P2, P3, P4 = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
                      -1.228866684490136173410e2, -6.485021904942025371773e1)
Q0, Q1, Q2, Q3, Q4 = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
                      4.853903996359136964868e2, 1.945506571482613964425e2)
# sin, cos on [-pi/4, pi/4] (Cephes sin.c)
S0, S1, S2, S3, S4, S5 = (1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6,
                          -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1)
C0, C1, C2, C3, C4, C5 = (-1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7,
                          2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2)
# pi/2 in three parts for the Cody-Waite reduction
DP1, DP2, DP3 = 2 * 7.85398125648498535156e-1, 2 * 3.77489470793079817668e-8, 2 * 2.69515142907905952645e-15


def atan_ratio(lo, hi):
    """atan(lo / hi) for 0 <= lo <= hi, hi > 0 (Cephes, two of its three ranges; one division)."""
    big = lo > 0.66 * hi
    x = ((lo - hi) if big else lo) / ((lo + hi) if big else hi)
    z = x * x
    p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4
    q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4
    w = x * (z * p / q) + x
    return (PIO4 + (w + 0.5 * MOREBITS)) if big else w


def atan2(y, x):
    """atan2(y, x) in [-pi, pi]; 0 for (0, 0). The sign of a zero y is ignored."""
    ax = abs(x)
    ay = abs(y)
    scale = 2.0 ** 600 if max(ax, ay) < 2.0 ** -500 else 1.0   # lift subnormal inputs: atan2 is scale-free
    hi = max(ax, ay) * scale
    lo = min(ax, ay) * scale
    t = atan_ratio(lo, hi if hi > 0.0 else 1.0)
    t = (PIO2 - t) if ay > ax else t
    t = (PI - t) if x < 0.0 else t
    return -t if y < 0.0 else t


def acos(c):
    """arccos(c) for -1 <= c <= 1, as atan2(sqrt((1-c)(1+c)), c)."""
    return atan2(math.sqrt((1.0 - c) * (1.0 + c)), c)


def wrap(a):
    """a wrapped to (-pi, pi], for |a| <= WRAP_FAST_BOUND (2^20 rad); larger |a| must be reduced first.

    Cody-Waite with 2 pi in three parts (redkin._numeric.angles): ``a - k TC1`` and
    ``k TC2`` are exact, so the absolute error is about one ulp of pi. The callers
    (redkin.kinematics) reduce inputs beyond the bound exactly before the kernel.
    """
    k = math.ceil((a - PI) * INV_TAU)
    w = ((a - k * TC1) - k * TC2) - k * TC3
    w = w + TAU if w <= -PI else w
    return min(w, PI)


def cos_sin(a):
    """(cos a, sin a) for |a| <= WRAP_FAST_BOUND; a is first wrapped to (-pi, pi]."""
    return cos_sin_wrapped(wrap(a))


def cos_sin_wrapped(w):
    """(cos w, sin w) for w in [-pi, pi]."""
    k = math.floor(w * INV_PIO2 + 0.5)      # -2..2
    r = ((w - k * DP1) - k * DP2) - k * DP3  # |r| <= pi/4
    z = r * r
    s = r + r * (z * (((((S0 * z + S1) * z + S2) * z + S3) * z + S4) * z + S5))
    c = 1.0 - 0.5 * z + z * z * (((((C0 * z + C1) * z + C2) * z + C3) * z + C4) * z + C5)
    m = k - 4.0 * math.floor(k * 0.25)      # quadrant 0..3
    cs = c if m == 0.0 else (-s if m == 1.0 else (-c if m == 2.0 else s))
    sn = s if m == 0.0 else (c if m == 1.0 else (-s if m == 2.0 else -c))
    return cs, sn


if NUMBA is not None:
    _jit = NUMBA.njit(cache=True, error_model="numpy", forceinline=False)
    atan_ratio, atan2, acos, wrap, cos_sin_wrapped = (_jit(f) for f in (atan_ratio, atan2, acos, wrap, cos_sin_wrapped))
    cos_sin = _jit(cos_sin)
