"""The public surface stays annotated: every public function the API pages document annotates its parameters and
its return, but the few listed here (their bodies are not checked by mypy yet: issue 24).

The count is tools/count_annotations.py's (``PYTHONPATH=src python tools/count_annotations.py --list``); mypy
itself runs in ``make test`` on every module ([tool.mypy] in pyproject.toml).
"""
import importlib.util
from pathlib import Path

_TOOL = Path(__file__).resolve().parents[1] / "tools" / "count_annotations.py"
_spec = importlib.util.spec_from_file_location("count_annotations", _TOOL)
count_annotations = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(count_annotations)

#: Not annotated yet: the policies' choose (their bodies read FeasibleSets or PhiSets through the FeasibleSet
#: protocol: mypy needs changes there; issue 24), the obstacle policies' small methods, and the searches that
#: take a policies.Problem (naming it would be an import cycle, tests/test_cycles.py).
NOT_YET = {
    "redkin.planning.avoidance.Clearance.bind", "redkin.planning.avoidance.Clearance.choose",
    "redkin.planning.avoidance.Clearance.refuse", "redkin.planning.avoidance.Clearance.scene",
    "redkin.planning.avoidance.Repulsive.choose", "redkin.planning.avoidance.Repulsive.work",
    "redkin.planning.policies.Constant.choose", "redkin.planning.policies.CoupledPolicy.choose",
    "redkin.planning.policies.CoupledPolicy.inside_margin", "redkin.planning.policies.MidRange.choose",
    "redkin.planning.policies.RandomPerSample.choose",
    "redkin.planning.search.constant", "redkin.planning.search.maximize", "redkin.planning.search.mid_range",
    "redkin.planning.search.random_per_sample",
}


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
