"""arm15 (seed 002): the shipped description against the thesis's tables and against anatomy.

Every expected number here is copied from seed 002 (Casamachín 2009) — Tables 1.4, 2.3–2.16,
3.2–3.3 — or is a plain anatomical requirement (the arm hangs down, the index is beside the
middle finger, the thumb is opposed); none is an output of limbsim. The decisions these tests
pin down are recorded in ``arm15.toml`` and ``docs/errata.md`` (section "arm15 (seed 002)").
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import limbsim
from limbsim.models.kk import kk_transform

# Seed 002 Table 2.13 [m] (γ15 in degrees) and Table 1.4's α [deg], by frame name.
TABLE_2_13 = {
    "shoulder_abduction": {"d": 0.00918}, "elbow_flexion": {"d": 0.26003},
    "forearm_pronation": {"r": 0.218357}, "wrist_deviation": {"d": 0.0328},
    "middle_mcp": {"d": 0.10533}, "middle_pip": {"d": 0.028}, "middle_dip": {"d": 0.017},
    "middle_tip": {"d": 0.021}, "index_pip": {"d": 0.028}, "index_dip": {"d": 0.017},
    "index_tip": {"d": 0.021}, "thumb_mcp": {"d": 0.024}, "thumb_ip": {"d": 0.017},
    "thumb_tip": {"d": 0.021},
}
TABLE_1_4_ALPHA = {
    "shoulder_flexion": 90, "shoulder_abduction": 90, "elbow_flexion": -90, "forearm_pronation": -90,
    "wrist_flexion": 90, "wrist_deviation": 90, "middle_mcp": -90, "middle_pip": 0, "middle_dip": 0,
    "index_pip": 0, "index_dip": 0, "thumb_mcp": 90, "thumb_ip": 0,
}
JOINTS = [
    "shoulder_flexion", "shoulder_abduction", "elbow_flexion", "forearm_pronation", "wrist_flexion",
    "wrist_deviation", "middle_mcp", "middle_pip", "middle_dip", "index_mcp", "index_pip", "index_dip",
    "thumb_cmc", "thumb_mcp", "thumb_ip",
]
# Table 2.14 (Table 1.3 for the thumb's MCP and IP) [deg], flexion / abduction / adduction of
# the thumb positive as arm15.toml states; the thumb CMC's upper limit is widened (erratum 4).
TABLE_2_14 = {
    "shoulder_flexion": (-45, 180), "shoulder_abduction": (-30, 180), "elbow_flexion": (0, 130),
    "forearm_pronation": (-90, 90), "wrist_flexion": (-90, 90), "wrist_deviation": (-45, 45),
    "middle_mcp": (-15, 90), "middle_pip": (0, 90), "middle_dip": (0, 80),
    "index_mcp": (-15, 90), "index_pip": (0, 90), "index_dip": (0, 80),
    "thumb_cmc": (-50, 50), "thumb_mcp": (-70, 70), "thumb_ip": (-90, 90),
}
# Table 2.16, column Ia [1e-7 kg·m²]: hombro, brazo, antebrazo-flexión, -pronación,
# muñeca-flexión, palma, falange inferior, media, superior (×2), falange inferior pulgar,
# then the thumb's media and superior (the same pieces 8 and 9).
TABLE_2_16_IA = [5.7, 5.7, 2.7, 2.2, 0.09, 0.09, 0.002, 2e-4, 0.00007, 0.002, 2e-4, 0.00007,
                 0.002, 2e-4, 0.00007]
# Tables 2.3–2.12 masses [kg], pieces 1–6, then piece 7, 8, 9 (middle, index), 10, 8, 9 (thumb).
PIECE_MASSES = [0.20335, 2.13766, 0.96928, 0.01976, 0.01411, 0.09451,
                0.0029311, 0.0010895, 0.0012991, 0.0029311, 0.0010895, 0.0012991,
                0.0033619, 0.0010895, 0.0012991]
TABLE_2_15_TOTAL_MASS = 3.507604
# Tables 3.2 and 3.3 set-points [rad], in joint order (the index takes "medio-índice").
SET_POINTS = [1.2, 0.74, 1.2, 1.2, 0.74, 0.087] + [1.2] * 9


@pytest.fixture(scope="module")
def arm():
    return limbsim.load("arm15")


@pytest.fixture(scope="module")
def zero(arm):
    return arm.frame_poses(arm.q_zero)


def frames(arm):
    return {f.name: f for f in arm.description.frames}


def unit(v):
    return v / np.linalg.norm(v)


def angle_deg(u, v):
    return math.degrees(math.acos(np.clip(unit(u) @ unit(v), -1.0, 1.0)))


# --- the description -------------------------------------------------------------------

def test_loads_with_the_named_joints_and_tree(arm):
    assert arm.n == 15
    assert arm.joint_names == JOINTS
    assert {"middle_tip", "index_tip", "thumb_tip", "thumb_base"} <= set(arm.frame_names)
    f = frames(arm)
    # The palm (carried by the wrist-deviation frame) is the antecedent of all three fingers.
    assert f["middle_mcp"].antecedent == f["index_mcp"].antecedent == "wrist_deviation"
    assert f["thumb_base"].antecedent == "wrist_deviation" and f["thumb_cmc"].antecedent == "thumb_base"
    for a, b in [("middle_pip", "middle_mcp"), ("middle_dip", "middle_pip"), ("middle_tip", "middle_dip"),
                 ("index_pip", "index_mcp"), ("index_dip", "index_pip"), ("index_tip", "index_dip"),
                 ("thumb_mcp", "thumb_cmc"), ("thumb_ip", "thumb_mcp"), ("thumb_tip", "thumb_ip")]:
        assert f[a].antecedent == b


def test_geometric_parameters_are_table_2_13_and_table_1_4(arm):
    f = frames(arm)
    for name, params in TABLE_2_13.items():
        for key, value in params.items():
            assert getattr(f[name], key) == pytest.approx(value, abs=1e-12), (name, key)
    for name, alpha in TABLE_1_4_ALPHA.items():
        assert math.degrees(f[name].alpha) == pytest.approx(alpha, abs=1e-9), name
    # Decided rows (erratum 2): the index shares the middle finger's palm row plus r11 sideways,
    # the thumb base is b15 back from the knuckle line and γ15 turns the thumb.
    assert (f["index_mcp"].d, f["index_mcp"].r) == pytest.approx((0.10533, 0.018))
    assert f["thumb_base"].d == pytest.approx(0.10533 - 0.080)
    assert math.degrees(f["thumb_cmc"].theta) == pytest.approx(45)


def test_every_link_inertia_is_physical(arm):
    """Independent of the loader's validation: SPD tensor and the triangle inequality."""
    for f in arm.description.frames:
        if f.mass == 0:
            continue
        moments = np.linalg.eigvalsh(f.inertia_matrix())
        assert moments.min() > 0, f.name
        assert moments[0] + moments[1] >= moments[2] * (1 - 1e-12), f.name


