"""Figures only: Matplotlib ``Figure`` objects on the Agg canvas (no HTML, no pyplot or global state).

:mod:`~redkin.viz.canvas` (new figures, saving), :mod:`~redkin.viz.arm` (the arm in 3-D),
:mod:`~redkin.viz.redundancy` (Figs. 5, 11-13, maps; cm and degrees), :mod:`~redkin.viz.trajectory`
(Figs. 7-10, policy comparison, animation; cm, s and degrees). Every figure draws lengths in cm and
angles in degrees, the paper's units.
"""
