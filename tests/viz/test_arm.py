"""redkin.viz.arm: the arm drawn in 3-D (paper Fig. 3), lengths in cm."""
import numpy as np
import pytest

import redkin
from redkin.viz.arm import arm_figure_3d, draw_arm_3d
from redkin.viz.canvas import figure

Q = np.array([0.6, 0.9, -1.2, -0.4])


def test_the_arm_line_goes_through_the_joint_points_in_cm(arm):
    q = Q.copy()
    fig = arm_figure_3d(arm, q)
    np.testing.assert_array_equal(q, Q)                                   # input not modified
    (ax,) = fig.axes
    x, y, z = ax.lines[0].get_data_3d()
    np.testing.assert_allclose(np.stack([x, y, z], -1), 100 * arm.joint_positions(Q), atol=1e-12)
    labels = {t.get_text().strip(): t.get_position() for t in ax.texts}
    assert sorted(labels) == ["A", "B", "C", "D", "O"]
    np.testing.assert_allclose(labels["D"], 100 * arm.position(Q)[:2])


def test_axes_state_cm_and_the_title_the_angles_in_degrees(arm):
    (ax,) = arm_figure_3d(arm, Q).axes
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (cm)", "y (cm)", "z (cm)")
    assert ax.get_title() == "q = (34.4, 51.6, -68.8, -22.9) deg"


def test_reach_circle_at_shoulder_height(arm):
    (ax,) = arm_figure_3d(arm, Q).axes
    x, y, z = ax.lines[1].get_data_3d()
    np.testing.assert_allclose(np.hypot(x, y), 100 * arm.reach)
    np.testing.assert_allclose(z, 100 * arm.base_height)
    assert len(arm_figure_3d(arm, Q, reach_circle=False).axes[0].lines) == 1


def test_axes_are_equal_and_hold_the_arm(lwa):
    (ax,) = arm_figure_3d(lwa, [0, 0, 0, 0]).axes
    spans = [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim())]
    assert spans[0] == pytest.approx(spans[1])
    assert ax.get_xlim()[1] >= 100 * lwa.reach


def test_draw_arm_3d_on_a_given_axes(arm):
    ax = figure((3, 3)).add_subplot(projection="3d")
    assert draw_arm_3d(arm, Q, ax, labels=False) is ax
    assert len(ax.lines) == 1 and not ax.texts


def test_bad_q_is_a_value_error(arm):
    with pytest.raises(ValueError):
        arm_figure_3d(arm, [0.1, 0.2, 0.3])
    with pytest.raises(ValueError):
        arm_figure_3d(redkin.powercube(), [0, np.nan, 0, 0])
