"""Shared fixtures: the shipped robots are loaded once per session."""

import numpy as np
import pytest

import limbsim

ROBOTS = ["hand9", "arm15"]


@pytest.fixture(scope="session", params=ROBOTS)
def robot(request):
    """Each shipped robot in turn."""
    return limbsim.load(request.param)


@pytest.fixture(scope="session")
def hand9():
    return limbsim.load("hand9")


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


def random_state(robot, rng, speed=2.0, accel=5.0):
    """A configuration within the limits and random velocities/accelerations."""
    q = robot.random_configuration(rng)
    return q, rng.uniform(-speed, speed, robot.n), rng.uniform(-accel, accel, robot.n)
