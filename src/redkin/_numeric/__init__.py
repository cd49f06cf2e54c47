"""Numerical primitives shared by every layer: angles, cyclic interval sets, input checks (one copy each)."""
from .angles import TAU, WRAP_FAST_BOUND, angdiff, wrap, wrap_float
from .checks import InputTypeError, as_float, as_joints, as_points, as_real, positive
from .intervals import FULL_CIRCLE, clip_range, merge_arcs, merge_runs, project, runs

__all__ = ["TAU", "WRAP_FAST_BOUND", "wrap", "wrap_float", "angdiff", "InputTypeError", "as_real", "as_float",
           "as_joints", "as_points", "positive", "FULL_CIRCLE", "clip_range", "merge_arcs", "merge_runs", "project",
           "runs"]
