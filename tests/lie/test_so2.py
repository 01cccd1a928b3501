"""SO(2): group axioms, exp/log, batches and the hard angles, against hand-built matrices.

Every expected value is computed here with numpy's cos/sin and matrix products, never by
se2sim. Tolerances: 1e-15 is a few ulp at magnitude 1 (the size of every rotation entry);
batch vs loop allows a few ulp because numpy's vectorised cos/sin and ``math``'s may differ
in the last bit.
"""

from __future__ import annotations

import math

import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from se2sim import SO2

PI = math.pi
EPS_ROT = 1e-15  # a few ulp of a rotation-matrix entry (|entry| <= 1)

# The hard places: zero, tiny, and either side of the cut at ±π.
HARD_ANGLES = [0.0, 1e-12, -1e-12, 1e-9, -1e-9, PI - 1e-9, -PI + 1e-9, PI, -PI]
HARD_PRINCIPAL = [a for a in HARD_ANGLES if a != -PI]  # log∘exp only on (-π, π]

angles = st.one_of(
    st.floats(-PI, PI),
    st.floats(-100.0, 100.0),
    st.sampled_from(HARD_ANGLES),
)
principal_angles = st.one_of(
    st.floats(-PI, PI, exclude_min=True),
    st.sampled_from(HARD_PRINCIPAL),
)
points = hnp.arrays(
    np.float64,
    hnp.array_shapes(min_dims=1, max_dims=2, min_side=1, max_side=5).map(lambda s: (*s, 2)),
    elements=st.floats(-100.0, 100.0),
)
angle_batches = hnp.arrays(np.float64, st.integers(1, 6), elements=st.floats(-10.0, 10.0))


def rot2(a: float) -> np.ndarray:
    """The textbook rotation matrix, built by hand."""
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def assert_mat(actual: np.ndarray, expected: np.ndarray, atol: float = EPS_ROT) -> None:
    np.testing.assert_allclose(actual, expected, rtol=0.0, atol=atol)


# -- identity, construction, accessors -------------------------------------------------------


def test_identity_is_the_identity_matrix() -> None:
    R = SO2.identity()
    assert R.shape == ()
    assert R.angle == 0.0
    np.testing.assert_array_equal(R.as_matrix(), np.eye(2))


def test_identity_batch_shape() -> None:
    R = SO2.identity(shape=(4,))
    assert R.shape == (4,)
    np.testing.assert_array_equal(R.as_matrix(), np.broadcast_to(np.eye(2), (4, 2, 2)))


@given(angles)
def test_from_angle_matches_hand_built_matrix(a: float) -> None:
    assert_mat(SO2.from_angle(a).as_matrix(), rot2(a))


@given(angles)
def test_angle_is_in_half_open_interval_and_represents_the_input(a: float) -> None:
    out = SO2.from_angle(a).angle
    assert -PI < out <= PI
    assert abs(math.cos(out) - math.cos(a)) <= EPS_ROT
    assert abs(math.sin(out) - math.sin(a)) <= EPS_ROT


def test_minus_pi_comes_back_as_plus_pi() -> None:
    assert SO2.from_angle(-PI).angle == PI
    batch = SO2.from_angle(np.array([-PI, PI, 0.0]))
    np.testing.assert_array_equal(batch.angle, [PI, PI, 0.0])
    # A rotation matrix by π built with -0.0 in the sine slot must still give +π.
    M = np.array([[-1.0, 0.0], [-0.0, -1.0]])
    assert SO2.from_matrix(M).angle == PI


# -- group axioms ----------------------------------------------------------------------------


@given(angles, angles)
def test_compose_matches_matrix_product(a: float, b: float) -> None:
    assert_mat((SO2.from_angle(a) @ SO2.from_angle(b)).as_matrix(), rot2(a) @ rot2(b))


@given(angles)
def test_identity_is_neutral(a: float) -> None:
    R = SO2.from_angle(a)
    assert_mat((R @ SO2.identity()).as_matrix(), rot2(a))
    assert_mat((SO2.identity() @ R).as_matrix(), rot2(a))


