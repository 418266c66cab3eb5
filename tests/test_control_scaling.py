"""Anthropometric scaling: validity, requested lengths, identity, the documented mass/inertia rule."""

import numpy as np
import pytest

import limbsim
from limbsim.models.description import parse_description
from limbsim.models.scaling import PHANTOM, PHANTOM_BODY_MASS, scale_arm, scaled_arm_toml, segment_lengths


@pytest.fixture(scope="module")
def arm():
    return limbsim.load("arm15").description


def test_scaled_arm_validates_and_has_the_requested_lengths(arm):
    text = scaled_arm_toml(arm, upper_arm=0.31, forearm=0.26, hand=0.17)
    scaled = parse_description(text)  # full validation of the written file
    lengths = segment_lengths(scaled)
    assert lengths == pytest.approx({"upper_arm": 0.31, "forearm": 0.26, "hand": 0.17}, rel=1e-12)
    assert [f.lower for f in scaled.joints] == [f.lower for f in arm.joints]


def test_defaults_are_the_phantom(arm):
    assert segment_lengths(scale_arm(arm)) == pytest.approx(PHANTOM, rel=1e-12)


def test_scaling_to_its_own_lengths_returns_the_arm(arm):
    own = segment_lengths(arm)
    for body_mass in (None, PHANTOM_BODY_MASS):
        same = scale_arm(arm, **own, body_mass=body_mass)
        for a, b in zip(arm.frames, same.frames):
            for key in ("b", "d", "r", "mass", "rotor_inertia", "lower", "upper"):
                assert getattr(b, key) == pytest.approx(getattr(a, key), rel=1e-12, abs=1e-15), (a.name, key)
            np.testing.assert_allclose(b.com, a.com, rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(b.inertia, a.inertia, rtol=1e-12, atol=1e-18)


def test_mass_scaled_arm_follows_the_documented_rule(arm):
    own = segment_lengths(arm)
    factor = {"upper_arm": 1.1, "forearm": 0.9, "hand": 1.2}
    heavy = scale_arm(arm, **{k: own[k] * s for k, s in factor.items()}, body_mass=80.0)
    hand_frames = {"wrist_flexion", "wrist_deviation"} | {f.name for f in arm.frames if f.name.split("_")[0] in
                                                            ("middle", "index", "thumb")}
    for a, b in zip(arm.frames, heavy.frames):
        s = factor["hand" if a.name in hand_frames else
                   "forearm" if a.name in ("elbow_flexion", "forearm_pronation") else "upper_arm"]
        ratio = 80.0 / PHANTOM_BODY_MASS
        assert b.mass == pytest.approx(a.mass * ratio, rel=1e-12)
        np.testing.assert_allclose(b.inertia, np.array(a.inertia) * ratio * s**2, rtol=1e-12, atol=1e-20)
        np.testing.assert_allclose(b.com, np.array(a.com) * s, rtol=1e-12, atol=1e-15)
    # without a body mass the density is kept: m ∝ s³ (upper arm pieces)
    dense = scale_arm(arm, upper_arm=own["upper_arm"] * 2, forearm=own["forearm"], hand=own["hand"])
    assert dense.frames[1].mass == pytest.approx(8 * arm.frames[1].mass, rel=1e-12)
    # and the model built from it is still physical (the validator would reject a bad tensor)
    limbsim.Robot(parse_description(scaled_arm_toml(arm, body_mass=120.0)))


def test_bad_requests_name_the_argument(arm):
    with pytest.raises(ValueError, match="forearm"):
        scale_arm(arm, forearm=0.0)
    with pytest.raises(ValueError, match="body_mass"):
        scale_arm(arm, body_mass=-3.0)
    with pytest.raises(ValueError, match="missing"):
        scale_arm(limbsim.load("hand9").description)


def test_a_built_robot_scales_like_its_description():
    arm = limbsim.load("arm15")
    assert segment_lengths(arm) == segment_lengths(arm.description)
    assert scaled_arm_toml(arm, forearm=0.25, body_mass=80.0) == scaled_arm_toml(arm.description, forearm=0.25,
                                                                                 body_mass=80.0)