def test_limits_rotors_and_friction_are_the_tables(arm):
    lower, upper = np.degrees(arm.q_min), np.degrees(arm.q_max)
    for j, name in enumerate(JOINTS):
        lo, hi = TABLE_2_14[name]
        if name == "thumb_cmc":
            hi = 70  # erratum 4: widened to admit Table 3.3's 1.2 rad
        assert (lower[j], upper[j]) == pytest.approx((lo, hi)), name
    np.testing.assert_allclose(arm.rotor_inertia, np.array(TABLE_2_16_IA) * 1e-7, rtol=1e-12)
    assert not arm.viscous.any() and not arm.coulomb.any()


def test_thesis_set_points_are_within_the_limits(arm):
    """Tables 3.2–3.3: every set-point admissible; the thumb CMC's only with the widening."""
    goal = np.array(SET_POINTS)
    assert np.all(goal >= arm.q_min) and np.all(goal <= arm.q_max)
    cmc = arm.joint_index("thumb_cmc")
    assert goal[cmc] > math.radians(TABLE_2_14["thumb_cmc"][1])


def test_masses_are_the_piece_tables_and_near_table_2_15(arm):
    """The model carries the printed pieces; Table 2.15's composite is 52.5 g (1.5 %) heavier.

    The composites include mass no piece table lists (pieces 4–10: 0.185765 kg against 0.14477
    summed from Tables 2.6–2.12; palm 6–10: 0.122196 against 0.110901, about the two extra fingers
    of §1.5), so the tolerance is 2 % and the model must be the lighter one.
    """
    masses = [f.mass for f in arm.description.frames if f.is_joint]
    np.testing.assert_allclose(masses, PIECE_MASSES, rtol=1e-12)
    total = sum(inertia.mass for inertia in arm.model.inertias)
    assert total == pytest.approx(sum(PIECE_MASSES), rel=1e-12)
    assert 0.98 * TABLE_2_15_TOTAL_MASS < total < TABLE_2_15_TOTAL_MASS


