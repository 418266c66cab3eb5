"""The CDMIT I linkage finger (seed 001): parameters, loop kinematics, Euler–Lagrange
dynamics with the DC motor and rack, linearisation and closed-loop simulation."""

from .dynamics import FingerDynamics, InertiaTerms, dead_zone
from .kinematics import Linkage, LinkagePose, LoopClosureError
from .linearise import THESIS_359, linearise, thesis_controller, thesis_plant, thesis_plant_from_359
from .params import FingerParameters, load_parameters

__all__ = ["FingerDynamics", "InertiaTerms", "dead_zone", "Linkage", "LinkagePose", "LoopClosureError",
           "THESIS_359", "linearise", "thesis_controller", "thesis_plant", "thesis_plant_from_359",
           "FingerParameters", "load_parameters"]
