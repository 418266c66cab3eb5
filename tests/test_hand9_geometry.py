"""hand9's fingertips against the thesis's closed-form direct geometric model (seed 000)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from limbsim.reproduce.hand9_equations import LENGTHS, thumb_eq_1_28_printed
from limbsim.reproduce.hand9_equations import fingertips as thesis_fingertips

A = np.sqrt(2) / 2
S, C = np.sin, np.cos
D2, D3, D4 = LENGTHS["D2"], LENGTHS["D3"], LENGTHS["D4"]
X1, X2 = LENGTHS["x1"], LENGTHS["x2"]


def test_fingertips_equal_thesis_equations_at_1000_configurations(hand9):
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(1000):
        q = rng.uniform(-np.pi, np.pi, 9)  # beyond the limits too: the geometry is global
        for frame, expected in thesis_fingertips(q).items():
            worst = max(worst, np.abs(hand9.frame_pose(q, frame)[:3, 3] - expected).max())
    assert worst < 1e-12


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-np.pi, np.pi), min_size=9, max_size=9))
def test_fingertips_property(hand9, q):
    for frame, expected in thesis_fingertips(np.array(q)).items():
        np.testing.assert_allclose(hand9.frame_pose(q, frame)[:3, 3], expected, atol=1e-12)


def test_world_frame_is_the_thesis_one(hand9):
    """Middle/index flexion axes along world x, phalanges along world z at zero (seed 000 §1.5)."""
    q = hand9.q_zero
    for joint in ("middle_mcp", "middle_pip", "index_mcp", "index_dip"):
        np.testing.assert_allclose(hand9.frame_pose(q, joint)[:3, 2], [1, 0, 0], atol=1e-15)
    tip = hand9.frame_pose(q, "middle_tip")[:3, 3]
    np.testing.assert_allclose(tip, [0, 0, D2 + D3 + D4], atol=1e-15)


def test_printed_thumb_matrix_is_not_a_rotation():
    """Erratum 1: seed 000 eq 1.15 prints rows 1 and 3 of 0''T9 identical, so it is singular."""
    for q9 in np.linspace(-1.5, 1.5, 7):
        printed = np.array([
            [A, A * S(q9), A * C(q9)],
            [0, C(q9), -S(q9)],
            [A, A * S(q9), A * C(q9)],
        ])
        assert abs(np.linalg.det(printed)) < 1e-12
        corrected = np.array([[C(np.pi / 4), 0, S(np.pi / 4)], [0, 1, 0], [-S(np.pi / 4), 0, C(np.pi / 4)]]) @ \
            np.array([[1, 0, 0], [0, C(q9), -S(q9)], [0, S(q9), C(q9)]])
        assert np.isclose(np.linalg.det(corrected), 1.0)
        assert np.isclose(corrected[2, 0], -A)  # row 3 starts with −√2/2


def test_printed_thumb_equation_has_wrong_signs(hand9):
    """Erratum 2: eq 1.28's P_x (sin(q10 − q11), and P_z = P_x) disagrees with the chain; eq 2.30 corrected agrees."""
    rng = np.random.default_rng(3)
    bad = 0
    for _ in range(50):
        q = rng.uniform(-1.5, 1.5, 9)
        printed = thumb_eq_1_28_printed(*q[6:])
        tip = hand9.frame_pose(q, "thumb_tip")[:3, 3]
        bad += not np.isclose(printed[0] - X2, tip[0], atol=1e-9)
    assert bad > 40
