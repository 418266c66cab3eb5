"""Symbolic models and generated code against Pinocchio, the independent engine.

The generated NumPy and C functions are evaluated at 1000 random states at once
(vectorised / one batched C call) and compared with Pinocchio's RNEA, CRBA,
gravity, frame placements and Jacobians. Programs and compiled libraries are
built once per robot per session.
"""

import shutil

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import limbsim
from limbsim.dynamics.base_parameters import standard_parameters
from limbsim.symbolic import (
    SymbolicModel, closed_form, compile_c, gravity_program, group_trig, inverse_dynamics_program,
    mass_matrix_program, python_function,
)
from limbsim.symbolic.latex import latex_program, trig_shorthand

STATES = 1000
TOL = 1e-10
requires_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no system C compiler")


def _robots():
    return [r for r in ("hand9", "arm15") if r in limbsim.shipped_robots()]


@pytest.fixture(scope="module", params=_robots())
def generated(request, tmp_path_factory):
    """Programs, NumPy functions and compiled C for one robot, with 1000 random states."""
    robot = limbsim.load(request.param)
    model = SymbolicModel(robot.description)
    programs = {
        "id": inverse_dynamics_program(model),
        "mass": mass_matrix_program(model),
        "gravity": gravity_program(model),
        "fk": model.fk_program(),
        "jac": model.jacobian_program(),
    }
    rng = np.random.default_rng(8)
    q = np.array([robot.random_configuration(rng) for _ in range(STATES)])
    qd = rng.uniform(-3, 3, (STATES, robot.n))
    qdd = rng.uniform(-10, 10, (STATES, robot.n))
    return dict(robot=robot, model=model, programs=programs, q=q, qd=qd, qdd=qdd,
                p=standard_parameters(robot), g=np.asarray(robot.description.gravity, float),
                tmp=tmp_path_factory.mktemp(f"c_{request.param}"))


def _reference_dynamics(robot, q, qd, qdd):
    tau = np.array([robot.inverse_dynamics(a, b, c) for a, b, c in zip(q, qd, qdd)])
    mass = np.array([robot.mass_matrix(a) for a in q])
    grav = np.array([robot.gravity(a) for a in q])
    return tau, mass, grav


@pytest.fixture(scope="module")
def reference(generated):
    g = generated
    return _reference_dynamics(g["robot"], g["q"], g["qd"], g["qdd"])


def _scale(x):
    return max(1.0, np.abs(x).max())


def test_python_dynamics_agree_with_pinocchio(generated, reference):
    g = generated
    tau, mass, grav = reference
    f_id = python_function(g["programs"]["id"])
    f_mass = python_function(g["programs"]["mass"])
    f_grav = python_function(g["programs"]["gravity"])
    assert np.abs(f_id(g["q"], g["qd"], g["qdd"], g["p"], g["g"]) - tau).max() < TOL * _scale(tau)
    assert np.abs(f_mass(g["q"], g["p"]) - mass).max() < TOL * _scale(mass)
    assert np.abs(f_grav(g["q"], g["p"], g["g"]) - grav).max() < TOL * _scale(grav)


@requires_cc
def test_c_dynamics_agree_with_pinocchio(generated, reference):
    g = generated
    tau, mass, grav = reference
    c_id = compile_c(g["programs"]["id"], g["tmp"])
    c_mass = compile_c(g["programs"]["mass"], g["tmp"])
    c_grav = compile_c(g["programs"]["gravity"], g["tmp"])
    assert np.abs(c_id(g["q"], g["qd"], g["qdd"], g["p"], g["g"]) - tau).max() < TOL * _scale(tau)
    assert np.abs(c_mass(g["q"], g["p"]) - mass).max() < TOL * _scale(mass)
    assert np.abs(c_grav(g["q"], g["p"], g["g"]) - grav).max() < TOL * _scale(grav)
    # A single state (no batch axis) gives the same as the batch's first row.
    one = c_id(g["q"][0], g["qd"][0], g["qdd"][0], g["p"], g["g"])
    assert np.allclose(one, tau[0], rtol=0, atol=TOL * _scale(tau))


