"""limbsim: modelling, simulation and control of robotic upper-limb prostheses.

>>> import limbsim
>>> arm = limbsim.load("arm15")
>>> arm.n
15
"""

from .dynamics.rigid_body import PointForce
from .models.description import ModelFileError, RobotDescription
from .robot import Robot, load, shipped_robots

__all__ = ["load", "Robot", "RobotDescription", "ModelFileError", "PointForce", "shipped_robots"]
__version__ = "0.1.0"