def subtree_centroid_distance(arm, poses, joint):
    """Distance [m] from a joint's axis to the CoM of everything it moves, at the given poses."""
    f = frames(arm)
    def below(name):
        while name != "base":
            if name == joint:
                return True
            name = f[name].antecedent
        return False
    mass, moment = 0.0, np.zeros(3)
    for name, frame in f.items():
        if frame.mass > 0 and below(name):
            T = poses[name]
            mass += frame.mass
            moment += frame.mass * (T[:3, :3] @ np.asarray(frame.com) + T[:3, 3])
    T = poses[joint]
    v = moment / mass - T[:3, 3]
    return float(np.linalg.norm(v - T[:3, 2] * (T[:3, 2] @ v)))


@pytest.mark.parametrize("joint, table_mm, rel", [
    # Table 2.15, "distancia del eje del accionador al centroide" (hypotenuse of the two printed
    # components). The arm joints' composites carry the 11–53 g the model lacks, all in the hand,
    # so the model's centroid is up to 10 % nearer the axis; the thumb's CoM reading (piece 10's
    # |CoM| along the phalanx) gives 4 %; the long fingers reproduce the composites from which
    # pieces 7 and 8's CoM were derived (arithmetic check).
    ("shoulder_flexion", math.hypot(0.74, 205.45), 0.10),
    ("shoulder_abduction", math.hypot(0.05, 209.49), 0.10),
    ("elbow_flexion", math.hypot(1.81, 151.66), 0.10),
    ("wrist_flexion", math.hypot(0.02, 93.48), 0.10),
    ("wrist_deviation", math.hypot(1.23, 69.92), 0.10),
    ("thumb_cmc", math.hypot(16.49, 16.51), 0.05),
    ("middle_mcp", 28.71, 0.001),
    ("middle_pip", 18.16, 0.001),
    ("middle_dip", 9.67, 0.001),
])
def test_composite_centroids_match_table_2_15(arm, zero, joint, table_mm, rel):
    model_mm = 1e3 * subtree_centroid_distance(arm, zero, joint)
    assert model_mm == pytest.approx(table_mm, rel=rel)


# --- anatomy at q = 0 ----------------------------------------------------------------------

def test_arm_hangs_down_in_the_anatomical_position(arm, zero):
    p = {k: T[:3, 3] for k, T in zero.items()}
    np.testing.assert_allclose(p["shoulder_flexion"], 0, atol=1e-15)  # the shoulder is the origin
    upper = p["elbow_flexion"] - p["shoulder_abduction"]
    fore = p["wrist_flexion"] - p["elbow_flexion"]
    hand = p["middle_tip"] - p["wrist_flexion"]
    assert np.linalg.norm(upper) == pytest.approx(0.26003, abs=1e-12)    # d3
    assert np.linalg.norm(fore) == pytest.approx(0.218357, abs=1e-12)    # r4
    for segment in (upper, fore, hand):
        np.testing.assert_allclose(unit(segment), [0, 0, -1], atol=1e-12)  # straight, down
    # The hand from the wrist is a human-sized one (Table 2.1: 188.5 mm, stylion to finger tip).
    assert 0.15 < np.linalg.norm(hand) < 0.23


