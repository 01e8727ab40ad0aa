"""The one rule that fails a grasp before simulating it (the physics test and the human synthesis share it)."""

import numpy as np

from cedex.sim.penetration import too_deep


def test_deeper_than_the_limit_is_skipped_and_the_limit_itself_is_not():
    pen = np.array([0.0, 0.005, 0.01, 0.0100001, 0.5])
    assert too_deep(pen, 0.01).tolist() == [False, False, False, True, True]


def test_no_limit_skips_nothing():
    assert too_deep(np.array([0.0, 1.0]), None).tolist() == [False, False]
    assert too_deep(np.zeros(0), 0.01).shape == (0,)
