"""Scene files: round trips, and bad files refused with an error naming the field."""
import json

import numpy as np
import pytest

from redkin import Box, Capsule, Plane, Scene, Sphere
from redkin.obstacles import Linear, Waypoints


def test_round_trip(tmp_path):
    s = Scene([Sphere((0.25, 0.10, 0.55), 0.06, motion=Linear((0, 0.1, 0))),
               Capsule((0.4, -0.2, 0.0), (0.4, -0.2, 0.5), 0.03),
               Box((0.0, 0.5, 0.2), (0.1, 0.1, 0.2), rotation=[[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
               Plane((0, 0, 1), 0.0),
               Sphere((0, 0, 1), 0.1, motion=Waypoints((0, 1, 2), ((0, 0, 0), (0, 0.1, 0), (0, 0.1, 0.1))))])
    f = tmp_path / "scene.json"
    s.to_json(f)
    assert Scene.from_json(f) == s
    assert Scene.from_json(str(f)) == s and hash(Scene.from_json(f)) == hash(s)


def test_equal_by_value_and_immutable():
    a, b = Sphere([0, 0, 1], 0.1), Sphere(np.array([0.0, 0.0, 1.0]), 0.1)
    assert a == b and hash(a) == hash(b)
    with pytest.raises(AttributeError):
        a.radius = 0.2


@pytest.mark.parametrize("doc, field", [
    ({"obstacles": [{"type": "cone", "center": [0, 0, 0]}]}, "obstacles[0].type"),
    ({"obstacles": [{"center": [0, 0, 0], "radius": 1}]}, "obstacles[0].type"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": -0.1}]}, "obstacles[0].radius"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0], "radius": 0.1}]}, "obstacles[0].center"),
    ({"obstacles": [{"type": "sphere", "radius": 0.1}]}, "obstacles[0].center is missing"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.1},
                    {"type": "capsule", "p0": [0, 0, 0], "p1": [0, 0, 1], "radius": -1}]}, "obstacles[1].radius"),
    ({"obstacles": [{"type": "box", "center": [0, 0, 0], "half_extents": [1, -1, 1]}]}, "obstacles[0].half_extents"),
    ({"obstacles": [{"type": "box", "center": [0, 0, 0], "half_extents": [1, 1, 1],
                     "rotation": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]}]}, "obstacles[0].rotation"),
    ({"obstacles": [{"type": "plane", "normal": [0, 0, 0]}]}, "obstacles[0].normal"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.1, "colour": "red"}]}, "obstacles[0].colour"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": "0.1"}]}, "obstacles[0].radius"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.1, "motion": {"type": "spin"}}]},
     "obstacles[0].motion.type"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": 0.1,
                     "motion": {"type": "waypoints", "times": [1, 0], "offsets": [[0, 0, 0], [0, 0, 1]]}}]},
     "obstacles[0].motion"),
    ({"shapes": []}, "obstacles is missing"),
])
def test_bad_files_name_the_field(tmp_path, doc, field):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(doc))
    with pytest.raises(ValueError) as err:
        Scene.from_json(f)
    assert field in str(err.value) and str(f) in str(err.value)


def test_nan_and_broken_json(tmp_path):
    f = tmp_path / "nan.json"
    f.write_text('{"obstacles": [{"type": "sphere", "center": [0, NaN, 0], "radius": 0.1}]}')
    with pytest.raises(ValueError, match=r"obstacles\[0\]\.center\[1\] must be finite"):
        Scene.from_json(f)
    f.write_text('{"obstacles": [')
    with pytest.raises(ValueError, match="not JSON"):
        Scene.from_json(f)
    with pytest.raises(ValueError, match="cannot read"):
        Scene.from_json(tmp_path / "missing.json")
    with pytest.raises(TypeError, match="obstacles\\[0\\]"):
        Scene([0.5])
