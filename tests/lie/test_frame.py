"""Frame: one vocabulary for the frame a delta is read in, owned by the lie package.

``SE2.apply`` takes a ``Frame`` member or its string; ``se2sim.motion`` re-exports the same
class; the lie package imports nothing above it. Expected poses come from ``@`` (tested
against hand-built matrices in test_se2.py); here only the dispatch is checked, bit for bit.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import se2sim.lie
from se2sim import SE2
from se2sim.lie import Frame
from se2sim.lie.frame import Choice

LIE_DIR = Path(se2sim.lie.__file__).parent
coords = st.floats(-100.0, 100.0)
angles = st.floats(-math.pi, math.pi)


def bits(T: SE2) -> bytes:
    return np.ascontiguousarray(T.params).tobytes()


def test_members_equal_and_hash_like_their_strings() -> None:
    assert [f.value for f in Frame] == ["body", "world", "aligned"]
    for f in Frame:
        assert f == f.value and hash(f) == hash(f.value)
        assert {f.value: 1}[f] == 1
    assert issubclass(Frame, Choice)


def test_motion_reexports_the_same_frame() -> None:
    from se2sim.motion import Frame as MotionFrame
    from se2sim.motion import Target

    assert MotionFrame is Frame
    assert issubclass(Target, Choice)
    assert Target.parse("camera") is Target.CAMERA


def test_lie_imports_nothing_above_it() -> None:
    """Imports point down only: no module of se2sim.lie imports another se2sim package."""
    for path in sorted(LIE_DIR.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            for name in names:
                if name == "se2sim" or name.startswith("se2sim."):
                    assert name.startswith("se2sim.lie"), f"{path.name} imports {name}"


@pytest.mark.parametrize("value", ["body", "world", "aligned"])
def test_parse_returns_the_member_for_a_string_or_a_member(value: str) -> None:
    assert Frame.parse(value) is Frame(value)
    assert Frame.parse(Frame(value)) is Frame(value)
    assert Frame.parse(np.str_(value)) is Frame(value)  # any str that equals the name


def test_parse_names_the_argument_and_lists_the_allowed_values() -> None:
    with pytest.raises(ValueError, match=r"^cmd\.frame must be one of 'body', 'world', "
                                         r"'aligned', got 'up'$"):
        Frame.parse("up", "cmd.frame")
    with pytest.raises(ValueError, match=r"^frame must be one of .* got \[1\]$"):
        Frame.parse([1])  # unhashable: still a ValueError, not a TypeError


@given(coords, coords, angles, coords, coords, angles, st.sampled_from(list(Frame)))
def test_apply_takes_a_member_or_its_string_alike(
    x: float, y: float, th: float, dx: float, dy: float, dth: float, frame: Frame
) -> None:
    T, D = SE2.from_xytheta(x, y, th), SE2.from_xytheta(dx, dy, dth)
    by_member = T.apply(D, frame)
    assert bits(by_member) == bits(T.apply(D, frame.value))
    expected = {Frame.BODY: T @ D, Frame.WORLD: D @ T,
                Frame.ALIGNED: SE2.from_rotation_translation(
                    (D @ SE2.rot(th)).rotation, T.translation + D.translation)}[frame]
    np.testing.assert_array_equal(by_member.params, expected.params)  # exact, ±0 alike


def test_apply_defaults_to_the_body_frame() -> None:
    T, D = SE2.from_xytheta(1.0, 2.0, 0.3), SE2.from_xytheta(0.5, -0.2, 1.1)
    assert bits(T.apply(D)) == bits(T @ D)
    assert bits(T.apply(D)) != bits(T.apply(D, Frame.WORLD))
