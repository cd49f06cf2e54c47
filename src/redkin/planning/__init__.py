"""Planning (paper §4): Cartesian paths, how eps is chosen along them (policies), track, Trajectory."""
from . import paths
from .paths import Path
from .policies import POLICIES, best_eps, margins
from .trajectory import Trajectory
from .tracking import track

__all__ = ["paths", "Path", "POLICIES", "best_eps", "margins", "Trajectory", "track"]
