"""Geometric and kinematic models: poses, Jacobians, inverse kinematics."""