@pytest.mark.parametrize("backend", ["python", pytest.param("c", marks=requires_cc)])
def test_kinematics_agree_with_pinocchio(generated, backend):
    g = generated
    robot, model = g["robot"], g["model"]
    make = python_function if backend == "python" else (lambda prog: compile_c(prog, g["tmp"]))
    poses = make(g["programs"]["fk"])(g["q"])
    jacobians = make(g["programs"]["jac"])(g["q"])
    leaves = model.leaf_frames()
    for i in range(STATES):
        for k, name in enumerate(leaves):
            assert np.abs(poses[i, k] - robot.frame_pose(g["q"][i], name)[:3]).max() < TOL
            assert np.abs(jacobians[i, k] - robot.jacobian(g["q"][i], name)).max() < TOL


def test_generated_code_follows_the_parameters(generated):
    """The model is linear in its parameters: doubling all of them doubles every torque."""
    g = generated
    f_id = python_function(g["programs"]["id"])
    q, qd, qdd = g["q"][:20], g["qd"][:20], g["qdd"][:20]
    once = f_id(q, qd, qdd, g["p"], g["g"])
    twice = f_id(q, qd, qdd, 2 * g["p"], g["g"])
    assert np.allclose(twice, 2 * once, rtol=1e-12, atol=1e-15)


def test_middle_finger_closed_form_is_eq_1_24(hand9):
    """Seed 000 eq 1.24, written independently here, equals the closed form from the description."""
    model = SymbolicModel(hand9.description, geometry="symbolic")
    prog = model.fk_program(["middle_tip"])
    p = closed_form(prog, model.trig_values())
    q1, q2, q3 = model.q[:3]
    D2, D3, D4 = sp.symbols("D2 D3 D4")
    py = -sp.sin(q1 + q2 + q3) * D4 - sp.sin(q1 + q2) * D3 - sp.sin(q1) * D2
    pz = sp.cos(q1 + q2 + q3) * D4 + sp.cos(q1 + q2) * D3 + sp.cos(q1) * D2
    assert p[3] == 0
    assert group_trig(p[7] - py) == 0
    assert group_trig(p[11] - pz) == 0


def test_planar_finger_inertia_is_lagrange_closed_form(hand9):
    """A11 of a planar 3R finger from the textbook Lagrange result, with point-free link parameters."""
    model = SymbolicModel(hand9.description, geometry="symbolic")
    A = closed_form(mass_matrix_program(model), model.trig_values())
    n = hand9.n
    q2, q3 = model.q[1:3]
    P = {k: sp.Symbol(k) for k in "ZZ1 ZZ2 ZZ3 IA1 M2 M3 MX2 MX3 MY2 MY3 D2 D3".split()}
    # Link 2 seen from joint 1: ZZ about its origin, shifted by D2 along the rotated x (parallel axes).
    expected = (
        P["ZZ1"] + P["IA1"] + P["ZZ2"] + P["ZZ3"] + P["D2"] ** 2 * (P["M2"] + P["M3"]) + P["D3"] ** 2 * P["M3"]
        + 2 * P["D2"] * (P["MX2"] * sp.cos(q2) - P["MY2"] * sp.sin(q2))
        + 2 * P["D2"] * (P["MX3"] * sp.cos(q2 + q3) - P["MY3"] * sp.sin(q2 + q3))
        + 2 * P["D3"] * (P["MX3"] * sp.cos(q3) - P["MY3"] * sp.sin(q3))
        + 2 * P["D2"] * P["D3"] * P["M3"] * sp.cos(q2)
    )
    assert group_trig(A[0] - expected) == 0
    assert A[0 * n + 5] == 0  # middle and index fingers do not couple


def test_latex_uses_the_theses_notation(hand9):
    model = SymbolicModel(hand9.description, geometry="symbolic")
    text = latex_program(model.fk_program(["middle_tip"]), model.trig_values())
    assert "S_{123}" in text and "C_{12}" in text and r"\begin{align*}" in text
    assert trig_shorthand(sp.cos(sp.Symbol("q5") + sp.Symbol("q6"))) == sp.Symbol("C_{56}")


def test_cse_keeps_the_program_exact(hand9):
    model = SymbolicModel(hand9.description)
    prog = gravity_program(model)
    reduced = prog.with_cse()
    rng = np.random.default_rng(2)
    q = np.array([hand9.random_configuration(rng) for _ in range(5)])
    p, g = standard_parameters(hand9), hand9.description.gravity
    assert np.allclose(python_function(reduced)(q, p, g), python_function(prog)(q, p, g), rtol=1e-13, atol=1e-16)