def test_hand_has_index_beside_middle_and_an_opposed_thumb(zero):
    p = {k: T[:3, 3] for k, T in zero.items()}
    wrist = p["wrist_deviation"]
    for tip in ("middle_tip", "index_tip", "thumb_tip"):
        assert 0.08 < np.linalg.norm(p[tip] - wrist) < 0.25, tip
    middle = p["middle_tip"] - p["middle_mcp"]
    index = p["index_tip"] - p["index_mcp"]
    thumb = p["thumb_tip"] - p["thumb_cmc"]
    spacing = p["index_mcp"] - p["middle_mcp"]
    assert 0.010 < np.linalg.norm(spacing) < 0.030
    assert angle_deg(spacing, middle) == pytest.approx(90, abs=1e-9)       # side by side
    assert angle_deg(index, middle) < 1.0                                   # parallel fingers
    assert angle_deg(thumb, middle) == pytest.approx(45, abs=1.0)           # γ15
    for base in ("middle_mcp", "index_mcp"):
        assert np.linalg.norm(p["thumb_cmc"] - p["wrist_flexion"]) < np.linalg.norm(p[base] - p["wrist_flexion"])
    # The index and the thumb are on the same (radial) side of the middle finger, in the palm plane.
    palm_normal = zero["wrist_deviation"][:3, 2]
    radial = unit(spacing)
    assert (p["thumb_cmc"] - p["middle_mcp"]) @ radial > 0 and thumb @ radial > 0
    assert abs((p["thumb_tip"] - p["middle_mcp"]) @ palm_normal) < 1e-12


def displacement(arm, joint, tip, dq=1e-3):
    q = arm.q_zero.copy()
    q[arm.joint_index(joint)] = dq
    return (arm.frame_pose(q, tip)[:3, 3] - arm.frame_pose(arm.q_zero, tip)[:3, 3]) / dq


def test_flexion_is_positive_and_forward(arm, zero):
    """World: x forward, y left, z up; a right arm, palm forward at q = 0 (arm15.toml header)."""
    forward, lateral = np.array([1.0, 0, 0]), np.array([0, -1.0, 0])
    for joint in ("shoulder_flexion", "elbow_flexion", "wrist_flexion", "middle_mcp", "middle_pip",
                  "middle_dip", "index_mcp", "index_pip", "index_dip"):
        tip = "index_tip" if joint.startswith("index") else "middle_tip"
        assert unit(displacement(arm, joint, tip)) @ forward > 0.99, joint
    assert unit(displacement(arm, "shoulder_abduction", "middle_tip")) @ lateral > 0.99
    # Radial deviation (toward the thumb) is positive, as Table 3.2's "desviación radial 0.087".
    assert unit(displacement(arm, "wrist_deviation", "middle_tip")) @ lateral > 0.99
    # The thumb is on the lateral side in the anatomical position (palm forward).
    assert (zero["thumb_tip"][:3, 3] - zero["middle_tip"][:3, 3]) @ lateral > 0
    # The thumb flexes toward the palm side, the side the fingers flex to (opposition) ...
    for joint in ("thumb_mcp", "thumb_ip"):
        assert unit(displacement(arm, joint, "thumb_tip")) @ forward > 0.99, joint
    # ... and its CMC adducts toward the index in the palm plane.
    toward_index = zero["index_tip"][:3, 3] - zero["thumb_tip"][:3, 3]
    assert displacement(arm, "thumb_cmc", "thumb_tip") @ toward_index > 0


# --- the printed rows (docs/errata.md, arm15) ------------------------------------------------

def palm_position(rows):
    """Origin of the last of a chain of KK rows (γ, b, α, d, θ, r) [deg, m] in the palm frame."""
    T = np.eye(4)
    for g, b, a, d, t, r in rows:
        T = T @ kk_transform(math.radians(g), b, math.radians(a), d, math.radians(t), r)
    return T


