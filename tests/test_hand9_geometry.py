"""hand9's fingertips against the thesis's closed-form direct geometric model (seed 000)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

# Seed 000 eq 1.29 and SPEC: lengths [m].
D2, D3, D4 = 0.057, 0.039, 0.027
R5, D6, D7, D8 = 0.021, 0.052, 0.036, 0.025
D10, D11, D12 = 0.032, 0.039, 0.044
X1, X2 = 0.062, 0.011
A = np.sqrt(2) / 2
S, C = np.sin, np.cos


def thesis_fingertips(q):
    """Eqs 1.24, 1.26 and the corrected 2.30 (SPEC errata 1-2), written independently of the model."""
    q1, q2, q3, q5, q6, q7, q9, q10, q11 = q
    middle = [0.0, -S(q1) * D2 - S(q1 + q2) * D3 - S(q1 + q2 + q3) * D4,
              C(q1) * D2 + C(q1 + q2) * D3 + C(q1 + q2 + q3) * D4]
    index = [R5, -S(q5) * D6 - S(q5 + q6) * D7 - S(q5 + q6 + q7) * D8,
             C(q5) * D6 + C(q5 + q6) * D7 + C(q5 + q6 + q7) * D8]
    rho = D10 + D11 * C(q10) + D12 * C(q10 + q11)
    u = D11 * S(q10) + D12 * S(q10 + q11)
    thumb = [A * (u + rho * C(q9)) - X2, -rho * S(q9), A * (rho * C(q9) - u) - X1]
    return {"middle_tip": middle, "index_tip": index, "thumb_tip": thumb}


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
        q9, q10, q11 = q[6:]
        px_printed = (A * D12 * S(-q11 + q10) + A / 2 * D12 * C(q11 + q9 + q10) + A / 2 * D12 * C(-q11 + q9 - q10)
                      + A * D11 * S(q10) + A / 2 * D11 * C(q9 - q10) + A / 2 * D11 * C(q9 + q10) + A * C(q9) * D10)
        tip = hand9.frame_pose(q, "thumb_tip")[:3, 3]
        bad += not np.isclose(px_printed - X2, tip[0], atol=1e-9)
    assert bad > 40