def test_bad_geometry_option_names_it(hand9):
    with pytest.raises(ValueError, match="geometry"):
        SymbolicModel(hand9.description, geometry="exact")


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_generated_dynamics_are_linear_in_any_parameters(hand9_programs, seed):
    """For arbitrary (even unphysical) parameters, Γ equals Pinocchio's regressor times them.

    The robot's own parameters leave many symbols at zero (products of inertia, MY, MZ);
    random ones exercise every term of the generated model.
    """
    from limbsim.dynamics.base_parameters import regressor

    robot, f_id = hand9_programs
    rng = np.random.default_rng(seed)
    chi = rng.normal(size=13 * robot.n)
    g = rng.normal(size=3)
    robot.model.gravity.linear = g
    try:
        q, qd, qdd = robot.random_configuration(rng), rng.normal(size=robot.n), rng.normal(size=robot.n)
        expected = regressor(robot, q, qd, qdd) @ chi
    finally:
        robot.model.gravity.linear = robot.description.gravity
    assert np.allclose(f_id(q, qd, qdd, chi, g), expected, rtol=1e-10, atol=1e-10)


@pytest.fixture(scope="module")
def hand9_programs():
    robot = limbsim.load("hand9")  # its own copy: the test changes the model's gravity
    return robot, python_function(inverse_dynamics_program(SymbolicModel(robot.description)))


RPR_TOML = """
[robot]
name = "rpr"
angle_unit = "deg"
gravity = [0.3, -1.0, -9.81]
[[frame]]
name = "j1"
antecedent = "base"
type = "revolute"
gamma = 20
b = 0.05
limits = [-180, 180]
mass = 0.4
com = [0.02, 0.01, -0.03]
inertia = [2e-3, 3e-3, 2.5e-3, 1e-4, -2e-4, 3e-4]
rotor_inertia = 1e-4
viscous = 0.02
coulomb = 0.01
[[frame]]
name = "slide"
antecedent = "j1"
type = "prismatic"
alpha = -90
d = 0.1
theta = 30
r = 0.02
limits = [0, 0.2]
mass = 0.3
com = [0.0, 0.02, 0.05]
inertia = [1e-3, 1.2e-3, 0.8e-3, 0, 5e-5, 0]
rotor_inertia = 2e-2
[[frame]]
name = "tool_mount"
antecedent = "slide"
type = "fixed"
alpha = 45
d = 0.03
[[frame]]
name = "j3"
antecedent = "tool_mount"
type = "revolute"
alpha = 90
d = 0.07
theta = -15
limits = [-90, 90]
mass = 0.2
com = [0.04, 0, 0.01]
inertia = [4e-4, 6e-4, 5e-4, 2e-5, 0, -3e-5]
[[frame]]
name = "tip"
antecedent = "j3"
type = "fixed"
d = 0.08
"""


def test_prismatic_joint_fixed_frames_and_offsets_agree_with_pinocchio():
    """A revolute-prismatic-revolute arm with γ, b, θ and r offsets, a fixed frame between joints,
    products of inertia and friction: every generated model against Pinocchio."""
    from limbsim.models.description import parse_description

    robot = limbsim.Robot(parse_description(RPR_TOML))
    model = SymbolicModel(robot.description)
    f_id = python_function(inverse_dynamics_program(model))
    f_mass = python_function(mass_matrix_program(model))
    f_fk = python_function(model.fk_program(["tip"]))
    f_jac = python_function(model.jacobian_program(["tip"]))
    rng = np.random.default_rng(6)
    p, g = standard_parameters(robot), robot.description.gravity
    for _ in range(20):
        q, qd, qdd = robot.random_configuration(rng), rng.normal(size=3), rng.normal(size=3)
        assert np.allclose(f_id(q, qd, qdd, p, g), robot.inverse_dynamics(q, qd, qdd), rtol=0, atol=1e-12)
        assert np.allclose(f_mass(q, p), robot.mass_matrix(q), rtol=0, atol=1e-12)
        assert np.allclose(f_fk(q)[0], robot.frame_pose(q, "tip")[:3], rtol=0, atol=1e-12)
        assert np.allclose(f_jac(q)[0], robot.jacobian(q, "tip"), rtol=0, atol=1e-12)