@given(angles)
def test_inverse(a: float) -> None:
    R = SO2.from_angle(a)
    assert_mat((R @ R.inverse()).as_matrix(), np.eye(2))
    assert_mat((R.inverse() @ R).as_matrix(), np.eye(2))
    assert_mat(R.inverse().as_matrix(), np.linalg.inv(rot2(a)))


@given(angles, angles, angles)
def test_associativity(a: float, b: float, c: float) -> None:
    A, B, C = SO2.from_angle(a), SO2.from_angle(b), SO2.from_angle(c)
    assert_mat(((A @ B) @ C).as_matrix(), (A @ (B @ C)).as_matrix())
    assert_mat(((A @ B) @ C).as_matrix(), rot2(a) @ rot2(b) @ rot2(c))


@given(angles, points)
def test_rotating_points_matches_matrix_product(a: float, p: np.ndarray) -> None:
    out = SO2.from_angle(a) @ p
    assert out.shape == p.shape
    expected = p @ rot2(a).T  # row vectors: (R p)ᵀ = pᵀ Rᵀ
    np.testing.assert_allclose(out, expected, rtol=0.0, atol=1e-13)  # |p| <= 141: 1e-13 ~ 3 ulp


def test_rotating_a_single_point_returns_a_single_point() -> None:
    out = SO2.from_angle(PI / 2) @ np.array([1.0, 0.0])
    assert out.shape == (2,)
    np.testing.assert_allclose(out, [0.0, 1.0], rtol=0.0, atol=EPS_ROT)


# -- exp / log -------------------------------------------------------------------------------


@given(angles)
def test_exp_matches_hand_built_matrix(w: float) -> None:
    assert_mat(SO2.exp(w).as_matrix(), rot2(w))


@given(principal_angles)
def test_log_of_exp_returns_the_angle(w: float) -> None:
    out = SO2.exp(w).log()
    assert abs(out - w) <= 1e-15 * abs(w), (out, w)


@given(angles)
def test_exp_of_log_returns_the_rotation(a: float) -> None:
    R = SO2.from_angle(a)
    assert_mat(SO2.exp(R.log()).as_matrix(), R.as_matrix())


@pytest.mark.parametrize("w", HARD_PRINCIPAL)
def test_log_exp_round_trip_at_hard_angles(w: float) -> None:
    # Relative accuracy: a tiny angle must come back to full precision, not just absolutely.
    out = SO2.exp(w).log()
    assert abs(out - w) <= 1e-15 * abs(w), (out, w)
    assert_mat(SO2.exp(w).as_matrix(), rot2(w))


def test_log_at_minus_pi_is_plus_pi() -> None:
    assert SO2.exp(-PI).log() == PI


# -- batches ---------------------------------------------------------------------------------


def batch_close(a: np.ndarray, b: np.ndarray) -> None:
    # numpy's vectorised cos/sin may differ from math's by an ulp or two.
    np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-14)


@given(angle_batches, angle_batches)
def test_batch_compose_equals_loop(a: np.ndarray, b: np.ndarray) -> None:
    n = min(len(a), len(b))
    a, b = a[:n], b[:n]
    out = SO2.from_angle(a) @ SO2.from_angle(b)
    assert out.shape == (n,)
    loop = [
        (SO2.from_angle(float(a[i])) @ SO2.from_angle(float(b[i]))).as_matrix() for i in range(n)
    ]
    batch_close(out.as_matrix(), np.array(loop))


@given(angle_batches)
def test_batch_inverse_exp_log_equal_loop(a: np.ndarray) -> None:
    R = SO2.from_angle(a)
    batch_close(
        R.inverse().as_matrix(),
        np.array([SO2.from_angle(float(x)).inverse().as_matrix() for x in a]),
    )
    batch_close(SO2.exp(a).as_matrix(), np.array([SO2.exp(float(x)).as_matrix() for x in a]))
    batch_close(R.log(), np.array([SO2.from_angle(float(x)).log() for x in a]))


@given(angle_batches, st.floats(-100, 100), st.floats(-100, 100))
def test_batch_rotate_points_equals_loop(a: np.ndarray, px: float, py: float) -> None:
    p = np.array([px, py])
    out = SO2.from_angle(a) @ p  # a batch of rotations acting on one point broadcasts
    assert out.shape == (len(a), 2)
    expected = np.array([rot2(x) @ p for x in a])
    np.testing.assert_allclose(out, expected, rtol=0.0, atol=1e-13)


