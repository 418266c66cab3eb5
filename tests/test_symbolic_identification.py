"""Base parameters and identification, checked against independent counts and the true parameters."""

import re

import numpy as np
import pytest
from scipy.stats import binom

import limbsim
from limbsim.dynamics.base_parameters import (
    base_parameters, khalil_rule_count, parameter_names, regressor, stacked_regressor, standard_parameters,
)
from limbsim.dynamics.identification import (
    FourierExcitation, identify_simulated, physically_consistent_estimate, predict, relative_rms_error,
    simulate_measurements, weighted_least_squares,
)


def _robots():
    return [r for r in ("hand9", "arm15") if r in limbsim.shipped_robots()]


@pytest.fixture(scope="module", params=_robots())
def robot_and_base(request):
    robot = limbsim.load(request.param)
    return robot, base_parameters(robot, states=120, rng=np.random.default_rng(1))


def test_regressor_reproduces_inverse_dynamics(robot_and_base):
    robot, _ = robot_and_base
    rng = np.random.default_rng(4)
    chi = standard_parameters(robot)
    for _ in range(5):
        q, qd, qdd = robot.random_configuration(rng), rng.normal(size=robot.n), rng.normal(size=robot.n)
        assert np.allclose(regressor(robot, q, qd, qdd) @ chi, robot.inverse_dynamics(q, qd, qdd),
                           rtol=1e-10, atol=1e-14)


def test_base_parameter_count_is_the_rank_of_the_stacked_regressor(robot_and_base):
    """QR-with-pivoting count against an SVD rank of a regressor stacked over different states."""
    robot, base = robot_and_base
    W = stacked_regressor(robot, states=250, rng=np.random.default_rng(99), friction=False)
    W = W[:, np.linalg.norm(W, axis=0) > 0]
    s = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    assert base.rank == int(np.sum(s > 1e-8 * s[0]))
    assert len(base.combinations()) == base.rank


def test_base_parameter_count_follows_khalils_rules(robot_and_base):
    """The count from the geometry alone (grouping rules) equals the numerical one."""
    robot, base = robot_and_base
    assert khalil_rule_count(robot) == base.rank


def test_base_parameters_give_the_same_torques(robot_and_base):
    """Γ = W χ = W_b (K χ) for any standard parameters, at states not used to find K."""
    robot, base = robot_and_base
    rng = np.random.default_rng(5)
    chi = rng.normal(size=len(base.names))  # arbitrary, not the robot's
    K = base.combination_matrix()
    for _ in range(5):
        q, qd, qdd = robot.random_configuration(rng), rng.normal(size=robot.n), rng.normal(size=robot.n)
        W = regressor(robot, q, qd, qdd, friction=False)
        assert np.allclose(W @ chi, W[:, base.base_indices] @ (K @ chi), rtol=1e-8, atol=1e-10)


def test_planar_finger_follows_khalils_grouping(hand9):
    """Middle finger (3 parallel revolute axes, gravity in the plane): 11 base parameters, grouped as
    ZZR1 = ZZ1 + IA1 + D2²(M2 + M3), MXR1 = MX1 + D2(M2 + M3), ZZR2 = ZZ2 + D3²M3, MXR2 = MX2 + D3M3."""
    base = base_parameters(hand9, states=80)
    middle = [n for n in base.base_names if int(re.search(r"\d+$", n).group()) in (1, 2, 3)]
    assert sorted(middle) == sorted(["ZZR1", "MXR1", "MY1", "ZZR2", "MXR2", "MY2", "IA2",
                                     "ZZ3", "MX3", "MY3", "IA3"])
    K = base.combination_matrix()
    names = base.names
    row = K[base.base_names.index("ZZR1")]
    D2, D3 = 0.057, 0.039
    assert row[names.index("IA1")] == pytest.approx(1.0)
    assert row[names.index("M2")] == pytest.approx(D2 ** 2)
    assert K[base.base_names.index("MXR2")][names.index("M3")] == pytest.approx(D3)
    assert K[base.base_names.index("ZZR2")][names.index("M3")] == pytest.approx(D3 ** 2)


def test_friction_adds_two_base_parameters_per_joint(hand9):
    with_friction = base_parameters(hand9, states=80, friction=True)
    without = base_parameters(hand9, states=80, friction=False)
    assert with_friction.rank == without.rank + 2 * hand9.n
    assert len(parameter_names(hand9)) == 13 * hand9.n


@pytest.fixture(scope="module")
def identified(robot_and_base):
    robot, base = robot_and_base
    steps = []
    run = identify_simulated(robot, base, noise=0.01, samples=400, rng=np.random.default_rng(11), step=steps.append,
                             excitation_samples=30, iterations=50, restarts=1)
    return robot, base, run, steps


def test_excitation_stays_within_limits(identified):
    robot, _, run, steps = identified
    q, _, _ = run.excitation(np.linspace(0, 20, 2001))
    assert np.all(q >= robot.q_min) and np.all(q <= robot.q_max)
    assert np.isfinite(run.condition) and run.condition >= 1
    assert steps == ["optimising the excitation", "simulating measurements", "weighted least squares", "validating"]


