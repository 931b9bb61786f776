"""compute.rearrangement: non-affine displacement and contact turnover, on configurations whose
answer is known by construction."""
import numpy as np
import pytest

from liggghts_sinter.compute.rearrangement import contact_turnover, non_affine_displacement

BOX0 = [[0.0, 10.0], [0.0, 10.0], [2.0, 12.0]]


def _points(n=50, seed=1):
    return np.random.default_rng(seed).uniform([0, 0, 2], [10, 10, 12], size=(n, 3))


def test_affine_compression_and_drift_are_not_rearrangement():
    x0 = _points()
    box1 = [[0.0, 10.0], [0.0, 10.0], [3.0, 11.0]]            # z compressed by 20 %, lo moved
    x1 = np.column_stack([x0[:, 0], x0[:, 1], 3.0 + (x0[:, 2] - 2.0) * 0.8]) + [0.3, -0.2, 0.1]   # + a common drift
    x1[:, :2] %= 10.0                                          # wrapped back into the box
    assert np.abs(non_affine_displacement(x0, x1, BOX0, box1)).max() < 1e-12


def test_one_particle_moved_beyond_the_box_deformation():
    x0 = _points()
    x1 = x0.copy()
    x1[7] += [0.5, 0.0, 0.0]
    x1[8] += [0.0, -9.8, 0.0]                                  # 0.2 across the periodic boundary
    x1[8, 1] %= 10.0
    d = non_affine_displacement(x0, x1, BOX0, BOX0)
    mean = (np.array([0.5, 0.0, 0.0]) + [0.0, 0.2, 0.0]) / len(x0)    # the drift the function removes
    assert d[7] == pytest.approx(np.array([0.5, 0.0, 0.0]) - mean, abs=1e-12)
    assert d[8] == pytest.approx(np.array([0.0, 0.2, 0.0]) - mean, abs=1e-12)
    assert np.delete(d, [7, 8], axis=0) == pytest.approx(np.tile(-mean, (len(x0) - 2, 1)), abs=1e-12)


def test_mismatched_positions_are_refused():
    with pytest.raises(ValueError, match="two \\(n, 3\\) arrays"):
        non_affine_displacement(np.zeros((3, 3)), np.zeros((4, 3)), BOX0, BOX0)


def test_contact_turnover_ignores_the_order_of_a_pair():
    t = contact_turnover([(1, 2), (3, 4), (5, 6)], [(2, 1), (6, 5), (7, 8), (9, 1)])
    assert t == (2, 2, 1)