def test_broadcasting_3x1_with_4() -> None:
    a = np.linspace(-3.0, 3.0, 3)[:, None]
    b = np.linspace(-1.0, 2.0, 4)
    out = SO2.from_angle(a) @ SO2.from_angle(b)
    assert out.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            assert_mat(out[i, j].as_matrix(), rot2(a[i, 0]) @ rot2(b[j]))


def test_indexing_len_iteration_stack() -> None:
    a = np.array([0.1, -0.2, 3.0])
    R = SO2.from_angle(a)
    assert R.shape == (3,)
    assert len(R) == 3
    assert R[1].shape == ()
    assert R[1].angle == pytest.approx(-0.2, abs=1e-16)
    assert R[1:].shape == (2,)
    items = list(R)
    assert len(items) == 3
    for item, x in zip(items, a, strict=True):
        assert_mat(item.as_matrix(), rot2(x))
    S = SO2.stack(items)
    assert S.shape == (3,)
    assert_mat(S.as_matrix(), R.as_matrix())


def test_single_has_no_len_and_cannot_be_indexed() -> None:
    R = SO2.from_angle(0.3)
    with pytest.raises(TypeError):
        len(R)
    with pytest.raises(TypeError):
        R[0]


def test_stack_of_nothing_is_an_error() -> None:
    with pytest.raises(ValueError, match="empty"):
        SO2.stack([])


# -- matrices, repr, immutability, normalisation ---------------------------------------------


@given(angles)
def test_as_matrix_from_matrix_round_trip(a: float) -> None:
    M = rot2(a)
    R = SO2.from_matrix(M)
    assert_mat(R.as_matrix(), M)
    assert_mat(SO2.from_matrix(R.as_matrix()).as_matrix(), M)


def test_from_matrix_projects_a_slightly_off_rotation() -> None:
    M = rot2(0.7) + np.array([[3e-10, -2e-10], [1e-10, 2e-10]])  # within atol = 1e-9
    R = SO2.from_matrix(M).as_matrix()
    assert_mat(R.T @ R, np.eye(2))
    assert abs(np.linalg.det(R) - 1.0) <= EPS_ROT
    assert_mat(R, rot2(0.7), atol=1e-9)


def test_repr_is_readable() -> None:
    r = repr(SO2.from_angle(0.25))
    assert "angle=" in r and "0.25" in r
    rb = repr(SO2.from_angle(np.array([0.25, 0.5])))
    assert "shape=(2,)" in rb and "angle=" in rb


def test_batch_is_immutable() -> None:
    a = np.array([0.1, 0.2, 0.3])
    R = SO2.from_angle(a)
    before = R.as_matrix().copy()
    a[0] = 2.0  # the caller's array is not aliased
    R.as_matrix()[0, 0, 0] = 42.0  # as_matrix hands out a fresh array
    R.angle[0] = 42.0  # so does angle
    with pytest.raises(ValueError):
        R.params[0, 0] = 42.0  # the stored parameters are read-only
    np.testing.assert_array_equal(R.as_matrix(), before)


def test_operations_return_new_objects() -> None:
    R = SO2.from_angle(0.4)
    R2 = R @ SO2.from_angle(0.1)
    assert R2 is not R
    assert R.angle == pytest.approx(0.4, abs=1e-16)


def test_normalized_fixes_a_drifted_rotation() -> None:
    drift = 1.0 + 5e-10  # accepted by the constructor (norm error <= 1e-9)
    R = SO2([math.cos(0.7) * drift, math.sin(0.7) * drift])
    M = R.as_matrix()
    assert abs(np.linalg.det(M) - 1.0) > 1e-10  # really drifted
    N = R.normalized().as_matrix()
    assert_mat(N.T @ N, np.eye(2))
    assert_mat(N, rot2(0.7))


def test_allclose() -> None:
    R = SO2.from_angle(1.0)
    assert R.allclose(SO2.from_angle(1.0 + 1e-12))
    assert not R.allclose(SO2.from_angle(1.0 + 1e-6))
    assert R.allclose(SO2.from_angle(1.0 + 1e-6), atol=1e-5)
