"""Fixtures of the CLI tests."""
from __future__ import annotations

import pytest

#: Frames of the GIF that ``redkin track --out`` writes, in these tests (the command's own 40 frames of 3-D
#: Matplotlib took three quarters of a track test's time). The CLI tests check that the command writes and
#: lists the file; the animation itself (frames, atomic write) is tested in tests/cli/test_outputs.py.
GIF_FRAMES = 3


@pytest.fixture(autouse=True)
def _short_track_animation(monkeypatch):
    """``redkin track``'s animation, in process, with :data:`GIF_FRAMES` frames."""
    from redkin.viz import trajectory

    animate = trajectory.animate

    def short(tr, file, frames=40, **kw):
        return animate(tr, file, frames=min(frames, GIF_FRAMES), **kw)

    monkeypatch.setattr(trajectory, "animate", short)
