"""The public surface stays annotated: every public function the API pages document annotates its parameters and
its return (issue 24), with no exception left (:data:`NOT_YET`).

The count is tools/count_annotations.py's (``PYTHONPATH=src python tools/count_annotations.py --list``); mypy
itself runs in ``make test`` on every module ([tool.mypy] in pyproject.toml).
"""
import importlib.util
from pathlib import Path

_TOOL = Path(__file__).resolve().parents[1] / "tools" / "count_annotations.py"
_spec = importlib.util.spec_from_file_location("count_annotations", _TOOL)
count_annotations = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(count_annotations)

#: Not annotated yet: none (the last 15, the policies' choose and the searches, were annotated: the searches take
#: a redkin.planning.search.SearchProblem protocol, as naming policies.Problem there would be an import cycle).
NOT_YET: set[str] = set()


def test_every_public_function_is_annotated_but_the_listed_ones():
    functions = count_annotations.public_functions().values()
    missing = {name for name, fn in functions if not count_annotations.fully_annotated(fn)}
    assert missing - NOT_YET == set(), f"public functions without full annotations: {sorted(missing - NOT_YET)}"
    assert len(functions) > 400                     # the whole surface was found (512 when written)


def test_the_check_finds_a_missing_annotation():
    def typed(a: int, *, b: str = "") -> float: ...
    def untyped_return(a: int): ...
    def untyped_param(self, a, b: int) -> None: ...
    assert count_annotations.fully_annotated(typed)
    assert not count_annotations.fully_annotated(untyped_return)
    assert not count_annotations.fully_annotated(untyped_param)


def test_the_viewer_is_what_show_says_it_returns():
    """``Arm.show`` / ``Trajectory.show`` are annotated ``-> RunningViewer`` (a protocol: the viewer is a layer
    above): the real Viewer has every member, with the same parameters."""
    import inspect

    import pytest
    pytest.importorskip("viser")
    from redkin._typing import RunningViewer
    from redkin.viz.viewer import Viewer
    members = [m for m in vars(RunningViewer) if not m.startswith("_")]
    assert {"play", "pause", "show_sample", "stop", "wait", "state"} <= set(members)
    for m in members:
        mine, theirs = getattr(RunningViewer, m), getattr(Viewer, m)
        if callable(mine):
            assert list(inspect.signature(mine).parameters) == list(inspect.signature(theirs).parameters), m
        else:
            assert isinstance(theirs, property) == isinstance(mine, property), m
    assert "url" in RunningViewer.__annotations__ and "self.url = " in inspect.getsource(Viewer.__init__)
