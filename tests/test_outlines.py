"""Outlines: boxes, circles, the field-of-view wedge, against hand-computed points."""

from __future__ import annotations

import math

import numpy as np

from se2sim import SE2
from se2sim.outlines import box_outline, circle_outline, fov_wedge, obstacle_outline
from se2sim.world import Obstacle


def test_box_outline_is_closed_and_turned_with_its_pose() -> None:
    box = box_outline(SE2.from_xytheta(1.0, 0.0, math.pi / 2), (0.4, 0.2))
    # the local corner (−0.2, −0.1) turned by 90° is (0.1, −0.2), then shifted by (1, 0)
    np.testing.assert_allclose(box[0], [1.1, -0.2], atol=1e-12)
    np.testing.assert_allclose(box[0], box[-1])
    assert box.shape == (5, 2)


def test_circle_outline_lies_on_the_circle() -> None:
    circle = circle_outline(SE2.trans(0.5, 0.5), 0.2, n=16)
    assert circle.shape == (17, 2)
    np.testing.assert_allclose(np.hypot(*(circle - 0.5).T), 0.2, atol=1e-12)


def test_obstacle_outline_uses_the_configured_pose_by_default() -> None:
    ob = Obstacle("box", 1.0, 2.0, math.pi, size=(0.2, 0.4))
    np.testing.assert_allclose(obstacle_outline(ob)[0], [1.1, 2.2], atol=1e-12)
    np.testing.assert_allclose(obstacle_outline(ob, SE2.identity())[0], [-0.1, -0.2])


def test_fov_wedge_spans_the_field_of_view() -> None:
    wedge = fov_wedge(math.pi / 2, 2.0, SE2.from_xytheta(1.0, 1.0, math.pi / 2), n=3)
    # apex at the camera, arc from −45° to +45° about the camera's +x (= world +y)
    np.testing.assert_allclose(wedge[0], [1.0, 1.0])
    np.testing.assert_allclose(wedge[-1], [1.0, 1.0])
    np.testing.assert_allclose(wedge[1], [1.0 + math.sqrt(2), 1.0 + math.sqrt(2)], atol=1e-12)
    np.testing.assert_allclose(wedge[2], [1.0, 3.0], atol=1e-12)
