"""Figures only: Matplotlib ``Figure`` objects on the Agg canvas (no HTML, no pyplot or global state).

:mod:`~redkin.viz.canvas` (new figures, saving), :mod:`~redkin.viz.arm` (the arm in 3-D),
:mod:`~redkin.viz.redundancy` (Figs. 5, 11-13, maps; cm and degrees), :mod:`~redkin.viz.trajectory`
(Figs. 7-10, policy comparison, animation; cm, s and degrees). Every figure draws lengths in cm and
angles in degrees, the paper's units.

The interactive viewer (``redkin view``, docs/viewer.md): :mod:`~redkin.viz.explorer` (its state
logic, one state type for every n), :mod:`~redkin.viz.tracks` (the sliders' feasible tracks and best values),
:mod:`~redkin.viz.shapes` (capsules), :mod:`~redkin.viz.widgets` (the panel's SVG), all
without viser, and :mod:`~redkin.viz.viewer` (the viser app; imported only when used).
"""
