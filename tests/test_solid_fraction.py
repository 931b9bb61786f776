"""The solid fraction (union of spheres in a periodic box) against volumes computed here by hand:
sphere and lens volumes, inclusion-exclusion where only neighbours overlap."""
import math

import numpy as np
import pytest

from liggghts_sinter.compute.solid_fraction import DEFAULT_POINTS, box_lengths, union_volume_fraction


def sphere(r):
    return 4.0 / 3.0 * math.pi * r ** 3


def lens(r1, r2, d):
    """Volume of the intersection of two spheres at centre distance d (|r1 - r2| < d < r1 + r2)."""
    assert abs(r1 - r2) < d < r1 + r2
    return math.pi * (r1 + r2 - d) ** 2 * (d * d + 2 * d * (r1 + r2) - 3 * (r1 - r2) ** 2) / (12 * d)


def check(positions, radii, box, exact_fraction, **kw):
    est = union_volume_fraction(positions, radii, box, **kw)
    # the error bar must be small enough for the comparison to be able to fail
    assert est.stderr < 2e-3
    assert abs(est.fraction - exact_fraction) < 4 * est.stderr, (est, exact_fraction)
    return est


def test_lens_formula_limits():
    # independent check of the helper: touching spheres share nothing, a small sphere inside a
    # big one's surface limit gives the small sphere's volume
    assert lens(1.0, 1.0, 2.0 - 1e-12) == pytest.approx(0.0, abs=1e-9)
    assert lens(2.0, 0.5, 1.5 + 1e-9) == pytest.approx(sphere(0.5), rel=1e-6)


def test_one_sphere():
    check([[5.0, 5.0, 5.0]], [2.0], [10.0, 10.0, 10.0], sphere(2.0) / 1000.0)


def test_two_overlapping_spheres():
    r1, r2, d = 2.0, 1.5, 2.5
    exact = (sphere(r1) + sphere(r2) - lens(r1, r2, d)) / 8.0 ** 3
    check([[3.0, 4.0, 4.0], [3.0 + d, 4.0, 4.0]], [r1, r2], [8.0, 8.0, 8.0], exact)


def test_three_in_a_row_only_neighbours_overlap():
    r, a = 1.5, 2.5                     # 2r > a (neighbours overlap), 2r < 2a (ends do not)
    exact = (3 * sphere(r) - 2 * lens(r, r, a)) / (10.0 * 6.0 * 6.0)
    check([[2.5, 3.0, 3.0], [5.0, 3.0, 3.0], [7.5, 3.0, 3.0]], [r] * 3, [10.0, 6.0, 6.0], exact)


def test_four_in_a_square_edges_overlap_diagonals_do_not():
    r, a = 1.5, 2.5                     # diagonal a*sqrt(2) = 3.54 > 2r: no triple intersections
    pos = [[3.0, 3.0, 4.0], [3.0 + a, 3.0, 4.0], [3.0 + a, 3.0 + a, 4.0], [3.0, 3.0 + a, 4.0]]
    exact = (4 * sphere(r) - 4 * lens(r, r, a)) / (8.5 * 8.5 * 8.0)
    check(pos, [r] * 4, [8.5, 8.5, 8.0], exact)


def test_four_in_a_row_of_different_radii():
    r = [1.0, 1.4, 0.8, 1.2]
    x = [2.0, 4.0, 5.8, 7.4]            # neighbours overlap, the next-but-one do not
    for i in range(2):
        assert x[i + 2] - x[i] > r[i] + r[i + 2]
    exact = sum(sphere(q) for q in r) - sum(lens(r[i], r[i + 1], x[i + 1] - x[i]) for i in range(3))
    check([[xi, 3.0, 3.0] for xi in x], r, [10.0, 6.0, 6.0], exact / 360.0)


