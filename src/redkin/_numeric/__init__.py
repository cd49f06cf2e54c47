"""Numerical primitives shared by every layer: angles, cyclic interval sets, input checks (one copy each)."""
from .angles import TAU, angdiff, wrap
from .checks import as_float, as_joints, as_points, positive
from .intervals import FULL_CIRCLE, clip_range, merge_arcs, merge_runs, project, runs

__all__ = ["TAU", "wrap", "angdiff", "as_float", "as_joints", "as_points", "positive", "FULL_CIRCLE",
           "clip_range", "merge_arcs", "merge_runs", "project", "runs"]