def test_identification_recovers_base_parameters_within_intervals(identified):
    robot, base, run, _ = identified
    estimate = run.estimate
    truth = base.values(standard_parameters(robot, friction=False))
    lo, hi = estimate.interval(0.95)
    outside = int(np.sum((truth < lo) | (truth > hi)))
    # 95 % intervals: about one parameter in twenty falls outside by chance; more than the
    # binomial 99.9 % quantile of that count means the intervals are too narrow.
    assert outside <= binom.ppf(0.999, base.rank, 0.05)
    # The errors are consistent with the stated uncertainty (normalised errors of unit variance).
    z = (estimate.values - truth) / estimate.std
    assert 0.4 < np.mean(z ** 2) < 2.5


def test_identified_model_predicts_a_fresh_trajectory(identified):
    robot, base, run, _ = identified
    # The validation trajectory is new: not the excitation the parameters were fitted on.
    assert not np.allclose(run.validation.a, run.excitation.a)
    np.testing.assert_allclose(run.predicted, predict(robot, base, run.estimate.values, run.q, run.qd, run.qdd))
    assert run.validation_error == relative_rms_error(run.predicted, run.measured) < 0.05
    assert relative_rms_error(run.predicted, run.true) < 0.05


def test_log_cholesky_coordinates_round_trip_with_their_jacobian(robot_and_base):
    """χ → θ → χ (Pinocchio's LogCholeskyParameters one way, our inverse the other) and dχ/dθ by differences."""
    from limbsim.dynamics.identification import _to_chi, _to_theta

    robot, _ = robot_and_base
    chi = standard_parameters(robot, friction=False)
    theta = _to_theta(chi, robot.n)
    back, jac = _to_chi(theta, robot.n, jacobian=True)
    np.testing.assert_allclose(back, chi, atol=1e-11)  # the 1e-12 regularisation of P
    h = 1e-6
    fd = np.column_stack([(_to_chi(theta + h * e, robot.n) - _to_chi(theta - h * e, robot.n)) / (2 * h)
                          for e in np.eye(theta.size)])
    np.testing.assert_allclose(jac, fd, atol=1e-8 * np.abs(jac).max())


def test_physically_consistent_estimate(hand9):
    base = base_parameters(hand9, states=80)
    rng = np.random.default_rng(12)
    q, qd, qdd = FourierExcitation.random(hand9, rng=rng).samples(300)
    tau, true = simulate_measurements(hand9, q, qd, qdd, noise=0.01, rng=rng)
    estimate = weighted_least_squares(hand9, base, q, qd, qdd, tau)
    prior = 1.3 * standard_parameters(hand9, friction=False)  # a CAD model 30 % off
    chi = physically_consistent_estimate(base, estimate, prior, max_evaluations=60).reshape(hand9.n, 11)
    assert np.all(chi[:, 9] > 0) and np.all(chi[:, 10] > 0)
    for link in chi:
        xx, xy, xz, yy, yz, zz, mx, my, mz, m, _ = link
        inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        c = np.array([mx, my, mz]) / m
        about_com = inertia - m * (c @ c * np.eye(3) - np.outer(c, c))
        assert np.linalg.eigvalsh(about_com).min() > 0
    predicted = predict(hand9, base, base.values(chi.ravel()), q, qd, qdd)
    assert relative_rms_error(predicted, true) < 0.05


def test_bad_noise_is_rejected(hand9):
    q = np.zeros((2, hand9.n))
    with pytest.raises(ValueError, match="noise"):
        simulate_measurements(hand9, q, q, q, noise=-0.1)


def test_identification_with_friction():
    """A robot with viscous and Coulomb friction: FV, FS are base parameters and are identified."""
    from limbsim.models.description import parse_description
    from test_symbolic import RPR_TOML

    robot = limbsim.Robot(parse_description(RPR_TOML))
    base = base_parameters(robot, states=80, friction=True)
    assert "FV1" in base.base_names and "FS1" in base.base_names
    rng = np.random.default_rng(21)
    q, qd, qdd = FourierExcitation.random(robot, rng=rng).samples(300)
    tau, true = simulate_measurements(robot, q, qd, qdd, noise=0.01, rng=rng)
    estimate = weighted_least_squares(robot, base, q, qd, qdd, tau)
    truth = base.values(standard_parameters(robot, friction=True))
    k = base.base_names.index("FV1")
    assert abs(estimate.values[k] - truth[k]) < 4 * estimate.std[k]
    assert relative_rms_error(predict(robot, base, estimate.values, q, qd, qdd), true) < 0.01
    with pytest.raises(ValueError, match="friction"):
        physically_consistent_estimate(base, estimate, standard_parameters(robot, friction=False))


def test_regressor_and_batches_reject_bad_states_naming_the_argument(hand9):
    # Pinocchio's own size message names no argument, it takes NaN, and zip dropped extra states.
    n = hand9.n
    z = np.zeros(n)
    with pytest.raises(ValueError, match="qd must have shape"):
        regressor(hand9, z, np.zeros(n - 1), z)
    with pytest.raises(ValueError, match="q contains NaN"):
        regressor(hand9, np.full(n, np.nan), z, z)
    base = base_parameters(hand9, states=40, rng=np.random.default_rng(1))
    Z = np.zeros((3, n))
    with pytest.raises(ValueError, match="qdd must have shape"):
        predict(hand9, base, np.zeros(len(base.base_names)), Z, Z, np.zeros((4, n)))
    with pytest.raises(ValueError, match="tau must have shape"):
        weighted_least_squares(hand9, base, Z, Z, Z, np.zeros((2, n)))
