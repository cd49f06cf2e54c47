"""What the viewer draws is where the arm is (issue 20): the column stands on the yaw axis up to the shoulder's
height, the offset a, d joins it to the shoulder, the links join the joints.

The drawn segments are read back from the scene nodes the viewer sends (a capsule mesh's length and a node's
position and quaternion, not :func:`redkin.viz.shapes.arm_segments`) and compared with the chain written out
independently: the D-H product of tests/offset_arms.py with the translation (a, d, l1) split into the column
Trans(0, 0, l1) and the offset Trans(a, d, 0), and for the SO-100 the URDF's own link frames by yourdfpy.
"""
import logging
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import redkin
from offset_arms import ARM_IDS, ARMS, hom, ref_points, rot
from redkin.models import ArmModel
from redkin.viz import explorer as X
from redkin.viz.viewer import Viewer

pytest.importorskip("viser")
SO100 = Path(__file__).resolve().parents[1] / "models/data/real/so100.urdf"


def drawn(h):
    """The segment (2, 3) (m) a capsule node covers: its mesh along +z from 0 to its length, placed by the node."""
    v = np.asarray(h.vertices, dtype=float)
    r = float(np.hypot(v[:, 0], v[:, 1]).max())
    length = float(v[:, 2].max() - v[:, 2].min()) - 2 * r
    R = Rotation.from_quat(np.roll(np.asarray(h.wxyz, dtype=float), -1)).as_matrix()      # (w, x, y, z)
    a = np.asarray(h.position, dtype=float)
    return np.array([a, a + R @ np.array([0.0, 0.0, length])])


def drawn_bodies(v):
    return [drawn(h) for h in v._column] + [drawn(h) for h in v._links]


def column_top(arm, q):
    """O': the yaw axis at the shoulder's height, T @ Rz(q1) @ Trans(0, 0, l1)."""
    T = hom() if arm.base_transform is None else arm.base_transform
    return (T @ hom(rot("z", q[0])) @ hom(t=(0.0, 0.0, arm.base_height)))[:3, 3]


def expected(arm, q):
    """The bodies from the D-H product: column O-O', the offset O'-A if a or d is not zero, the links."""
    P, _ = ref_points(arm, q)
    offset = [P[1]] if np.hypot(arm.radial_offset, arm.lateral_offset) > 0 else []
    ends = [P[0], column_top(arm, q)] + offset + list(P[2:])          # no offset: O' is A
    return np.stack([ends[:-1], ends[1:]], axis=1)


@pytest.mark.parametrize("name", ["paper"] + ARM_IDS)
def test_drawn_bodies_are_the_chain(name):
    arm = ArmModel(0.30, (0.30, 0.30, 0.20), limits=ARMS["d, T, limits"].limits) if name == "paper" else ARMS[name]
    rng = np.random.default_rng(3)
    with Viewer(arm, port=0) as v:
        for q in rng.uniform(arm.limits[:, 0], arm.limits[:, 1], (4, 4)):
            v.set_state(X.initial_state(arm, q))
            got, want = np.array(drawn_bodies(v)), expected(arm, q)
            assert got.shape == want.shape
            assert np.abs(got - want).max() < 2e-6                       # float32 on the wire
            assert np.abs(got[0, 1] - got[0, 0] - arm.base_height * _axis(arm)).max() < 2e-6   # upright


def _axis(arm):
    return np.array([0.0, 0.0, 1.0]) if arm.base_transform is None else arm.base_transform[:3, 2]


def test_so100_drawn_as_its_urdf():
    """The SO-100 (shoulder 30.6 mm behind the yaw axis): the links end at the URDF's link frames (yourdfpy),
    the column runs up the URDF's yaw axis to the shoulder's height, the offset from there to the shoulder."""
    import warnings
    import yourdfpy
    logging.getLogger("yourdfpy").setLevel(logging.CRITICAL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                                  # its placeholder inertials
        arm = redkin.from_urdf(SO100, tip="jaw", lock={"wrist_roll": 0.0, "gripper": 0.0})
    robot = yourdfpy.URDF.load(str(SO100), load_meshes=False, build_collision_scene_graph=False)
    q = np.array([1.2, 1.2, 1.6, -6.2])
    robot.update_cfg({k: float(v[0]) for k, v in arm.to_robot(q[None], locked=True).items()
                      if k in robot.actuated_joint_names})
    F = [robot.get_transform(f, robot.base_link) for f in ("shoulder", "upper_arm", "lower_arm", "wrist", "jaw")]
    z = F[0][:3, :3] @ np.array([0.0, 1.0, 0.0])                          # shoulder_pan's <axis xyz="0 1 0"/>
    A = F[1][:3, 3]
    top = F[0][:3, 3] + np.dot(A - F[0][:3, 3], z) * z                   # the yaw axis level with the shoulder
    with Viewer(arm, q, port=0) as v:
        col, off, *links = drawn_bodies(v)
    assert np.abs(col[1] - top).max() < 1e-5 and np.abs(np.cross(col[1] - col[0], z)).max() < 1e-5
    assert np.abs(off - [top, A]).max() < 1e-5
    assert np.linalg.norm(off[1] - off[0]) == pytest.approx(0.0306, abs=1e-5)
    for k, seg in enumerate(links):
        assert np.abs(seg - [F[k + 1][:3, 3], F[k + 2][:3, 3]]).max() < 1e-5
