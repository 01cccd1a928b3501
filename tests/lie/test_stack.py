"""``stack`` of every group: the parameters of ``G.stack(items, axis)`` are ``np.stack`` of the
items' parameters along that axis (counted in the batch shape), for single elements and
batches of any shape, every legal axis, and values from all over the group (subnormal,
signed-zero and huge translations included). The oracle is numpy's own ``np.stack``."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from se2sim.lie import SE2, SE3, SO2, SO3

GROUPS = {SO2: 2, SE2: 4, SO3: 4, SE3: 7}  # the parameters' length


def random_params(group: type, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    """Parameters ``(*shape, n)`` of valid elements: unit rotation parts, translations of
    any scale, some exactly ±0 or subnormal."""
    n = GROUPS[group]
    rot = 2 if group in (SO2, SE2) else 4
    p = rng.normal(size=(*shape, n)) * 10.0 ** rng.integers(-300, 300, size=(*shape, n))
    q = rng.normal(size=(*shape, rot))
    p[..., :rot] = q / np.linalg.norm(q, axis=-1, keepdims=True)
    if group is SO3 or group is SE3:
        p[..., 0] = np.abs(p[..., 0])
    special = rng.choice([0.0, -0.0, 5e-324, 1e300], size=(*shape, n))
    mask = rng.random((*shape, n)) < 0.1
    mask[..., :rot] = False
    p[mask] = special[mask]
    return p


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(list(GROUPS)), st.lists(st.integers(0, 3), max_size=2).map(tuple),
       st.integers(1, 6), st.data())
def test_stack_is_np_stack_of_the_parameters(group: type, shape: tuple[int, ...], count: int,
                                             data: st.DataObject) -> None:
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    params = [random_params(group, shape, rng) for _ in range(count)]
    items = [group(p) for p in params]
    axis = data.draw(st.integers(-len(shape) - 1, len(shape)))
    out = group.stack(items, axis=axis)
    # the axis counts in the batch shape: the parameters' last axis stays last
    p_axis = axis if axis >= 0 else axis - 1
    want = np.stack([item.params for item in items], axis=p_axis)
    assert out.shape == np.moveaxis(want, -1, 0).shape[1:]
    np.testing.assert_array_equal(out.params, want, strict=True)
    # signed zeros survive
    assert (np.signbit(out.params) == np.signbit(want)).all()


@pytest.mark.parametrize("group", list(GROUPS))
def test_stack_of_many_singles(group: type) -> None:
    """1000 single elements (what a recording stacks per flush): the parameters in order."""
    rng = np.random.default_rng(7)
    params = random_params(group, (1000,), rng)
    items = [group(p) for p in params]
    np.testing.assert_array_equal(group.stack(items).params,
                                  np.stack([T.params for T in items]), strict=True)
    np.testing.assert_array_equal(group.stack(items, axis=-1).params,
                                  np.stack([T.params for T in items]), strict=True)


SHAPES = [(), (1,), (2,), (0,), (1, 1), (2, 1), (1, 2), (0, 2)]


@pytest.mark.parametrize("group", list(GROUPS))
def test_stack_refuses_every_pair_of_different_shapes_naming_both(group: type) -> None:
    """stack leaves the shape check to numpy and compares shapes only when numpy refuses:
    every pair of different shapes (a single and a one-element batch, transposed batches,
    empty ones), at either end, along the first and the last axis, is the one named error."""
    for first in SHAPES:
        for second in SHAPES:
            if first == second:
                continue
            for axis in (0, -1):
                items = [group.identity(first), group.identity(first), group.identity(second)]
                with pytest.raises(ValueError, match=(
                        rf"must have one shape: \w+\[0\] has shape {re.escape(str(first))}, "
                        rf"\w+\[2\] has {re.escape(str(second))}")):
                    group.stack(items, axis=axis)


@pytest.mark.parametrize("group", list(GROUPS))
def test_two_shapes_are_named_before_an_axis_only_one_of_them_allows(group: type) -> None:
    """(Red team: an axis in range for the later items but not the first was blamed on the
    axis.) Items of two shapes are the mistake named, whatever the axis."""
    items = [group.identity(), group.identity((2, 3)), group.identity((2, 3))]
    for axis in (2, -3, 0):
        with pytest.raises(ValueError, match=r"must have one shape: \w+\[0\] has shape \(\), "
                                             r"\w+\[1\] has \(2, 3\)"):
            group.stack(items, axis=axis)
    with pytest.raises(ValueError, match=r"axis must be in \[-3, 2\].*got 3"):
        group.stack(items[1:], axis=3)


@pytest.mark.parametrize("group", list(GROUPS))
def test_a_0d_array_is_not_a_sequence(group: type) -> None:
    holder = np.empty((), dtype=object)
    holder[()] = group.identity()
    with pytest.raises(TypeError, match=rf"must be a sequence of {group.__name__}, got a 0-d "
                                        "array"):
        group.stack(holder)