def test_periodic_boundary_same_union_as_unwrapped():
    L = np.array([6.0, 7.0, 8.0])
    r1, r2, d = 1.5, 1.2, 2.0
    exact = (sphere(r1) + sphere(r2) - lens(r1, r2, d)) / L.prod()
    # the pair straddles the x boundary and the first sphere also the y and z boundaries
    pos = np.array([[0.5, 0.3, 7.9], [0.5 - d, 0.3, 7.9]])
    est = check(pos, [r1, r2], L, exact)
    # same union wherever the box starts, and with centres given outside the box (unwrapped)
    lo = np.array([-2.0, 1.0, 3.0])
    moved = check(pos + lo + L * np.array([1, -2, 0]), [r1, r2], np.column_stack([lo, lo + L]), exact)
    assert abs(moved.fraction - est.fraction) < 5 * est.stderr


def test_simple_cubic_lattice_nearest_neighbour_overlap():
    a, r, n = 1.0, 0.6, 3               # a/2 < r < a/sqrt(2): only the 6 nearest neighbours overlap
    g = (np.arange(n) + 0.5) * a
    pos = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    # each sphere loses half of each of its 6 lenses; no point lies in three spheres
    exact = len(pos) * (sphere(r) - 6 * lens(r, r, a) / 2) / (n * a) ** 3
    est = check(pos, np.full(len(pos), r), [n * a] * 3, exact)
    # Eq. (15)'s sum of volumes is far outside the error bar: the estimate does see the overlaps
    assert len(pos) * sphere(r) / (n * a) ** 3 - est.fraction > 50 * est.stderr


def test_deterministic_for_a_seed_and_error_bar():
    pos, r, box = [[2.0, 2.0, 2.0]], [1.5], [5.0, 5.0, 5.0]
    a = union_volume_fraction(pos, r, box, seed=3)
    assert a == union_volume_fraction(pos, r, box, seed=3)
    assert a != union_volume_fraction(pos, r, box, seed=4)
    assert a.n_points == DEFAULT_POINTS
    assert a.stderr == pytest.approx(math.sqrt(a.fraction * (1 - a.fraction) / a.n_points))
    empty = union_volume_fraction(np.zeros((0, 3)), np.zeros(0), box)
    assert empty.fraction == 0.0 and empty.stderr == 0.0


def test_reader_box_dict():
    box = {"xlo": 1.0, "xhi": 5.0, "ylo": 0.0, "yhi": 4.0, "zlo": -1.0, "zhi": 3.0, "xy": 0.0, "xz": 0.0,
           "yz": 0.0, "triclinic": False, "boundary": ("pp", "pp", "pp")}
    lo, L = box_lengths(box)
    assert lo.tolist() == [1.0, 0.0, -1.0] and L.tolist() == [4.0, 4.0, 4.0]
    check([[3.0, 2.0, 1.0]], [1.5], box, sphere(1.5) / 64.0)


@pytest.mark.parametrize("pos, r, box, msg", [
    ([[1.0, 1.0, np.nan]], [0.5], [4, 4, 4], "finite"),
    ([[1.0, 1.0, 1.0]], [np.inf], [4, 4, 4], "finite"),
    ([[1.0, 1.0, 1.0]], [-0.1], [4, 4, 4], "negative"),
    ([[1.0, 1.0, 1.0]], [0.5], [4, 0, 4], "positive"),
    ([[1.0, 1.0, 1.0]], [0.5], [4, -4, 4], "positive"),
    ([[1.0, 1.0, 1.0]], [0.5], [4, np.nan, 4], "finite"),
    ([[1.0, 1.0, 1.0]], [2.5], [4, 4, 4], "half"),
    ([[1.0, 1.0]], [0.5], [4, 4, 4], "shape"),
    ([[1.0, 1.0, 1.0]], [0.5, 0.5], [4, 4, 4], "shape"),
    ([[1.0, 1.0, 1.0]], [0.5], [4, 4], "shape"),
    ([[1.0, 1.0, 1.0]], [0.5], {"xlo": 0, "xhi": 4, "ylo": 0, "yhi": 4, "zlo": 0, "zhi": 4, "xy": 1.0,
                                "xz": 0, "yz": 0, "triclinic": True}, "triclinic"),
])
def test_bad_input(pos, r, box, msg):
    with pytest.raises(ValueError, match=msg):
        union_volume_fraction(pos, r, box)


def test_bad_point_count():
    with pytest.raises(ValueError, match="n_points"):
        union_volume_fraction([[1.0, 1.0, 1.0]], [0.5], [4, 4, 4], n_points=0)