def test_printed_rows_11_and_15_do_not_put_the_fingers_on_the_palm(arm, zero):
    """Erratum 2: Table 2.13 rows 11 and 15 with Table 1.4's α = d = 0, hung on the palm (frame 6)."""
    middle = palm_position([(0, 0, -90, 0.10533, 0, 0)])
    index = palm_position([(0, 0.018, 0, 0, 0, 0.018)])
    thumb = palm_position([(45, 0.080, 0, 0, 0, 0)])
    # Printed: the index MCP sits 36 mm off the palm along its normal, 111 mm from the middle MCP,
    # its axis perpendicular to the middle finger's; the thumb CMC 80 mm off the palm.
    assert index[2, 3] == pytest.approx(0.036) and thumb[2, 3] == pytest.approx(0.080)
    assert np.linalg.norm(index[:3, 3] - middle[:3, 3]) > 0.1
    assert abs(index[:3, 2] @ middle[:3, 2]) < 1e-12
    # limbsim's rows: both bases in the palm plane, the index 18 mm beside the middle finger.
    palm = np.linalg.inv(zero["wrist_deviation"])
    for name in ("index_mcp", "thumb_cmc"):
        assert abs((palm @ zero[name])[2, 3]) < 1e-12, name
    np.testing.assert_allclose((palm @ zero["index_mcp"])[:3, 3], [0.10533, 0.018, 0], atol=1e-12)
    np.testing.assert_allclose((palm @ zero["thumb_cmc"])[:3, 3], [0.02533, 0.036, 0], atol=1e-12)


def test_printed_zero_configuration_is_l_shaped():
    """Erratum 1: Table 1.4 without θ offsets bends the elbow and the wrist by 90° at q = 0."""
    rows = [(0, 0, 90, 0, 0, 0), (0, 0, 90, 0.00918, 0, 0), (0, 0, -90, 0.26003, 0, 0),
            (0, 0, -90, 0, 0, 0.218357), (0, 0, 90, 0, 0, 0), (0, 0, 90, 0.0328, 0, 0)]
    origins = [palm_position(rows[:k])[:3, 3] for k in range(2, 7)]
    upper, fore, hand = origins[1] - origins[0], origins[3] - origins[1], origins[4] - origins[3]
    assert angle_deg(upper, fore) == pytest.approx(90) and angle_deg(fore, hand) == pytest.approx(90)


def test_printed_phalanx_tensors_are_not_positive_definite():
    """Erratum 3: Tables 2.9–2.11 print Ixx = 0.0000000, so the tensors they give are singular."""
    printed = {  # (Ixx, Iyy, Izz, Ixy) as printed [kg·m²]
        "Table 2.9": (0.0, 1e-7, 1e-7, -1e-7), "Table 2.10": (0.0, 1e-7, 1e-7, 0.0),
        "Table 2.11": (0.0, 2e-7, 2e-7, 0.0),
    }
    for table, (ixx, iyy, izz, ixy) in printed.items():
        tensor = np.array([[ixx, ixy, 0], [ixy, iyy, 0], [0, 0, izz]])
        assert np.linalg.eigvalsh(tensor).min() <= 0, table


@pytest.mark.parametrize("table, mass, volume, length, com_x, i_perp_printed, i_perp_model", [
    ("Table 2.4", 2.13766, 0.001752, 0.26003, 0.10028, 0.03619, 0.0146935),
    ("Table 2.5", 0.96928, 0.0007945, 0.218357, 0.12031, 0.01768, 0.0036502),
])
def test_printed_arm_tensors_are_about_the_joint_not_the_centroid(table, mass, volume, length, com_x,
                                                                 i_perp_printed, i_perp_model):
    """Erratum 3: a cylinder of the piece's volume and length has about the printed value
    minus m·X² (eqs 2.8–2.9) as its centroidal moment, not the printed value itself."""
    radius = math.sqrt(volume / (math.pi * length))
    cylinder = mass * (3 * radius**2 + length**2) / 12
    assert i_perp_model == pytest.approx(i_perp_printed - mass * com_x**2, rel=1e-4)
    assert i_perp_model == pytest.approx(cylinder, rel=0.15)
    assert i_perp_printed > 2.5 * cylinder


# --- dynamics -----------------------------------------------------------------------------

@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_mass_matrix_is_spd_at_random_configurations(arm, seed):
    q = arm.random_configuration(np.random.default_rng(seed))
    M = arm.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, atol=1e-15)
    assert np.linalg.eigvalsh(M).min() > 0
