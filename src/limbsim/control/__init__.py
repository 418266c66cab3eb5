"""Joint-space control: reference trajectories and controllers sharing one interface.

See :mod:`limbsim.control.base` for the controller contract.
"""

from .base import Controller
from .computed_torque import ComputedTorque
from .internal_model import perturbed_model
from .pd_gravity import PDGravity
from .pid import PID
from .trajectory import Reference, Trajectory, hold, rest_to_rest, through_via_points

__all__ = ["Controller", "ComputedTorque", "PDGravity", "PID", "perturbed_model", "Reference", "Trajectory",
           "hold", "rest_to_rest", "through_via_points"]
